#include "study/runner.hpp"

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "components/agents/agent.hpp"
#include "components/nn/checkpoint.hpp"
#include "core/error.hpp"
#include "core/params.hpp"
#include "envs/rng/seed_sequence.hpp"

namespace erts::study {
namespace {

using Clock = std::chrono::steady_clock;

class RunnerContext final : public TrialContext {
 public:
  RunnerContext(const Trial& trial, const EvalSpec& eval, const Registries& reg, Budget budget,
                Clock::time_point start, const RunTrialOptions& opts)
      : trial_(trial), eval_(eval), reg_(reg), config_(trial.cell->config), budget_(budget),
        start_(start), opts_(opts), last_checkpoint_(start),
        root_(trial.seed), next_eval_(eval.every > 0 ? eval.every
                                                      : std::numeric_limits<std::int64_t>::max()) {
    // A configuration the loader resolved has them already; one built otherwise (a test's, a
    // stored one) gets them here, the same.
    apply_role_defaults(config_, *reg.components);
  }

  const TrialConfig& config() const override { return config_; }
  const ComponentRegistry& registry() const override { return *reg_.components; }

  std::unique_ptr<envs::Env> make_env() const override {
    const ComponentConfig& env = config().at("env");
    return reg_.envs->make(env.type, env.params, env.where);
  }

  rng::Generator stream(Stream s) const override {
    return rng::Generator(root_.child(static_cast<std::uint32_t>(s)));
  }

  TrialLog& log() override { return log_; }

  // g_trial_stop_requested: an agent that checkpoints runs on to its next checkpoint (its
  // iteration's end), then stops here; any other stops at once.
  void stop_if_requested() const {
    if (g_trial_stop_requested && (!agent_checkpoints_ || final_written_))
      throw TrialStopped(final_written_);
  }

  bool on_env_steps(std::int64_t total, Agent& agent) override {
    if (budget_.env_steps <= 0)
      throw TrialFailure("budget.env_steps is not set: the agent counts env steps");
    step(total, agent);
    return total < budget_.env_steps;
  }

  bool on_iteration(std::int64_t iteration, std::int64_t total, Agent& agent) override {
    if (budget_.iterations <= 0 && budget_.env_steps <= 0)
      throw TrialFailure("budget has neither iterations nor env_steps");
    step(total, agent);
    if (budget_.iterations > 0 && iteration >= budget_.iterations) return false;
    if (budget_.env_steps > 0 && total >= budget_.env_steps) return false;
    return true;
  }

  std::int64_t env_steps() const { return env_steps_; }

  std::string checkpoint_path() const override {
    return opts_.checkpoint_dir.empty() ? "" : latest_checkpoint(opts_.checkpoint_dir);
  }
  std::string best_checkpoint_path() const override {
    return opts_.checkpoint_dir.empty() ? "" : opts_.checkpoint_dir + "/best.ckpt";
  }
  bool checkpoint_due() override {
    if (opts_.checkpoint_dir.empty()) return false;
    agent_checkpoints_ = true;
    const auto now = Clock::now();
    if (g_trial_stop_requested) {
      final_checkpoint_ = true;  // the trial stops at its next step, once this one is written
    } else if (std::chrono::duration<double>(now - last_checkpoint_).count() <
               opts_.checkpoint_every_s) {
      return false;
    }
    std::filesystem::create_directories(opts_.checkpoint_dir);
    if (!wrote_trial_json_) write_trial_json();
    last_checkpoint_ = now;
    return true;
  }
  // Which trial the checkpoints are of, so that `erts report` can show an unfinished trial's
  // curves so far under its cell and seed (study/unfinished.hpp). Written to .tmp and renamed.
  void write_trial_json() {
    const nlohmann::json j = {{"trial_id", trial_.id}, {"cell_id", trial_.cell->id},
                              {"cell", trial_.cell->label}, {"factors", trial_.cell->factors},
                              {"seed", trial_.seed}};
    const std::string path = opts_.checkpoint_dir + "/trial.json";
    // Only the report reads it: a failure to write it does not fail the trial.
    wrote_trial_json_ = true;
    {
      std::ofstream f(path + ".tmp", std::ios::binary | std::ios::trunc);
      f << j.dump(1) << "\n";
      if (!f) {
        std::fprintf(stderr, "erts: warning: cannot write %s.tmp; `erts report` will not show this "
                     "trial while it is unfinished\n", path.c_str());
        return;
      }
    }
    std::error_code ec;
    std::filesystem::rename(path + ".tmp", path, ec);
  }

