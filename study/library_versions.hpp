// The versions of the libraries a trial's results can depend on, read from the libraries that
// are loaded (a shared library upgraded under an unchanged binary shows), for the provenance a
// build is identified by (study::build_provenance): Box2D (the Box2D envs' physics), glibc (libm's
// sin, cos, exp and log in the envs and the agents), SUNDIALS (the CVODE integrator), FreeType
// (CarRacing's reward counter, in its frames), libyaml (the manifest parser), and the
// header-only libraries compiled in (Eigen, nlohmann_json, CLI11); SQLite is the store's.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace erts::study {

// One library: its provenance key and how its version is read.
struct LibraryVersion {
  const char* name;
  std::string (*read)();
};
// Every library, in a fixed order: the one list build_provenance and library_versions use.
const std::vector<LibraryVersion>& library_version_readers();

// name -> version, e.g. {"box2d", "2.4.1"}, {"glibc", "2.36"}.
std::map<std::string, std::string> library_versions();

// The release in a shared library's file name: ".../libbox2d.so.2.4.1" -> "2.4.1"; "" for a
// name without one (libbox2d.so, or the soname libbox2d.so.2).
std::string version_of_library_file(const std::string& file);

}  // namespace erts::study
