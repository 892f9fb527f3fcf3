// `erts verify DIR [--trials K] [--jobs N]`: recompute every stored digest from the stored curves
// and final parameters (catching an edited or corrupted store), then re-run K stored trials
// (default: all finished ones; K < all picks K spread evenly over the design order), each from
// its own stored configuration, and compare each digest bit for bit with the stored one. Exit 0 when all match; 1 naming the trials that
// differ; 2 when DIR holds no store. Failed trials are not re-run (a wall-time failure is not
// reproducible by nature); verify re-runs without the wall-time limit.
#include <iostream>
#include <memory>

#include "study/cli.hpp"
#include "study/scheduler.hpp"

namespace erts::cli {

Command add_verify_command(CLI::App& app) {
  struct Args {
    std::string dir;
    int trials = 0;
    int jobs = 0;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "verify", "Check stored digests against the stored curves, re-run stored trials and check that every digest is bit-identical");
  sub->add_option("DIR", a->dir, "a study's output directory (holding results.sqlite)")->required();
  sub->add_option("--trials", a->trials, "re-run K trials spread over the study (default: all)")
      ->check(at_least_one());
  sub->add_option("--jobs", a->jobs, "parallel worker processes (default: the machine's cores)")
      ->check(at_least_one());
  return {sub, [a] {
            auto sum = study::verify_study(a->dir, static_cast<std::size_t>(a->trials),
                                           study::default_registries(), a->jobs, std::cout);
            if (sum.unchecked)
              std::cerr << "erts verify: " << sum.unchecked
                        << " trial(s) have no stored parameters (a store from an older erts): "
                           "their stored curves were not checked against their digests\n";
            if (sum.skipped_failed)
              std::cerr << "erts verify: " << sum.skipped_failed
                        << " failed trial(s) not re-run\n";
            if (sum.mismatches.empty()) {
              std::cerr << "erts verify: " << sum.checked << " of " << sum.stored
                        << " stored trial(s) re-run, every digest bit-identical\n";
              return 0;
            }
            std::cerr << "erts verify: " << sum.mismatches.size() << " of " << sum.stored
                      << " trial(s) differ (" << sum.checked << " re-run):\n";
            for (const auto& m : sum.mismatches) std::cerr << "  " << m << "\n";
            return 1;
          }};
}

}  // namespace erts::cli
