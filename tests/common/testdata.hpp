// The test data carried in the repository (tests/data/, see tests/data/README.md): the
// Gymnasium recordings and numpy's generator outputs. Every reader throws a std::runtime_error
// naming the path of a missing or unreadable file, which GoogleTest reports as that test's
// failure; an empty file is reported the same way, so that no test indexes into nothing.
#pragma once
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace erts_test {

// The folder is tests/data of the source tree; the environment variable ERTS_TESTDATA_DIR, when
// set, replaces it (to check how a test fails without its data).
inline std::string testdata_path(const std::string& relative) {
  const char* dir = std::getenv("ERTS_TESTDATA_DIR");
  return std::string(dir && *dir ? dir : ERTS_TESTDATA_DIR) + "/" + relative;
}
inline std::string gym_path(const std::string& file) { return testdata_path("gymnasium/" + file); }

inline nlohmann::json load_json_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("test data missing: cannot open " + path);
  nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  if (j.is_discarded()) throw std::runtime_error("test data unreadable: not JSON: " + path);
  return j;
}

// One JSON document per line; at least one.
inline std::vector<nlohmann::json> load_jsonl_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("test data missing: cannot open " + path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(f, line);) {
    if (line.empty()) continue;
    out.push_back(nlohmann::json::parse(line, nullptr, false));
    if (out.back().is_discarded())
      throw std::runtime_error("test data unreadable: line " + std::to_string(out.size()) +
                               " is not JSON: " + path);
  }
  if (out.empty()) throw std::runtime_error("test data empty: " + path);
  return out;
}

inline nlohmann::json load_gym_json(const std::string& file) { return load_json_file(gym_path(file)); }
inline std::vector<nlohmann::json> load_gym_jsonl(const std::string& file) {
  return load_jsonl_file(gym_path(file));
}

}  // namespace erts_test
