// Explicit registration of every env family and component (docs/architecture.md: no static initialisers).
#include "envs/registry.hpp"

namespace erts::envs {

const EnvRegistry& env_registry() {
  static const EnvRegistry reg = [] {
    EnvRegistry r;
    register_classic_envs(r);
    register_box2d_envs(r);
    return r;
  }();
  return reg;
}

}  // namespace erts::envs
