// What an agent's TorsoBuilder (components/torso/torso.hpp) starts from: the trial's roles and
// its init stream, from which the networks' initial parameters are drawn in the order the
// agent builds them.
#pragma once
#include <utility>

#include "components/roles.hpp"
#include "components/torso/torso.hpp"
#include "envs/rng/generator.hpp"

namespace erts {

struct NetworksBuilder : TorsoBuilder {
  NetworksBuilder(const Roles& r, rng::Generator g) : roles(r), init(std::move(g)) {}
  const Roles& roles;
  rng::Generator init;
};

}  // namespace erts
