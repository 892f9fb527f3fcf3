// Shared by the fuzz targets (fuzz/README.md): a private scratch directory per process, and the
// rule every target follows: a BadInput (the user is told what is wrong, exit 2) is a fine end
// for any input; any other exception escaping the code under test is a finding (abort), as are
// crashes, sanitizer reports, leaks and hangs.
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>
#include <unistd.h>

#include <sstream>

#include "core/error.hpp"
#include "study/cli.hpp"
#include "study/manifest.hpp"

namespace erts::fuzz {

// <tmp>/erts-fuzz-<pid>-<name>/, created once, removed at exit.
inline const std::filesystem::path& scratch_dir(const char* name) {
  static const std::filesystem::path dir = [name] {
    auto d = std::filesystem::temp_directory_path() /
             ("erts-fuzz-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::create_directories(d);
    static const std::filesystem::path keep = d;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return d;
  }();
  return dir;
}

inline void write_file(const std::filesystem::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", p.c_str());
    std::abort();
  }
}

// Runs `f`; BadInput is an accepted outcome, any other exception aborts (a finding).
template <class F>
void expect_only_bad_input(F&& f) {
  try {
    f();
  } catch (const BadInput&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: exception other than BadInput: %s\n", e.what());
    std::abort();
  }
}

// A short input must not ask for hours: the targets lower the loader's size limits
// (study/manifest.hpp, LoadLimits) so that an input near them is still checked in milliseconds.
inline void limit_study_size() {
  auto& l = study::load_limits();
  l.max_values = 20'000;
  l.max_cells = 2'000;
  l.max_trials = 20'000;
}

// The explain printer too, for studies small enough to print in a moment.
inline void explain_if_small(const study::LoadedStudy& loaded) {
  if (loaded.spec.cells.size() * loaded.spec.seeds.size() > 2'000) return;
  std::ostringstream out;
  cli::print_explain(loaded, out);
}

// <scratch>/manifests/ with a copy of the repository's manifests/defaults/ (so `include:
// [defaults/dqn.yaml]` resolves as it does there); returns the path of m.yaml in it, not yet
// written. Lowers the loader's limits too (limit_study_size).
inline std::filesystem::path manifest_beside_defaults(const char* name) {
  namespace fs = std::filesystem;
  const fs::path dir = scratch_dir(name) / "manifests";
  fs::create_directories(dir);
  fs::copy(fs::path(ERTS_SOURCE_DIR) / "manifests" / "defaults", dir / "defaults",
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  limit_study_size();
  return dir / "m.yaml";
}

// Loads `manifest` with `sets` as `erts explain` does (and prints it when small); a BadInput is
// a fine end, anything else a finding.
inline void load_and_explain(const std::filesystem::path& manifest,
                             const std::vector<std::string>& sets) {
  expect_only_bad_input([&] {
    auto loaded = study::load_study_detailed(manifest.string(), sets, std::nullopt,
                                             component_registry(), envs::env_registry());
    explain_if_small(loaded);
  });
}

}  // namespace erts::fuzz
