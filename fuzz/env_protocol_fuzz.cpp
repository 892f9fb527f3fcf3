// Fuzz target: the JSON-lines env protocol (study/env_protocol.cpp), as `erts env ID --set ...`
// serves it. The input's first byte picks the env (its index among the registry's ids, modulo
// their number); then lines: leading lines that start with "--set " are --set arguments, the
// rest are requests, answered one line each.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "envs/registry.hpp"
#include "fuzz/fuzz_common.hpp"
#include "study/env_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto& reg = erts::envs::env_registry();
  const auto ids = reg.ids();
  const std::string& id = ids[data[0] % ids.size()];
  std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::vector<std::string> sets;
  std::size_t pos = 0;
  while (rest.compare(pos, 6, "--set ") == 0) {
    std::size_t end = rest.find('\n', pos);
    if (end == std::string::npos) end = rest.size();
    sets.push_back(rest.substr(pos + 6, end - pos - 6));
    pos = end < rest.size() ? end + 1 : end;
  }
  std::istringstream in(rest.substr(pos));
  std::ostringstream out;
  erts::fuzz::expect_only_bad_input([&] {
    std::ostringstream err_sink;
    auto* old = std::cerr.rdbuf(err_sink.rdbuf());  // the unknown-id / bad --set message
    try {
      erts::cli::run_env_protocol(reg, id, sets, in, out);
    } catch (...) {
      std::cerr.rdbuf(old);
      throw;
    }
    std::cerr.rdbuf(old);
  });
  return 0;
}
