// `erts verify DIR [--trials K] [--jobs N]`: recompute every stored digest from the stored curves
// and final parameters (catching an edited or corrupted store), then re-run K stored trials
// (default: all finished ones; K < all picks K spread evenly over the design order), each from
// its own stored configuration, and compare each digest bit for bit with the stored one. Exit 0 when all match; 1 naming the trials that
// differ; 2 when DIR holds no store. Failed trials are not re-run (a wall-time failure is not
// reproducible by nature); verify re-runs without the wall-time limit.
//
// `erts verify --against REPORT [--trials K] [--max-trial-seconds S] [--jobs N]`: no store; re-run
// K of the finished trials a committed report lists (those it reports at most S seconds of wall
// time for) from the manifest it names, and compare each digest with the report's
// (study/verify_report.hpp). Exit 0 when all match, 1 naming those that differ, 2 on bad input.
#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "study/cli.hpp"
#include "study/scheduler.hpp"
#include "study/verify_report.hpp"

namespace erts::cli {
namespace {

template <class Args>
int verify_against(const Args& a) {
  const auto sum = study::verify_report(a.against, static_cast<std::size_t>(a.trials),
                                        a.max_trial_s, study::default_registries(), a.jobs,
                                        std::cout);
  if (sum.checked == 0) {
    std::cerr << "erts verify: " << a.against << " lists " << sum.listed
              << " trial(s), none of them finished"
              << (a.max_trial_s > 0 ? " within the time limit" : "") << ": nothing re-run\n";
    return 0;
  }
  if (sum.id_changed)
    std::cerr << "erts verify: " << sum.id_changed
              << " trial(s) found by cell and seed: their trial ids differ from the report's "
                 "(the canonical configuration changed since it was written)\n";
  if (sum.mismatches.empty()) {
    std::cerr << "erts verify: " << sum.checked << " of the " << sum.listed << " trial(s) of "
              << a.against << " re-run from " << sum.manifest_path
              << ", every digest equal to the report's\n";
    return 0;
  }
  std::cerr << "erts verify: " << sum.mismatches.size() << " of " << sum.checked
            << " re-run trial(s) differ from " << a.against
            << " (regenerate it if the change is meant):\n";
  for (const auto& m : sum.mismatches) std::cerr << "  " << m << "\n";
  return 1;
}

}  // namespace

Command add_verify_command(CLI::App& app) {
  struct Args {
    std::string dir, against;
    int trials = 0;
    int jobs = 0;
    double max_trial_s = 0;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "verify", "Check stored digests against the stored curves, re-run stored trials and check that every digest is bit-identical");
  auto* dir = sub->add_option("DIR", a->dir, "a study's output directory (holding results.sqlite)");
  auto* against = sub->add_option(
      "--against", a->against,
      "instead of a store: a report erts wrote (e.g. docs/table4/report.md); its trials are re-run "
      "from the manifest it names and compared with the digests it prints");
  dir->excludes(against);
  against->excludes(dir);
  sub->add_option("--trials", a->trials, "re-run K trials spread over the study (default: all)")
      ->check(at_least_one());
  sub->add_option("--max-trial-seconds", a->max_trial_s,
                  "with --against: only trials the report says took at most S seconds")
      ->check(CLI::PositiveNumber);
  sub->add_option("--jobs", a->jobs, "parallel worker processes (default: the machine's cores)")
      ->check(at_least_one());
  return {sub, [a] {
            if (!a->against.empty()) return verify_against(*a);
            if (a->dir.empty()) throw BadInput("erts verify: give a study's DIR or --against REPORT");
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
