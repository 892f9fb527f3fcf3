#include "envs/registry.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace erts::envs {

void EnvRegistry::add(EnvInfo info) {
  if (has(info.id)) throw std::logic_error("env registered twice: " + info.id);
  envs_.push_back(std::move(info));
}

bool EnvRegistry::has(const std::string& id) const {
  return std::any_of(envs_.begin(), envs_.end(), [&](const EnvInfo& e) { return e.id == id; });
}

std::vector<std::string> EnvRegistry::ids() const {
  std::vector<std::string> out;
  for (const auto& e : envs_) out.push_back(e.id);
  return out;
}

const EnvInfo& EnvRegistry::info(const std::string& id) const {
  for (const auto& e : envs_)
    if (e.id == id) return e;
  std::string msg = "unknown env id '" + id + "'";
  if (auto s = did_you_mean(id, ids())) msg += " (did you mean '" + *s + "'?)";
  msg += "; known ids:";
  for (const auto& k : ids()) msg += " " + k;
  throw BadInput(msg);
}

std::unique_ptr<Env> EnvRegistry::make(const std::string& id, const RawParams& raw,
                                       const std::string& where) const {
  const EnvInfo& e = info(id);
  ParamSet p = ParamSet::parse(e.schema, raw, "env " + id, where);
  return e.make(p);
}

}  // namespace erts::envs
