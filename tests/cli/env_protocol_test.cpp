// `erts env` as a user drives it: the built binary (ERTS_BINARY) with piped input, checked
// against the env protocol of docs/architecture.md and Gymnasium's own recordings.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/common/erts_process.hpp"
#include "tests/common/testdata.hpp"

namespace {
using nlohmann::json;

struct EnvRun {
  int exit_code = -1;
  std::vector<std::string> lines;  // stdout, one answer per line
  std::string err;
};

// Runs `erts env <args>` with `input` on stdin.
EnvRun erts_env(const std::string& args, const std::string& input) {
  const erts_test::ProcessOut o = erts_test::run_erts("env " + args, input);
  return EnvRun{o.rc, o.lines(), o.err};
}

json parse(const std::string& line) {
  json j = json::parse(line, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << line;
  return j;
}

std::vector<json> load_jsonl(const std::string& name) { return erts_test::load_gym_jsonl(name); }

void expect_error(const std::string& line, const std::string& what) {
  json j = parse(line);
  ASSERT_TRUE(j.contains("error")) << what << ": " << line;
  EXPECT_EQ(j.size(), 1u) << line;
  EXPECT_TRUE(j["error"].is_string());
}

// A missing recording is a failure that names the file, not a crash (the replays index into it).
TEST(EnvProtocol, MissingRecordingIsAnErrorNamingThePath) {
  try {
    load_jsonl("NoSuchEnv-v0.jsonl");
    ADD_FAILURE() << "no error for a missing recording";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(erts_test::gym_path("NoSuchEnv-v0.jsonl")), std::string::npos)
        << e.what();
  }
}

TEST(EnvProtocol, SpacesMatchGymnasium) {
  const json sp = erts_test::load_gym_json("spaces.json");
  for (const char* id : {"CartPole-v1", "Pendulum-v1", "Acrobot-v1"}) {
    EnvRun r = erts_env(id, "{\"cmd\":\"spaces\"}\n");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(r.lines.size(), 1u);
    json j = parse(r.lines[0]);
    const json& e = sp["envs"][id];
    EXPECT_EQ(j["max_episode_steps"], e["max_episode_steps"]);
    EXPECT_EQ(j["observation"]["shape"], e["observation_space"]["shape"]);
    // Bounds are the float32 values: printed %.17g they parse back to the same doubles, and
    // infinite ones are the strings "inf" / "-inf", as in spaces.json.
    EXPECT_EQ(j["observation"]["low"], e["observation_space"]["low"]) << id;
    EXPECT_EQ(j["observation"]["high"], e["observation_space"]["high"]) << id;
    if (e["action_space"]["type"] == "Discrete") {
      EXPECT_EQ(j["action"], json({{"n", e["action_space"]["n"]}}));
    } else {
      EXPECT_EQ(j["action"]["low"], e["action_space"]["low"]);
      EXPECT_EQ(j["action"]["high"], e["action_space"]["high"]);
    }
  }
}

// Replays a recorded rollout through the protocol: every obs and reward exactly.
void replay(const std::string& id, const json& rec, std::size_t max_steps) {
  std::string input = "{\"cmd\":\"reset\",\"seed\":" + rec["seed"].dump() + "}\n";
  const std::size_t n = std::min(max_steps, rec["actions"].size());
  for (std::size_t t = 0; t < n; ++t)
    input += "{\"cmd\":\"step\",\"action\":" + rec["actions"][t].dump() + "}\n";
  EnvRun r = erts_env(id, input);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.lines.size(), n + 1);
  EXPECT_EQ(parse(r.lines[0])["obs"], rec["reset_obs"]);
  for (std::size_t t = 0; t < n; ++t) {
    json j = parse(r.lines[t + 1]);
    ASSERT_EQ(j["obs"], rec["obs"][t]) << "step " << t;
    ASSERT_EQ(j["reward"].get<double>(), rec["rewards"][t].get<double>()) << "step " << t;
    ASSERT_EQ(j["terminated"], rec["terminated"][t]);
    ASSERT_EQ(j["truncated"], rec["truncated"][t]);
  }
}

TEST(EnvProtocol, RolloutsMatchGymnasiumRecordings) {
  replay("CartPole-v1", load_jsonl("CartPole-v1.jsonl")[0], 1000);
  replay("Pendulum-v1", load_jsonl("Pendulum-v1.jsonl")[1], 60);
  replay("MountainCarContinuous-v0", load_jsonl("MountainCarContinuous-v0.scripted.jsonl")[0], 1000);
}

