// `erts run --reuse DIR`: a full factorial copies in the trials its half fraction already ran
// (same trial ids), runs only the other half, and ends with exactly the digests of running it
// all; a store from another build, with another evaluation protocol or with a corrupted trial
// is refused before anything is copied or run.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <fstream>
#include <string>

#include "reports/effects.hpp"
#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;
using erts_test::q;

std::string manifest(const std::string& study, const std::string& type, const std::string& extra,
                     int eval_every = 300) {
  return "study: " + study + R"(
base:
  env: {id: CartPole-v1}
  agent: {type: dqn, learning_starts: 100}
  temperature: {type: fixed}
  torso: {type: mlp, width: 32, depth: 2}
  replay: {type: uniform, capacity: 1000}
  budget: {env_steps: 600}
design:
  type: )" + type + R"(
  factors:
    agent.lr: [1e-3, 3e-3]
    agent.gamma: [0.99, 0.95]
    temperature.tau: [0.5, 1.0]
)" + extra + R"(seeds: 2
eval: {every: )" + std::to_string(eval_every) + R"(, episodes: 2}
metrics: [peak(eval_return)]
)";
}

// One SQL statement on a store with SQLite's default VFS (as erts opens a local store).
void sql(const fs::path& db_path, const std::string& statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, statement.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

struct Dirs {
  fs::path root = erts_test::fresh_dir("reuse");
  std::string write(const std::string& name, const std::string& text) {
    fs::create_directories(root);
    std::ofstream(root / name) << text;
    return (root / name).string();
  }
  std::string out(const std::string& name) const { return (root / name).string(); }
  ~Dirs() { fs::remove_all(root); }
};

TEST(Reuse, AFullFactorialReusesItsHalfFractionsTrials) {
  Dirs d;
  const std::string half = d.write("half.yaml", manifest("half", "fractional_factorial", "  generators: {C: AB}\n"));
  const std::string full = d.write("full.yaml", manifest("full", "full_factorial", "") + R"(report:
  effects:
    order: 2
    fractions: [{name: "the half fraction C = AB", generators: {C: AB}}]
)");
  auto r = erts_test::run_erts("run " + q(half) + " --out " + q(d.out("half")) + " --jobs 2");
  ASSERT_EQ(r.rc, 0) << r.err;
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("full")) + " --jobs 2 --allow-dirty --reuse " + q(d.out("half")));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("reused 8 finished trial(s) of " + d.out("half")), std::string::npos) << r.err;
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("fresh")) + " --jobs 2");
  ASSERT_EQ(r.rc, 0) << r.err;

  const auto dh = erts_test::digests(d.out("half")), df = erts_test::digests(d.out("full")),
             dfresh = erts_test::digests(d.out("fresh"));
  EXPECT_EQ(dh.size(), 8u);
  EXPECT_EQ(df.size(), 16u);
  EXPECT_EQ(df, dfresh);  // reusing gives what running everything gives, bit for bit
  for (const auto& [k, v] : dh) {
    ASSERT_TRUE(df.count(k)) << k;
    EXPECT_EQ(df.at(k), v) << k;
  }
  // Its report sets the half fraction (its own reused cells) beside the whole design; in a
  // 2^(3-1) of resolution III the fraction's main effects are aliased with two-way interactions.
  const std::string md = erts_test::slurp(d.out("full") + "/report.md");
  EXPECT_NE(md.find("## Effects: the whole design beside the half fraction C = AB"), std::string::npos) << md;
  EXPECT_NE(md.find("8 trials in 4 cells (the same trials)"), std::string::npos) << md;
  EXPECT_NE(md.find("aliased with BC"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(d.out("full") + "/tables/effects_beside.csv"));
  // The fraction the report analyses is exactly the half fraction study's trials, also when
  // the design's first cell has not been stored.
  {
    erts::StudyResults whole = erts::study::load_results(d.out("full"));
    const erts::reports::FractionSpec half_spec{"half", {{"C", "AB"}}};
    std::set<std::string> got, want;
    for (const auto& t : erts::reports::fraction_of(whole, half_spec).trials) got.insert(t.trial_id);
    for (const auto& t : erts::study::load_results(d.out("half")).trials) want.insert(t.trial_id);
    EXPECT_EQ(got, want);
    const std::string first = whole.cells.front();
    std::erase_if(whole.trials, [&](const erts::TrialResult& t) { return t.cell == first; });
    got.clear();
    for (const auto& t : erts::reports::fraction_of(whole, half_spec).trials) got.insert(t.trial_id);
    std::set<std::string> want_rest, in_first;
    for (const auto& t : erts::study::load_results(d.out("full")).trials)
      if (t.cell == first) in_first.insert(t.trial_id);
    for (const auto& id : want)
      if (!in_first.count(id)) want_rest.insert(id);
    // (The all-low first cell is not in the principal half, C = AB = +1: without it the first
    // stored trial has C high, which the signs must not be taken from.)
    EXPECT_FALSE(in_first.empty());
    EXPECT_EQ(got, want_rest);
  }
  // The copy is a trial of the full study: verify re-runs one and finds it identical.
  r = erts_test::run_erts("verify " + q(d.out("full")) + " --trials 16");
  EXPECT_EQ(r.rc, 0) << r.out << r.err;
  // A rerun finds everything done.
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("full")) + " --jobs 2 --allow-dirty --reuse " + q(d.out("half")));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("reused 0 finished trial(s)"), std::string::npos) << r.err;
}