  // The runner's part, whether a stop asked for this checkpoint, then the file: the one it
  // replaces is kept as previous.ckpt (a hard link renamed into place, so that latest.ckpt
  // exists at every moment and a kill anywhere leaves a whole file under each name).
  void write_checkpoint(nn::CheckpointWriter& w) override {
    save_state(w);
    w.add_int("runner/stop_requested", final_checkpoint_ ? 1 : 0);
    const std::string latest = checkpoint_path(), previous = previous_checkpoint(opts_.checkpoint_dir);
    std::error_code ec;
    if (std::filesystem::exists(latest, ec)) {
      std::filesystem::remove(previous + ".tmp", ec);
      std::filesystem::create_hard_link(latest, previous + ".tmp", ec);
      if (!ec) std::filesystem::rename(previous + ".tmp", previous, ec);
    }
    w.write(latest);
    if (final_checkpoint_) final_written_ = true;
  }

  void save_state(nn::CheckpointWriter& w) const {
    w.add_int("runner/trial_seed", static_cast<std::int64_t>(trial_.seed));
    w.add_int("runner/next_eval", next_eval_);
    w.add_int("runner/env_steps", env_steps_);
    const double wall = wall_s();
    w.add("runner/wall_s", std::span<const double>(&wall, 1));
    w.add_int("runner/eval_seeded", eval_seeded_ ? 1 : 0);
    if (eval_gen_) w.add("runner/eval_gen", std::span<const std::int64_t>(eval_gen_->save()));
    // The eval env's generator: its own, or (no evaluation yet since a resume) the one restored,
    // which a checkpoint written before that evaluation must carry on.
    if (restored_eval_env_gen_)
      w.add("runner/eval_env_gen", std::span<const std::int64_t>(restored_eval_env_gen_->save()));
    else if (eval_env_)
      w.add("runner/eval_env_gen", std::span<const std::int64_t>(eval_env_->generator().save()));
    for (const auto& [name, c] : log_.curves()) {
      w.add("log/" + name + "/x", std::span<const double>(c.x));
      w.add("log/" + name + "/y", std::span<const double>(c.y));
    }
  }
  void restore_state(const nn::CheckpointReader& r) override {
    if (r.read_int("runner/trial_seed") != static_cast<std::int64_t>(trial_.seed))
      throw TrialFailure("checkpoint of another trial (seed differs)");
    next_eval_ = r.read_int("runner/next_eval");
    env_steps_ = r.read_int("runner/env_steps");
    if (r.has("runner/wall_s")) r.read("runner/wall_s", std::span<double>(&resumed_wall_s_, 1));
    std::fprintf(stderr, "erts: %s seed %llu resumes from its checkpoint at %lld env steps\n",
                 trial_.cell->label.c_str(), static_cast<unsigned long long>(trial_.seed),
                 static_cast<long long>(env_steps_));
    eval_seeded_ = r.read_int("runner/eval_seeded") != 0;
    auto words = [&](const std::string& n) {
      std::vector<std::int64_t> v(r.size(n));
      r.read(n, std::span<std::int64_t>(v));
      return v;
    };
    if (r.has("runner/eval_gen")) {
      eval_gen_.emplace(stream(Stream::eval));
      eval_gen_->load(words("runner/eval_gen"));
    }
    if (r.has("runner/eval_env_gen")) {
      restored_eval_env_gen_.emplace(0);
      restored_eval_env_gen_->load(words("runner/eval_env_gen"));
    }
    // In place: an agent holds references to its series (std::map nodes stay put).
    for (auto& [name, sr] : log_.curves()) {
      sr.x.clear();
      sr.y.clear();
    }
    for (const auto& n : r.names()) {
      if (n.rfind("log/", 0) != 0 || n.size() < 6 || n.compare(n.size() - 2, 2, "/x") != 0) continue;
      const std::string name = n.substr(4, n.size() - 6);
      Series& sr = log_.series(name);
      sr.x.resize(r.size(n));
      r.read(n, std::span<double>(sr.x));
      sr.y.resize(r.size("log/" + name + "/y"));
      r.read("log/" + name + "/y", std::span<double>(sr.y));
    }
  }

