// load_study with the process-wide registries. Its own file: code that passes its own
// registries (the unit tests) does not pull in every component and env.
#include "study/manifest.hpp"

namespace erts::study {

StudySpec load_study(const std::string& path, const std::vector<std::string>& sets,
                     std::optional<int> seeds_override) {
  return load_study(path, sets, seeds_override, component_registry(), envs::env_registry());
}

}  // namespace erts::study
