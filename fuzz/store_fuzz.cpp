// Fuzz target: the store reader. The input is the bytes of a results.sqlite, written into a
// scratch study directory and read as `erts report` and `erts verify` read it: the store opened
// read-only, its evaluation protocol, every trial with its curves and parameters
// (load_results), and every stored digest checked against them (check_stored_digests).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_common.hpp"
#include "study/store.hpp"

namespace {
std::filesystem::path g_dir;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = erts::fuzz::scratch_dir("store") / "study";
  std::filesystem::create_directories(g_dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  for (const char* f : {"results.sqlite-wal", "results.sqlite-shm", "results.sqlite-journal"}) {
    std::error_code ec;
    fs::remove(g_dir / f, ec);
  }
  erts::fuzz::write_file(g_dir / "results.sqlite", {reinterpret_cast<const char*>(data), size});
  erts::fuzz::expect_only_bad_input([] {
    {
      erts::study::Store s(g_dir.string(), erts::study::Store::Mode::read);
      (void)s.eval();
    }
    const erts::StudyResults r = erts::study::load_results(g_dir.string());
    (void)erts::study::check_stored_digests(r);
  });
  return 0;
}