TEST(EnvProtocol, EveryMalformedRequestAnswersAnErrorAndTheSessionGoesOn) {
  const std::string input =
      "{\"cmd\":\"step\",\"action\":0}\n"      // 0: step before the first reset
      "this is not json\n"                       // 1: bad JSON
      "[1,2]\n"                                  // 2: not an object
      "{\"cmd\":\"jump\"}\n"                     // 3: unknown cmd
      "{\"action\":1}\n"                         // 4: no cmd
      "{\"cmd\":\"reset\",\"seed\":1.0}\n"       // 5: float seed
      "{\"cmd\":\"reset\",\"seed\":-3}\n"        // 6: negative seed
      "{\"cmd\":\"reset\",\"seed\":0}\n"         // 7: ok
      "{\"cmd\":\"step\",\"action\":1.0}\n"      // 8: 1.0 is not an integer
      "{\"cmd\":\"step\",\"action\":\"1\"}\n"    // 9: a string
      "{\"cmd\":\"step\",\"action\":true}\n"     // 10: a bool
      "{\"cmd\":\"step\",\"action\":[1]}\n"      // 11: an array
      "{\"cmd\":\"step\",\"action\":2}\n"        // 12: out of range
      "{\"cmd\":\"step\",\"action\":-1}\n"       // 13: out of range
      "{\"cmd\":\"step\"}\n"                     // 14: no action
      "{\"cmd\":\"step\",\"action\":NaN}\n"      // 15: NaN (not JSON)
      "{\"cmd\":\"step\",\"action\":1,\"x\":2}\n"  // 16: unknown key
      "\n"                                       // 17: empty line
      "{\"cmd\":\"step\",\"action\":1}\n";       // 18: ok, continues from the reset above
  EnvRun r = erts_env("CartPole-v1", input);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.lines.size(), 19u);
  for (int i : {0, 1, 2, 3, 4, 5, 6, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17})
    expect_error(r.lines[i], "line " + std::to_string(i));
  EXPECT_NE(r.lines[0].find("reset"), std::string::npos);
  EXPECT_TRUE(parse(r.lines[7]).contains("obs"));
  // The errors left the env untouched: the step equals the first step of a clean session.
  EnvRun clean = erts_env("CartPole-v1", "{\"cmd\":\"reset\",\"seed\":0}\n{\"cmd\":\"step\",\"action\":1}\n");
  ASSERT_EQ(clean.lines.size(), 2u);
  EXPECT_EQ(r.lines[7], clean.lines[0]);
  EXPECT_EQ(r.lines[18], clean.lines[1]);
}

TEST(EnvProtocol, ContinuousActionsAreFloat32AndClippedAsGymnasium) {
  const std::string reset = "{\"cmd\":\"reset\",\"seed\":5}\n";
  EnvRun r = erts_env("Pendulum-v1",
                   reset + "{\"cmd\":\"step\",\"action\":[1.0,2.0]}\n"  // wrong length
                       "{\"cmd\":\"step\",\"action\":1.5}\n"             // not an array
                       "{\"cmd\":\"step\",\"action\":[\"1\"]}\n"         // not a number
                       "{\"cmd\":\"step\",\"action\":[1e39]}\n"          // inf as float32
                       "{\"cmd\":\"step\",\"action\":[]}\n"              // empty
                       "{\"cmd\":\"step\",\"action\":[7.5]}\n");         // clipped to 2
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.lines.size(), 7u);
  for (int i = 1; i <= 5; ++i) expect_error(r.lines[i], "line " + std::to_string(i));
  EnvRun clipped = erts_env("Pendulum-v1", reset + "{\"cmd\":\"step\",\"action\":[2]}\n");
  EXPECT_EQ(r.lines[6], clipped.lines[1]);
  // 0.1 reaches the env as float32(0.1), exactly as 0.10000000149011612 does.
  EnvRun a = erts_env("Pendulum-v1", reset + "{\"cmd\":\"step\",\"action\":[0.1]}\n");
  EnvRun b = erts_env("Pendulum-v1", reset + "{\"cmd\":\"step\",\"action\":[0.10000000149011612]}\n");
  EXPECT_EQ(a.lines[1], b.lines[1]);
  // Observations are float32 values: each parses to a double that float32 represents exactly.
  const auto answer = parse(a.lines[1]);  // a named object: a temporary would die before the loop
  for (const auto& v : answer["obs"]) {
    const double d = v.get<double>();
    EXPECT_EQ(static_cast<double>(static_cast<float>(d)), d);
  }
}

