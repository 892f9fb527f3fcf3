// `erts report DIR`: regenerate report.md, tables/ and plots/ of a study directory from its
// result store alone (study/store.hpp), without training. Works while a run is writing (the
// store is read-only here). Exit 0 when the report is written; 2 when DIR holds no store or
// the manifest's metrics/report sections are malformed (BadInput from either); 1, writing
// nothing, when a stored digest does not match its stored curves and parameters (an edited or
// corrupted store: `erts verify DIR` says more).
#include <iostream>
#include <memory>

#include "reports/report.hpp"
#include "study/cli.hpp"
#include "study/store.hpp"
#include "study/unfinished.hpp"
#include "study/suite.hpp"

namespace erts::cli {

namespace {
int report_one(const std::string& dir) {
  StudyResults r = study::load_results(dir);
  r.unfinished = study::load_unfinished(dir, r, std::cerr);
  const study::DigestCheck dc = study::check_stored_digests(r);
  if (!dc.mismatches.empty()) {
    std::cerr << "erts report: " << dir << ": refusing to report: " << dc.mismatches.size()
              << " trial(s) whose stored curves do not match their digests (edited or "
                 "corrupted; `erts verify` says more, or rerun the trials into a new --out):\n";
    for (const auto& m : dc.mismatches) std::cerr << "  " << m << "\n";
    return 1;
  }
  if (dc.unchecked)
    std::cerr << "erts report: " << dc.unchecked
              << " trial(s) have no stored parameters (a store from an older erts): their "
                 "curves could not be checked against their digests\n";
  write_report(r, dir);
  std::cout << "erts report: wrote " << dir << "/report.md (" << r.trials.size() << " trials)\n";
  return 0;
}
}  // namespace

Command add_report_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("report", "Regenerate tables and plots of DIR from its result store");
  sub->add_option("DIR", *dir,
                  "study directory holding results.sqlite (as written by erts run), or a suite's "
                  "folder (out/paper): every study's report and the suite's")
      ->required();
  return {sub, [dir]() {
            // A suite's folder (out/paper): every study's report, then the suite's.
            if (auto suite = study::find_suite_folder(*dir)) {
              std::vector<std::string> bad;
              for (const auto& d : suite->study_dirs)
                if (report_one(d) != 0) bad.push_back(d);
              if (!bad.empty()) return 1;
              study::write_suite_report(suite->suite, *dir, suite->study_dirs);
              std::cout << "erts report: wrote " << *dir << "/report.md (suite of "
                        << suite->study_dirs.size() << " studies)\n";
              return 0;
            }
            return report_one(*dir);
          }};
}

}  // namespace erts::cli
