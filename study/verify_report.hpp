// `erts verify --against REPORT`: a committed report checked against the code that would
// regenerate it. The report names its manifest ("Study `S` from `manifests/M.yaml`") and lists
// every trial with its cell, seed, wall time and digest (its "Trials" table; the trial ids are
// in tables/trials.csv beside it). A sample of those trials is run again from the manifest, as
// it is now, and each digest compared bit for bit with the one the report prints: a change of
// the code or of the manifest that moves a committed result is caught until the report is
// regenerated.
//
// Which trials: the finished ones whose reported wall time is at most max_trial_s (0: any),
// then k of them spread evenly over the report's order (0: all). A trial is found in the
// manifest by its cell and seed; where its trial id differs from the one the report lists (the
// canonical configuration gained a key since), the digests are still compared and the line says
// so. Bad input (no such file, a suite's report, a manifest that no longer has the cell) is a
// BadInput naming the file.
#pragma once
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "study/runner.hpp"

namespace erts::study {

struct ReportTrial {
  std::string cell, status, digest, trial_id;  // trial_id: from tables/trials.csv ("" if absent)
  std::uint64_t seed = 0;
  double wall_s = 0;
};

struct ReportContents {
  std::string study, manifest;  // the manifest as the report names it (relative to the repository)
  std::vector<ReportTrial> trials;  // report order
};

// Reads report.md (and tables/trials.csv beside it when present).
ReportContents read_report(const std::string& report_path);

struct ReportVerifySummary {
  std::string manifest_path;       // as resolved
  std::size_t listed = 0;          // trials the report lists
  std::size_t eligible = 0;        // finished, within max_trial_s
  std::size_t checked = 0;
  std::size_t id_changed = 0;      // compared by cell and seed, the trial id having changed
  std::vector<std::string> mismatches;  // "cell seed S: report X, now Y"
};

ReportVerifySummary verify_report(const std::string& report_path, std::size_t k,
                                  double max_trial_s, const Registries& reg, int jobs,
                                  std::ostream& out);

}  // namespace erts::study
