// `erts report DIR`: regenerate report.md, tables/ and plots/ of a study directory from its
// result store alone (study/store.hpp), without training. Works while a run is writing (the
// store is read-only here). Exit 0 when the report is written; 2 when DIR holds no store or
// the manifest's metrics/report sections are malformed (BadInput from either).
#include <iostream>
#include <memory>

#include "reports/report.hpp"
#include "study/cli.hpp"
#include "study/store.hpp"

namespace erts::cli {

Command add_report_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("report", "Regenerate tables and plots of DIR from its result store");
  sub->add_option("DIR", *dir, "study directory holding results.sqlite (as written by erts run)")
      ->required();
  return {sub, [dir]() {
            const StudyResults r = study::load_results(*dir);
            write_report(r, *dir);
            std::cout << "erts report: wrote " << *dir << "/report.md (" << r.trials.size()
                      << " trials)\n";
            return 0;
          }};
}

}  // namespace erts::cli