  // The trial's wall time so far: this run's and, for a trial resumed from a checkpoint, the
  // runs' before it (the checkpoint carries theirs).
  double wall_s() const {
    return resumed_wall_s_ + std::chrono::duration<double>(Clock::now() - start_).count();
  }

  void check_wall() const {
    if (budget_.wall_s <= 0) return;
    const double s = wall_s();
    if (s > budget_.wall_s)
      throw TrialFailure("wall-time limit exceeded: " + format_double(s) + " s > budget.wall_s " +
                         format_double(budget_.wall_s));
  }

 private:
  void step(std::int64_t total, Agent& agent) {
    stop_if_requested();
    env_steps_ = total;
    // An agent that calls every step hits each multiple exactly; one that calls per iteration
    // is evaluated once when it crosses a multiple, at its actual step count.
    if (total >= next_eval_) {
      evaluate(total, agent);
      while (next_eval_ <= total) next_eval_ += eval_.every;
    }
    // Checking the clock every call costs ~20 ns against a step of microseconds.
    check_wall();
  }

  // eval.episodes episodes on the eval env. It is seeded once, from the eval stream, at the
  // first evaluation and continues its own generator after (as Gymnasium's eval loops do); the
  // policy samples from the same eval stream, so training streams are never touched.
  void evaluate(std::int64_t total, Agent& agent) {
    if (!eval_env_) {
      eval_env_ = make_env();
      if (!eval_gen_) eval_gen_.emplace(stream(Stream::eval));
      eval_obs_.assign(static_cast<std::size_t>(eval_env_->observation_space().flat_size()), 0.f);
      eval_act_.assign(static_cast<std::size_t>(
                           eval_env_->action_space().discrete ? 0 : eval_env_->action_space().flat_size()),
                       0.f);
    }
    const bool discrete = eval_env_->action_space().discrete;
    double sum_return = 0, sum_length = 0;
    for (int ep = 0; ep < eval_.episodes; ++ep) {
      std::optional<std::uint64_t> seed;
      if (!eval_seeded_) {
        // A Gymnasium-style int32 seed drawn from the eval stream.
        seed = static_cast<std::uint64_t>(eval_gen_->integers(0, std::int64_t{1} << 31));
        eval_seeded_ = true;
      }
      if (restored_eval_env_gen_ && !seed) {
        // The first evaluation after a resume continues the eval env's saved generator.
        eval_env_->reset_from(*restored_eval_env_gen_, eval_obs_);
        restored_eval_env_gen_.reset();
      } else {
        eval_env_->reset(seed, eval_obs_);
      }
      agent.begin_episode();
      double ret = 0;
      std::int64_t len = 0;
      for (;;) {
        envs::StepResult r;
        if (discrete) {
          int a = agent.act(eval_obs_, eval_.greedy, *eval_gen_);
          // The true (unshaped) reward: evaluation reports the env's own return.
          r = eval_env_->step(a, eval_obs_);
        } else {
          agent.act_continuous(eval_obs_, eval_.greedy, *eval_gen_, eval_act_);
          r = eval_env_->step(std::span<const float>(eval_act_), eval_obs_);
        }
        ret += r.true_reward;
        ++len;
        if (r.terminated || r.truncated) break;
        if ((len & 1023) == 0) check_wall();  // an env without a time limit
      }
      sum_return += ret;
      sum_length += static_cast<double>(len);
    }
    double n = eval_.episodes > 0 ? eval_.episodes : 1;
    log_.series("eval_return").add(static_cast<double>(total), sum_return / n);
    log_.series("eval_length").add(static_cast<double>(total), sum_length / n);
  }

