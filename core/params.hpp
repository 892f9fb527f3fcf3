// Typed, validated parameters for envs and components.
//
// Every env and component declares a Schema (one ParamSpec per manifest key: name, type,
// default, range, one line of doc). Raw values arrive as text with the place they came from
// (a manifest's file:line:col, or "--set key"), and ParamSet::parse checks them against the
// schema: an unknown key (with a "did you mean"), a wrong type or an out-of-range value is a
// BadInput whose message starts with that place. Components read typed values from the
// resulting ParamSet and never see raw text.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace erts {

// IntList: a manifest's sequence of integers ("widths: [120, 84]"), each element in [lo, hi].
enum class ParamType { Int, Double, Bool, String, Enum, IntList };
std::string_view to_string(ParamType t);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  std::string def;                   // default, as text; empty and required=true: must be given
  std::optional<double> lo, hi;      // inclusive bounds unless lo_open / hi_open
  bool lo_open = false, hi_open = false;
  std::vector<std::string> choices;  // for Enum
  std::string doc;                   // one line; say where the default comes from
  bool required = false;
  // false: at its default the key is left out of the canonical configuration (hence of the
  // trial id), given or not. For a parameter added after trials were stored whose default
  // changes nothing they computed (ppo's target_kl off): their ids stay what they were, and a
  // value other than the default still names another trial.
  bool in_id_at_default = true;
  // Where this default departs from the reference implementation the docs name for the
  // component ("CleanRL ppo.py: false, a truncation ends the return"); `erts explain` lists it
  // for every cell that runs with the default.
  std::string departs;
};
using Schema = std::vector<ParamSpec>;

// A raw value and where it came from ("manifests/x.yaml:12:5" or "--set agent.lr").
struct RawValue {
  std::string text;
  std::string where;
};
using RawParams = std::map<std::string, RawValue>;

class ParamSet {
 public:
  // Validate `raw` against `schema`. `owner` names the thing for messages ("temperature erts").
  // `where` is used for errors that have no single key (a missing required key).
  static ParamSet parse(const Schema& schema, const RawParams& raw, std::string_view owner,
                        std::string_view where = "");

  double get_double(std::string_view name) const;
  std::int64_t get_int(std::string_view name) const;
  bool get_bool(std::string_view name) const;
  const std::string& get_string(std::string_view name) const;  // String and Enum
  const std::vector<std::int64_t>& get_int_list(std::string_view name) const;
  bool has(std::string_view name) const;        // the schema declares it
  bool was_given(std::string_view name) const;  // set by the user, not defaulted
  std::string where(std::string_view name) const;

  // Canonical text of every value (defaults filled in, numbers printed %.17g), sorted by key:
  // what a trial's config hash and store row are computed from.
  const std::map<std::string, std::string>& canonical() const { return canonical_; }

 private:
  struct Value {
    ParamType type;
    double d = 0;
    std::int64_t i = 0;
    bool b = false;
    std::string s;
    std::vector<std::int64_t> list;
    bool given = false;
    std::string where;  // given values only; a default is at default_where_
  };
  const Value& at(std::string_view name, ParamType expect) const;
  std::map<std::string, Value, std::less<>> values_;
  std::map<std::string, std::string> canonical_;
  std::string default_where_;
};

// Strict parsers (whole string, no trailing junk). Return nullopt when the text is not one.
std::optional<double> parse_double(std::string_view s);
std::optional<std::int64_t> parse_int(std::string_view s);
std::optional<bool> parse_bool(std::string_view s);
std::string format_double(double v);  // %.17g, shortest form that round-trips is not required
// "[120, 84]" or "120, 84" -> {120, 84}; "[]" -> {}; nullopt when an element is not an integer.
std::optional<std::vector<std::int64_t>> parse_int_list(std::string_view s);

// The closest candidate by edit distance, if close enough to be a plausible typo.
std::optional<std::string> did_you_mean(std::string_view name,
                                        const std::vector<std::string>& candidates);

// Parse "key=value" (a --set argument) into key and value; throws BadInput when no '='.
std::pair<std::string, std::string> split_assignment(std::string_view arg);

}  // namespace erts
