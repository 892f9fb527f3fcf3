// The parameter table (core/config_fields.hpp): the schema it yields, its default texts, and
// reading a validated parameter set into a Config.
#include "core/config_fields.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace erts {
namespace {

enum class Colour { red, green };

struct Config {
  double rate = 3e-4;
  double scale = 1.0 / 255.0;
  double whole = 2.0;
  int count = 7;
  std::int64_t big = 10000;
  bool on = true;
  Colour colour = Colour::green;
  std::vector<int> widths;
  bool operator==(const Config&) const = default;
};

std::vector<Param<Config>> params() {
  return {param(&Config::rate, "rate", "a rate").above(0.0),
          param(&Config::scale, "scale", "a scale"),
          param(&Config::whole, "whole", "a whole real"),
          param(&Config::count, "count", "a count").at_least(1).at_most(9),
          param(&Config::big, "big", "a large count"),
          param(&Config::on, "on", "a switch"),
          choice(&Config::colour, "colour", {{"red", Colour::red}, {"green", Colour::green}},
                 "a colour"),
          param(&Config::widths, "widths", "per-layer widths").at_least(1).not_in_id_at_default()};
}

const ParamSpec& spec(const Schema& s, const std::string& name) {
  for (const auto& p : s)
    if (p.name == name) return p;
  throw std::logic_error("no key " + name);
}

TEST(ConfigFields, TheSchemaTakesEachKeysTypeFromItsMemberAndItsDefaultFromTheInitialiser) {
  const Schema s = schema_of(params());
  ASSERT_EQ(s.size(), 8u);
  EXPECT_EQ(spec(s, "rate").type, ParamType::Double);
  EXPECT_EQ(spec(s, "rate").def, "3e-4");
  EXPECT_EQ(spec(s, "whole").def, "2.0");
  EXPECT_EQ(spec(s, "count").type, ParamType::Int);
  EXPECT_EQ(spec(s, "count").def, "7");
  EXPECT_EQ(spec(s, "big").def, "10000");
  EXPECT_EQ(spec(s, "on").type, ParamType::Bool);
  EXPECT_EQ(spec(s, "on").def, "true");
  EXPECT_EQ(spec(s, "colour").type, ParamType::Enum);
  EXPECT_EQ(spec(s, "colour").def, "green");
  EXPECT_EQ(spec(s, "colour").choices, (std::vector<std::string>{"red", "green"}));
  EXPECT_EQ(spec(s, "widths").type, ParamType::IntList);
  EXPECT_EQ(spec(s, "widths").def, "[]");
  EXPECT_FALSE(spec(s, "widths").in_id_at_default);
  ASSERT_TRUE(spec(s, "count").hi.has_value());
  EXPECT_EQ(*spec(s, "count").hi, 9.0);
  EXPECT_EQ(spec(s, "count").doc, "a count");
}

TEST(ConfigFields, DefaultTextsReadBackAsTheMembersBitForBit) {
  const ParamSet p = ParamSet::parse(schema_of(params()), {}, "test", "here");
  const Config c = config_of(params(), p);
  EXPECT_EQ(c, Config{});
  for (const double v : {0.1, 1.0 / 3.0, 1e-8, 6.02214076e23, 0.0, -2.5, 1e300})
    EXPECT_EQ(parse_double(param_detail::default_text(v)), v) << param_detail::default_text(v);
}

TEST(ConfigFields, GivenValuesFillTheirMembers) {
  const RawParams raw = {{"rate", {"0.5", "m.yaml:3:9"}},
                         {"count", {"3", "m.yaml:4:9"}},
                         {"on", {"false", "m.yaml:5:9"}},
                         {"colour", {"red", "m.yaml:6:9"}},
                         {"widths", {"[120, 84]", "m.yaml:7:9"}}};
  const Config c = config_of(params(), ParamSet::parse(schema_of(params()), raw, "test", "here"));
  EXPECT_EQ(c.rate, 0.5);
  EXPECT_EQ(c.count, 3);
  EXPECT_FALSE(c.on);
  EXPECT_EQ(c.colour, Colour::red);
  EXPECT_EQ(c.widths, (std::vector<int>{120, 84}));
  EXPECT_EQ(c.scale, 1.0 / 255.0);  // not given: the member's default
}

TEST(ConfigFields, TheTablesRangesAreValidated) {
  const RawParams raw = {{"count", {"12", "m.yaml:4:9"}}};
  try {
    (void)ParamSet::parse(schema_of(params()), raw, "test", "here");
    FAIL() << "count 12 above its range was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("m.yaml:4:9"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace erts