  const Trial& trial_;
  const EvalSpec& eval_;
  const Registries& reg_;
  TrialConfig config_;  // the cell's, with its agent's role defaults
  Budget budget_;
  Clock::time_point start_;
  double resumed_wall_s_ = 0;  // the wall time of the runs before a resume
  const RunTrialOptions& opts_;
  Clock::time_point last_checkpoint_;
  bool agent_checkpoints_ = false;  // the agent has asked checkpoint_due(): it checkpoints
  bool final_checkpoint_ = false;   // the checkpoint being written is the one a stop asked for
  bool final_written_ = false;      // ... and it is written: the trial stops at its next step
  bool wrote_trial_json_ = false;
  std::optional<rng::Generator> restored_eval_env_gen_;
  rng::SeedSequence root_;
  TrialLog log_;
  std::int64_t next_eval_;
  std::int64_t env_steps_ = 0;
  std::unique_ptr<envs::Env> eval_env_;
  std::optional<rng::Generator> eval_gen_;
  std::vector<float> eval_obs_, eval_act_;
  bool eval_seeded_ = false;
};

std::string first_non_finite_param(const std::vector<double>& p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i])) return "parameter[" + std::to_string(i) + "] = " + format_double(p[i]);
  return {};
}

}  // namespace

volatile std::sig_atomic_t g_trial_stop_requested = 0;

namespace {
extern "C" void on_trial_stop_signal(int) { g_trial_stop_requested = 1; }
}  // namespace

std::string latest_checkpoint(const std::string& dir) { return dir + "/latest.ckpt"; }
std::string previous_checkpoint(const std::string& dir) { return dir + "/previous.ckpt"; }

void usable_checkpoint(const std::string& dir, const std::string& who, std::FILE* warn) {
  namespace fs = std::filesystem;
  const std::string latest = latest_checkpoint(dir), previous = previous_checkpoint(dir);
  // Why `path` cannot be resumed from ("" if it can); a damaged one is moved aside.
  auto damaged = [&](const std::string& path) -> std::string {
    try {
      nn::CheckpointReader r(path);
      return "";
    } catch (const nn::CheckpointError& e) {
      std::error_code ec;
      fs::rename(path, path + ".corrupt", ec);
      return e.what();
    }
  };
  std::error_code ec;
  if (!fs::exists(latest, ec)) return;
  const std::string why = damaged(latest);
  if (why.empty()) return;
  if (fs::exists(previous, ec) && damaged(previous).empty()) {
    fs::rename(previous, latest, ec);
    if (!ec) {
      std::fprintf(warn, "erts: warning: %s; kept as %s.corrupt, and %s resumes from its previous "
                   "checkpoint\n", why.c_str(), latest.c_str(), who.c_str());
      return;
    }
  }
  std::fprintf(warn, "erts: warning: %s; kept as %s.corrupt, and %s restarts from its start (no "
               "whole checkpoint before it)\n", why.c_str(), latest.c_str(), who.c_str());
}

void request_trial_stop_on_sigusr1() {
  g_trial_stop_requested = 0;
  struct sigaction sa{};
  sa.sa_handler = on_trial_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGUSR1, &sa, nullptr);
}

