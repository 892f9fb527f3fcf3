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
  g_manifest = erts::fuzz::manifest_beside_defaults("manifest");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  erts::fuzz::write_file(g_manifest, {reinterpret_cast<const char*>(data), size});
  erts::fuzz::load_and_explain(g_manifest, {});
  return 0;
}