TEST(EnvProtocol, StepAfterTheEpisodeEndedIsAnErrorUntilReset) {
  EnvRun r = erts_env("MountainCar-v0 --set max_episode_steps=2",
                   "{\"cmd\":\"spaces\"}\n{\"cmd\":\"reset\",\"seed\":3}\n"
                   "{\"cmd\":\"step\",\"action\":0}\n{\"cmd\":\"step\",\"action\":0}\n"
                   "{\"cmd\":\"step\",\"action\":0}\n{\"cmd\":\"reset\"}\n"
                   "{\"cmd\":\"step\",\"action\":2}\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.lines.size(), 7u);
  EXPECT_EQ(parse(r.lines[0])["max_episode_steps"], 2);
  EXPECT_EQ(parse(r.lines[2])["truncated"], false);
  EXPECT_EQ(parse(r.lines[3])["truncated"], true);
  expect_error(r.lines[4], "after the end");
  EXPECT_TRUE(parse(r.lines[5]).contains("obs"));  // unseeded reset continues the generator
  EXPECT_EQ(parse(r.lines[6])["truncated"], false);
}

TEST(EnvProtocol, UnseededResetsContinueTheGenerator) {
  // Gymnasium: reset(seed=0) then reset() draws the next numbers from the same np_random.
  EnvRun r = erts_env("CartPole-v1", "{\"cmd\":\"reset\",\"seed\":0}\n{\"cmd\":\"reset\"}\n"
                                  "{\"cmd\":\"reset\",\"seed\":0}\n{\"cmd\":\"reset\"}\n");
  ASSERT_EQ(r.lines.size(), 4u);
  EXPECT_NE(r.lines[0], r.lines[1]);
  EXPECT_EQ(r.lines[0], r.lines[2]);
  EXPECT_EQ(r.lines[1], r.lines[3]);
  // The first unseeded reset seeds from entropy: two sessions differ.
  EnvRun a = erts_env("CartPole-v1", "{\"cmd\":\"reset\"}\n"), b = erts_env("CartPole-v1", "{\"cmd\":\"reset\"}\n");
  EXPECT_NE(a.lines[0], b.lines[0]);
}

TEST(EnvProtocol, ShapedMountainCarReportsTheTrueReward) {
  EnvRun r = erts_env("MountainCar-v0 --set reward_shaping=true --set shaping_gamma=0.9",
                   "{\"cmd\":\"reset\",\"seed\":0}\n{\"cmd\":\"step\",\"action\":2}\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json j = parse(r.lines[1]);
  EXPECT_EQ(j["info"]["true_reward"], -1.0);
  EXPECT_NE(j["reward"].get<double>(), -1.0);
}

TEST(EnvProtocol, EofExitsZeroAndEmptyInputAnswersNothing) {
  EnvRun r = erts_env("Acrobot-v1", "");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(r.lines.empty());
}

TEST(EnvProtocol, UnknownEnvIdExitsTwoListingKnownIds) {
  EnvRun r = erts_env("CartPole-v9", "{\"cmd\":\"spaces\"}\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.lines.empty());
  EXPECT_NE(r.err.find("CartPole-v9"), std::string::npos);
  for (const char* id : {"CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Acrobot-v1",
                         "Pendulum-v1"})
    EXPECT_NE(r.err.find(id), std::string::npos) << id;
}

TEST(EnvProtocol, SetIsValidatedByTheEnvsSchema) {
  EnvRun bad_key = erts_env("CartPole-v1 --set max_episod_steps=5", "");
  EXPECT_EQ(bad_key.exit_code, 2);
  EXPECT_NE(bad_key.err.find("max_episod_steps"), std::string::npos);
  EXPECT_NE(bad_key.err.find("max_episode_steps"), std::string::npos);  // did you mean
  EnvRun bad_value = erts_env("Acrobot-v1 --set integrator=euler", "");
  EXPECT_EQ(bad_value.exit_code, 2);
  EnvRun bad_type = erts_env("Pendulum-v1 --set dt=fast", "");
  EXPECT_EQ(bad_type.exit_code, 2);
  EnvRun no_eq = erts_env("Pendulum-v1 --set dt", "");
  EXPECT_EQ(no_eq.exit_code, 2);
  EnvRun ok = erts_env("Pendulum-v1 --set max_episode_steps=3 --set integrator=cvode",
                    "{\"cmd\":\"spaces\"}\n{\"cmd\":\"reset\",\"seed\":1}\n"
                    "{\"cmd\":\"step\",\"action\":[0.5]}\n");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  ASSERT_EQ(ok.lines.size(), 3u);
  EXPECT_EQ(parse(ok.lines[0])["max_episode_steps"], 3);
  EXPECT_TRUE(parse(ok.lines[2]).contains("obs"));
}

}  // namespace
