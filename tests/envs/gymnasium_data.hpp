// Readers for tests/data/gymnasium (recorded from Gymnasium 3f0476a8c, numpy 1.24; see
// tests/data/README.md).
#pragma once
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/common/testdata.hpp"

namespace erts::testdata {

inline std::string gym_path(const std::string& file) { return erts_test::gym_path(file); }
inline nlohmann::json load_json(const std::string& file) { return erts_test::load_gym_json(file); }
// One rollout per line.
inline std::vector<nlohmann::json> load_jsonl(const std::string& file) {
  return erts_test::load_gym_jsonl(file);
}

// A bound: a number or the strings "inf" / "-inf".
inline double bound_value(const nlohmann::json& v) {
  if (v.is_string()) {
    const auto s = v.get<std::string>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    throw std::runtime_error("bad bound " + s);
  }
  return v.get<double>();
}

}  // namespace erts::testdata