TrialResult run_trial(const Trial& trial, const EvalSpec& eval, const Registries& reg,
                      const RunTrialOptions& opts) {
  const Cell& cell = *trial.cell;
  TrialResult r;
  r.trial_id = trial.id;
  r.cell_id = cell.id;
  r.cell = cell.label;
  r.factors = cell.factors;
  r.seed = trial.seed;
  r.config = cell.canonical;
  r.status = "done";

  const auto start = Clock::now();
  std::unique_ptr<RunnerContext> ctx;
  std::unique_ptr<Agent> agent;
  std::vector<double> params;
  try {
    Budget budget = parse_budget(cell.config);
    if (opts.wall_s) budget.wall_s = *opts.wall_s;
    if (!opts.checkpoint_dir.empty())
      usable_checkpoint(opts.checkpoint_dir, cell.label + " seed " + std::to_string(trial.seed), stderr);
    ctx = std::make_unique<RunnerContext>(trial, eval, reg, budget, start, opts);
    auto probe = ctx->make_env();
    const envs::Space& obs = probe->observation_space();
    const envs::Space& act = probe->action_space();
    BuildContext bc;
    bc.obs_dim = obs.flat_size();
    bc.n_actions = act.discrete ? act.n : 0;
    bc.action_dim = act.discrete ? 0 : act.flat_size();
    bc.config = &ctx->config();
    bc.registry = reg.components;
    probe.reset();
    {
      // The rules the manifest loader checks before a study starts, again for a configuration
      // that did not come through it (erts verify re-runs stored ones; tests call run_trial):
      // every need of a component provided by another (the composition rule), then the
      // agent's role rules. Both before anything is built.
      const TrialConfig& config = ctx->config();
      std::vector<RoleChoice> present;
      std::vector<ParamSet> params;
      params.reserve(config.size());  // parts point into it
      std::vector<ComposedPart> parts;
      std::vector<const ComponentConfig*> part_config;
      const ParamSet* agent_params = nullptr;
      for (const auto& [role, cc] : config) {
        RoleChoice rc{role, cc.type, {}};
        if (role != "env" && role != "budget" && reg.components->has(role, cc.type)) {
          const ComponentInfo& ci = reg.components->info(role, cc.type);
          params.push_back(reg.components->validate(role, cc));
          parts.push_back({role + " " + cc.type, &ci, &params.back()});
          part_config.push_back(&cc);
          if (role == "agent") agent_params = &params.back();
          if (ci.provides) rc.provides = ci.provides(params.back());
        } else if (role == "env" && reg.envs && reg.envs->has(cc.type)) {
          const envs::EnvInfo& ei = reg.envs->info(cc.type);
          if (ei.provides)
            rc.provides = ei.provides(ParamSet::parse(ei.schema, cc.params, "env " + cc.type, cc.where));
        }
        present.push_back(std::move(rc));
      }
      if (const auto unmet = unmet_need(parts))
        throw BadInput(part_config[unmet->part]->where + ": " + unmet->message);
      const ComponentConfig& ac = config.at("agent");
      if (auto bad = role_misuse(reg.components->info("agent", ac.type, ac.where),
                                 agent_params ? *agent_params : reg.components->validate("agent", ac),
                                 present))
        throw BadInput(bad->message);
    }
    agent = reg.components->make<Agent>(ctx->config().at("agent"), bc);
    agent->train(*ctx);
    params = agent->parameters();
  } catch (const TrialStopped&) {
    throw;  // neither done nor failed: its latest checkpoint stays for the rerun
  } catch (const TrialFailure& e) {
    r.status = "failed";
    r.error = e.what();
  } catch (const BadInput& e) {
    r.status = "failed";
    r.error = std::string("bad input: ") + e.what();
  } catch (const std::exception& e) {
    r.status = "failed";
    r.error = std::string("exception: ") + e.what();
  }
  if (agent && params.empty() && r.status == "failed") {
    try {
      params = agent->parameters();
    } catch (...) {
      params.clear();
    }
  }
  r.wall_s = ctx ? ctx->wall_s() : std::chrono::duration<double>(Clock::now() - start).count();
  if (ctx) {
    r.log = std::move(ctx->log());
    r.env_steps = ctx->env_steps();
  }
  if (r.status == "done") {
    if (auto where = first_non_finite(r.log); !where.empty()) {
      r.status = "failed";
      r.error = "non-finite value in curve " + where;
    } else if (auto p = first_non_finite_param(params); !p.empty()) {
      r.status = "failed";
      r.error = "non-finite final " + p;
    }
  }
  r.digest = trial_digest(r.log, params);
  r.params = std::move(params);
  if (!opts.checkpoint_dir.empty()) {
    std::error_code ec;
    std::filesystem::remove(latest_checkpoint(opts.checkpoint_dir), ec);  // the trial is over
    std::filesystem::remove(previous_checkpoint(opts.checkpoint_dir), ec);
  }
  return r;
}

}  // namespace erts::study
