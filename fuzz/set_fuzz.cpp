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
  namespace fs = std::filesystem;
  const fs::path dir = erts::fuzz::scratch_dir("set") / "manifests";
  fs::create_directories(dir);
  fs::copy(fs::path(ERTS_SOURCE_DIR) / "manifests" / "defaults", dir / "defaults",
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  g_manifest = dir / "m.yaml";
  erts::fuzz::write_file(g_manifest, kManifest);
  erts::fuzz::limit_study_size();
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
  erts::fuzz::expect_only_bad_input([&] {
    auto loaded = erts::study::load_study_detailed(g_manifest.string(), sets, std::nullopt,
                                                   erts::component_registry(),
                                                   erts::envs::env_registry());
    erts::fuzz::explain_if_small(loaded);
  });
  return 0;
}
