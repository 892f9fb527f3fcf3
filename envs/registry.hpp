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
};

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
