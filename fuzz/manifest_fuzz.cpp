// Fuzz target: the manifest loader. The input is a manifest's YAML text, written to
// <scratch>/manifests/m.yaml beside a copy of manifests/defaults/ (so `include:
// [defaults/dqn.yaml]` resolves as in the repository) and loaded as `erts explain` loads it:
// load_study_detailed (includes, design expansion, validation of every cell, ids), then
// printed by print_explain when the study is small.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz/fuzz_common.hpp"
#include "study/cli.hpp"
#include "study/manifest.hpp"

namespace {
std::filesystem::path g_manifest;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  const fs::path dir = erts::fuzz::scratch_dir("manifest") / "manifests";
  fs::create_directories(dir);
  fs::copy(fs::path(ERTS_SOURCE_DIR) / "manifests" / "defaults", dir / "defaults",
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  g_manifest = dir / "m.yaml";
  erts::fuzz::limit_study_size();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  erts::fuzz::write_file(g_manifest, {reinterpret_cast<const char*>(data), size});
  erts::fuzz::expect_only_bad_input([] {
    auto loaded = erts::study::load_study_detailed(g_manifest.string(), {}, std::nullopt,
                                                   erts::component_registry(),
                                                   erts::envs::env_registry());
    erts::fuzz::explain_if_small(loaded);
  });
  return 0;
}
