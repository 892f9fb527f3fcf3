// Fuzz target: the `--set path=value` parser. Each input line is one --set argument, applied
// to a fixed small manifest (the smoke study's base, three variants) as `erts explain --set ...`
// applies them: split_assignment, the value's YAML, the path, the override rule, validation.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_common.hpp"
#include "study/cli.hpp"
#include "study/manifest.hpp"

namespace {
std::filesystem::path g_manifest;

constexpr const char* kManifest = R"(study: set-fuzz
include: [defaults/dqn.yaml]
base:
  env: {id: CartPole-v1}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0, window: 100}
  budget: {env_steps: 2000, wall_s: 120}
design:
  type: variants
  variants:
    "Fixed tau=1.0": {temperature: {type: fixed, tau: 1.0}}
    "Anneal": {temperature: {type: linear_anneal, tau_start: 2.0, tau_end: 0.1}}
    "ERTS": {}
seeds: 2
eval: {every: 500, episodes: 5, policy: behaviour}
)";
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_manifest = erts::fuzz::manifest_beside_defaults("set");
  erts::fuzz::write_file(g_manifest, kManifest);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> sets;
  std::string cur;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '\n') {
      sets.push_back(cur);
      cur.clear();
    } else {
      cur += static_cast<char>(data[i]);
    }
  }
  if (!cur.empty() || sets.empty()) sets.push_back(cur);
  erts::fuzz::load_and_explain(g_manifest, sets);
  return 0;
}
