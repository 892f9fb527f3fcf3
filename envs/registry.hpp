// Env registry: Gymnasium ids -> factories taking validated parameters.
// Every env declares its parameter schema (max_episode_steps and its own options), so
// `erts list envs`, `erts env ID --set k=v` and manifests' `env:` block all validate alike.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "envs/env.hpp"

namespace erts::envs {

struct EnvInfo {
  std::string id;
  std::string doc;  // one line: the Gymnasium source it follows
  Schema schema;    // includes max_episode_steps with Gymnasium's registered default
  std::function<std::unique_ptr<Env>(const ParamSet&)> make;
  // The capabilities the env built from these parameters offers its agent: its action space's
  // kind (kDiscreteActions or kContinuousActions, env.hpp). Declared, so that the manifest
  // loader refuses an agent the env cannot serve without building the env; tests/envs checks
  // every declaration against the built env's action_space().
  std::function<std::vector<std::string>(const ParamSet&)> provides;
};

// An env whose action space is always of one kind (a registration's `provides`).
inline std::function<std::vector<std::string>(const ParamSet&)> actions(bool discrete) {
  return [discrete](const ParamSet&) {
    return std::vector<std::string>{std::string(discrete ? kDiscreteActions : kContinuousActions)};
  };
}

class EnvRegistry {
 public:
  void add(EnvInfo info);
  bool has(const std::string& id) const;
  const EnvInfo& info(const std::string& id) const;  // throws BadInput listing the known ids
  std::vector<std::string> ids() const;
  // Validate `raw` against the env's schema and build it.
  std::unique_ptr<Env> make(const std::string& id, const RawParams& raw = {},
                            const std::string& where = "") const;

 private:
  std::vector<EnvInfo> envs_;
};

// Registration functions, one per family; called explicitly from register_all_envs().
void register_classic_envs(EnvRegistry& r);  // envs/classic
void register_box2d_envs(EnvRegistry& r);    // envs/box2d

// The process-wide registry with every family registered (built on first use).
const EnvRegistry& env_registry();

}  // namespace erts::envs
