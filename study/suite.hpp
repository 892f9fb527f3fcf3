// A suite manifest runs several studies, one after another, each into its own folder, and
// writes an index report that gathers their tables (`make study` runs manifests/paper.yaml):
//
//   suite: paper                                  # names out/<suite>
//   title: "Every table of the paper erts can run"
//   studies: [table1_cartpole_dqn.yaml, table2_mountaincar_dqn.yaml, table3_grpo.yaml]
//
// Study paths are relative to the suite file. `--set` and `--seeds` reach every study. Each
// study's results live in <out>/<study name>/ (resumable on its own, `erts report` works on
// each), and <out>/report.md links them and repeats their tables.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace erts::study {

struct Suite {
  std::string name, title, path;
  std::vector<std::string> studies;  // resolved manifest paths
};

// nullopt when the file is an ordinary study manifest (no `suite:` key). BadInput with
// file:line:col for a malformed suite (unknown key, missing study file, empty list).
std::optional<Suite> load_suite(const std::string& path);

// <out>/report.md: the suite's title, then each study's report.md body (from its tables
// section on), with its links re-rooted into the study's folder.
// Also writes <out>/suite.json (name, title, path, study folders) so that `erts report <out>`
// can regenerate the suite report without the manifest.
void write_suite_report(const Suite& s, const std::string& out,
                        const std::vector<std::string>& study_dirs);

inline constexpr const char* kSuiteFile = "suite.json";

// A suite's output folder: no results.sqlite of its own, study folders inside (as suite.json
// lists them, or every sub-folder holding a results.sqlite). nullopt for anything else.
struct SuiteFolder {
  Suite suite;
  std::vector<std::string> study_dirs;
};
std::optional<SuiteFolder> find_suite_folder(const std::string& dir);

}  // namespace erts::study