TEST(Reuse, RefusesAnotherBuildAnotherProtocolOrACorruptStore) {
  Dirs d;
  const std::string half = d.write("half.yaml", manifest("half", "fractional_factorial", "  generators: {C: AB}\n"));
  const std::string full = d.write("full.yaml", manifest("full", "full_factorial", ""));
  const std::string other_eval = d.write("full2.yaml", manifest("full", "full_factorial", "", 200));
  auto r = erts_test::run_erts("run " + q(half) + " --out " + q(d.out("half")) + " --jobs 2");
  ASSERT_EQ(r.rc, 0) << r.err;

  r = erts_test::run_erts("run " + q(other_eval) + " --out " + q(d.out("a")) + " --jobs 2 --allow-dirty --reuse " + q(d.out("half")));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("its evaluation protocol differs"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.out("a")));

  const fs::path db = fs::path(d.out("half")) / "results.sqlite";
  // A copy of the half fraction's store, its runs' provenance edited by one json_set.
  const auto edited_copy = [&](const std::string& name, const std::string& set) {
    fs::copy(d.out("half"), d.out(name), fs::copy_options::recursive);
    sql(fs::path(d.out(name)) / "results.sqlite",
        "UPDATE runs SET provenance = json_set(provenance, " + set + ")");
  };
  edited_copy("half_copy", "'$.compiler', 'g++ 0.0'");
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("b")) + " --jobs 2 --allow-dirty --reuse " + q(d.out("half_copy")));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("was computed by another build"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.out("b")));

  // Another commit of the same code (a commit of docs or manifests): the same build.
  edited_copy("half_docs", "'$.git_commit', '0123456789012345678901234567890123456789'");
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("docs")) + " --jobs 2 --allow-dirty --reuse " + q(d.out("half_docs")));
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err.find("reused 0 finished"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("reused "), std::string::npos) << r.err;
  // Other code is another build, whatever the commit says.
  edited_copy("half_code", "'$.code_tree', 'another'");
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("code")) + " --jobs 2 --allow-dirty --reuse " + q(d.out("half_code")));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("was computed by another build"), std::string::npos) << r.err;

  // A build of unknown commit (not built in a checkout), and a dirty one without --allow-dirty.
  edited_copy("half_unknown", "'$.git_commit', 'unknown'");
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("u")) + " --jobs 2 --allow-dirty --reuse " + q(d.out("half_unknown")));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("build of unknown commit"), std::string::npos) << r.err;
  edited_copy("half_dirty", "'$.git_dirty', 'true'");
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("v")) + " --jobs 2 --reuse " + q(d.out("half_dirty")));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("uncommitted changes"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.out("u")));
  EXPECT_FALSE(fs::exists(d.out("v")));

  sql(db, "UPDATE trials SET digest = '0000000000000000' WHERE rowid = 1");
  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("c")) + " --jobs 2 --allow-dirty --reuse " + q(d.out("half")));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("do not match their digests"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.out("c")));

  r = erts_test::run_erts("run " + q(full) + " --out " + q(d.out("e")) + " --reuse " + q(d.out("nowhere")));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
}

}  // namespace
