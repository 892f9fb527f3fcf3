// Readers for ../shared/testdata/gymnasium (recorded from Gymnasium 3f0476a8c, numpy 1.24).
#pragma once
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace erts::testdata {

inline std::string gym_path(const std::string& file) {
  return std::string(ERTS_SHARED_DIR) + "/testdata/gymnasium/" + file;
}

inline nlohmann::json load_json(const std::string& file) {
  std::ifstream f(gym_path(file));
  if (!f) throw std::runtime_error("cannot open " + gym_path(file));
  return nlohmann::json::parse(f);
}

// One rollout per line.
inline std::vector<nlohmann::json> load_jsonl(const std::string& file) {
  std::ifstream f(gym_path(file));
  if (!f) throw std::runtime_error("cannot open " + gym_path(file));
  std::vector<nlohmann::json> out;
  std::string line;
  while (std::getline(f, line))
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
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
