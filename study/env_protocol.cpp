// The JSON-lines env protocol (docs/architecture.md, The env protocol). Every request is validated
// completely before the env is touched, so an answer of {"error": ...} leaves its state as it
// was. Answers are written by hand, not by nlohmann's serialiser, so that numbers are printed
// exactly as the contract says (%.17g; float32 observations converted exactly to double first).
#include "study/env_protocol.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/params.hpp"
#include "study/cli_print.hpp"

namespace erts::cli {
namespace {
using nlohmann::json;

void put_number(std::string& s, double v) {
  if (std::isinf(v)) {
    s += v > 0 ? "\"inf\"" : "\"-inf\"";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  s += buf;
}

template <class T>
void put_array(std::string& s, const std::vector<T>& v) {
  s += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    put_number(s, static_cast<double>(v[i]));
  }
  s += ']';
}

void put_box(std::string& s, const envs::Space& sp) {
  s += "{\"shape\":[";
  for (std::size_t i = 0; i < sp.shape.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(sp.shape[i]);
  }
  s += "],\"low\":";
  put_array(s, sp.low);
  s += ",\"high\":";
  put_array(s, sp.high);
  s += '}';
}

// (A message may quote the request's bytes: invalid UTF-8 is replaced, U+FFFD, not a throw.)
std::string error_line(const std::string& msg) {
  return json{{"error", msg}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string clip(const std::string& s) { return s.size() <= 80 ? s : s.substr(0, 77) + "..."; }

// A request's value in an error message: its JSON, clipped as a line is. One nested deeper than
// 64 levels is described instead: dump() recurses, and a deep enough value overflowed the stack.
std::string shown(const json& v) {
  constexpr int kMaxDepth = 64;
  std::vector<std::pair<const json*, int>> todo{{&v, 1}};
  while (!todo.empty()) {
    const auto [j, depth] = todo.back();
    todo.pop_back();
    if (!j->is_structured()) continue;
    if (depth > kMaxDepth)
      return std::string(v.is_array() ? "an array" : "an object") + " nested deeper than " +
             std::to_string(kMaxDepth) + " levels";
    for (const auto& e : *j) todo.emplace_back(&e, depth + 1);
  }
  return clip(v.dump(-1, ' ', false, json::error_handler_t::replace));
}

std::string spaces_line(const envs::Env& env) {
  std::string s = "{\"observation\":";
  put_box(s, env.observation_space());
  s += ",\"action\":";
  const auto& a = env.action_space();
  if (a.discrete)
    s += "{\"n\":" + std::to_string(a.n) + "}";
  else
    put_box(s, a);
  s += ",\"max_episode_steps\":" + std::to_string(env.max_episode_steps()) + "}";
  return s;
}

std::string obs_line(const std::vector<float>& obs) {
  std::string s = "{\"obs\":";
  put_array(s, obs);
  s += '}';
  return s;
}

std::string step_line(const std::vector<float>& obs, const envs::StepResult& r, bool shaped) {
  std::string s = "{\"obs\":";
  put_array(s, obs);
  s += ",\"reward\":";
  put_number(s, r.reward);
  s += ",\"terminated\":";
  s += r.terminated ? "true" : "false";
  s += ",\"truncated\":";
  s += r.truncated ? "true" : "false";
  if (shaped) {  // an extension: the env's own reward beside the shaped one
    s += ",\"info\":{\"true_reward\":";
    put_number(s, r.true_reward);
    s += '}';
  }
  s += '}';
  return s;
}

// float32(d) as IEEE round-to-nearest gives it, without converting a double outside float's
// range (undefined behaviour): nullopt where the result would be infinite or NaN.
std::optional<float> to_float32(double d) {
  constexpr double kRoundsToInf = 0x1.ffffffp127;  // FLT_MAX + half an ulp
  if (std::isnan(d) || std::fabs(d) >= kRoundsToInf) return std::nullopt;
  constexpr double kMax = std::numeric_limits<float>::max();
  if (d > kMax) return std::numeric_limits<float>::max();  // rounds down to FLT_MAX
  if (d < -kMax) return -std::numeric_limits<float>::max();
  return static_cast<float>(d);
}

// Checks that `req` has only the keys `allowed`; returns the error text otherwise.
std::optional<std::string> unknown_key(const json& req, std::initializer_list<const char*> allowed) {
  for (auto it = req.begin(); it != req.end(); ++it) {
    bool ok = false;
    for (const char* k : allowed) ok = ok || it.key() == k;
    if (!ok) return "unknown key '" + it.key() + "' in a '" + req["cmd"].get<std::string>() + "' request";
  }
  return std::nullopt;
}

class Session {
 public:
  Session(std::unique_ptr<envs::Env> env, bool shaped)
      : env_(std::move(env)),
        shaped_(shaped),
        obs_(env_->observation_space().flat_size()),
        act_(env_->action_space().discrete ? 0 : env_->action_space().flat_size()) {}

  std::string answer(const std::string& line) {
    json req = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (req.is_discarded()) return error_line("bad JSON: " + clip(line));
    if (!req.is_object()) return error_line("expected a JSON object, got: " + clip(line));
    auto cmd = req.find("cmd");
    if (cmd == req.end() || !cmd->is_string())
      return error_line("missing \"cmd\" (one of spaces, reset, step)");
    const std::string c = cmd->get<std::string>();
    if (c == "spaces") {
      if (auto e = unknown_key(req, {"cmd"})) return error_line(*e);
      return spaces_line(*env_);
    }
    if (c == "reset") return reset(req);
    if (c == "step") return step(req);
    return error_line("unknown cmd '" + c + "' (expected spaces, reset or step)");
  }

 private:
  std::string reset(const json& req) {
    if (auto e = unknown_key(req, {"cmd", "seed"})) return error_line(*e);
    std::optional<std::uint64_t> seed;
    auto it = req.find("seed");
    if (it != req.end() && !it->is_null()) {
      // Gymnasium's seed is a Python int >= 0 (SeedSequence rejects negatives); 1.0 is not one.
      if (!it->is_number_unsigned())
        return error_line("seed must be a non-negative integer, got " + shown(*it));
      seed = it->get<std::uint64_t>();
    }
    env_->reset(seed, obs_);
    ever_reset_ = true;
    return obs_line(obs_);
  }

  std::string step(const json& req) {
    if (auto e = unknown_key(req, {"cmd", "action"})) return error_line(*e);
    if (!ever_reset_) return error_line("step before the first reset");
    if (env_->needs_reset())
      return error_line("the episode has ended (terminated or truncated): reset first");
    auto it = req.find("action");
    if (it == req.end()) return error_line("step needs an \"action\"");
    const auto& as = env_->action_space();
    envs::StepResult r;
    if (as.discrete) {
      // Discrete(n) takes an integer: 1.0, true, "1" and [1] are errors.
      if (!it->is_number_integer())
        return error_line("a Discrete(" + std::to_string(as.n) + ") action must be an integer, got " +
                          shown(*it));
      const bool neg = !it->is_number_unsigned() && it->get<std::int64_t>() < 0;
      if (neg || it->get<std::uint64_t>() >= static_cast<std::uint64_t>(as.n))
        return error_line("action " + shown(*it) + " out of range for Discrete(" +
                          std::to_string(as.n) + ")");
      r = env_->step(static_cast<int>(it->get<std::int64_t>()), obs_);
    } else {
      if (!it->is_array())
        return error_line("a Box action must be an array of " + std::to_string(act_.size()) +
                          " numbers, got " + shown(*it));
      if (it->size() != act_.size())
        return error_line("action has length " + std::to_string(it->size()) + ", expected " +
                          std::to_string(act_.size()));
      for (std::size_t i = 0; i < act_.size(); ++i) {
        const json& v = (*it)[i];
        if (!v.is_number())
          return error_line("action[" + std::to_string(i) + "] must be a number, got " + shown(v));
        // Box actions are float32 (Gymnasium's dtype): round first; the env clips as Gymnasium.
        const std::optional<float> f = to_float32(v.get<double>());
        if (!f)
          return error_line("action[" + std::to_string(i) + "] = " + shown(v) +
                            " is not a finite float32");
        act_[i] = *f;
      }
      r = env_->step(std::span<const float>(act_), obs_);
    }
    return step_line(obs_, r, shaped_);
  }

  std::unique_ptr<envs::Env> env_;
  bool shaped_;
  bool ever_reset_ = false;
  std::vector<float> obs_, act_;
};

}  // namespace

int run_env_protocol(const envs::EnvRegistry& reg, const std::string& id,
                     const std::vector<std::string>& sets, std::istream& in, std::ostream& out) {
  std::unique_ptr<envs::Env> env;
  bool shaped = false;
  try {
    const envs::EnvInfo& info = reg.info(id);  // BadInput listing the known ids
    RawParams raw;
    for (const auto& s : sets) {
      auto [k, v] = split_assignment(s);
      raw[k] = RawValue{v, "--set " + k};
    }
    ParamSet p = ParamSet::parse(info.schema, raw, "env " + id, "--set");
    for (const auto& spec : info.schema)
      if (spec.name == "reward_shaping") shaped = p.get_bool("reward_shaping");
    env = info.make(p);
  } catch (const BadInput& e) {
    std::cerr << "erts env: " << e.what() << "\n";
    return 2;
  }
  Session session(std::move(env), shaped);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out << session.answer(line) << '\n';
    out.flush();
  }
  return 0;
}

void print_env_list(const envs::EnvRegistry& reg, std::ostream& out) {
  for (const auto& id : reg.ids()) {
    const auto& info = reg.info(id);
    auto env = reg.make(id);
    const auto& os = env->observation_space();
    const auto& as = env->action_space();
    auto shape = [](const envs::Space& s) {
      std::string r = "(";
      for (std::size_t i = 0; i < s.shape.size(); ++i) {
        if (i) r += ',';
        r += std::to_string(s.shape[i]);
      }
      return r + (s.shape.size() == 1 ? ",)" : ")");
    };
    out << id << "  " << info.doc << "\n";
    out << "    observation Box" << shape(os) << ", action "
        << (as.discrete ? "Discrete(" + std::to_string(as.n) + ")" : "Box" + shape(as))
        << ", max_episode_steps " << env->max_episode_steps() << "\n";
    print_schema_table(info.schema, out, "    ");
    out << "\n";
  }
}

}  // namespace erts::cli
