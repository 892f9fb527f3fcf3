#include "study/library_versions.hpp"

#include <box2d/b2_common.h>
#include <ft2build.h>
#include FT_FREETYPE_H
#include <gnu/libc-version.h>
#include <link.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>
#include <sundials/sundials_version.h>
#include <yaml.h>

#include <CLI/Version.hpp>
#include <Eigen/Core>

#include <climits>
#include <cstdlib>
#include <cstring>

namespace erts::study {

namespace {

std::string dotted(int a, int b, int c) {
  return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
}

// The path the dynamic linker loaded the shared library whose path contains `name` from, or
// "" if none is loaded.
std::string loaded_path(const char* name) {
  struct Search {
    const char* name;
    const char* path;
  } s{name, nullptr};
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) {
        auto* q = static_cast<Search*>(data);
        if (info->dlpi_name != nullptr && std::strstr(info->dlpi_name, q->name) != nullptr) {
          q->path = info->dlpi_name;
          return 1;
        }
        return 0;
      },
      &s);
  return s.path != nullptr ? std::string(s.path) : std::string();
}

std::string box2d_version() {
  const std::string path = loaded_path("/libbox2d.so");
  char real[PATH_MAX];
  const std::string file = !path.empty() && realpath(path.c_str(), real) != nullptr ? real : path;
  const std::string v = version_of_library_file(file);
  if (!v.empty()) return v;
  // No file name to read: Box2D's own, which 2.4.1 gives as 2.4.0, marked as such.
  return "b2_version " + dotted(b2_version.major, b2_version.minor, b2_version.revision);
}

std::string sundials_version() {
  char v[64] = {};
  return SUNDIALSGetVersion(v, sizeof v) == 0 ? std::string(v) : std::string("unknown");
}

std::string freetype_version() {
  FT_Library ft = nullptr;
  if (FT_Init_FreeType(&ft) != 0) return "unknown";
  FT_Int major = 0, minor = 0, patch = 0;
  FT_Library_Version(ft, &major, &minor, &patch);
  FT_Done_FreeType(ft);
  return dotted(major, minor, patch);
}

}  // namespace

std::string version_of_library_file(const std::string& file) {
  const std::size_t slash = file.rfind('/');
  const std::string base = slash == std::string::npos ? file : file.substr(slash + 1);
  const std::size_t at = base.find(".so.");
  if (at == std::string::npos) return "";
  const std::string v = base.substr(at + 4);
  // A release has at least major.minor (libbox2d.so.2 alone is the soname, not the release).
  return v.find('.') == std::string::npos ? std::string() : v;
}

const std::vector<LibraryVersion>& library_version_readers() {
  static const std::vector<LibraryVersion> r = {
      {"eigen", [] { return dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION); }},
      {"sqlite", [] { return std::string(sqlite3_libversion()); }},
      {"nlohmann_json",
       [] {
         return dotted(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                       NLOHMANN_JSON_VERSION_PATCH);
       }},
      {"cli11", [] { return std::string(CLI11_VERSION); }},
      // Box2D 2.4.1 reports itself as 2.4.0 (b2_version); its file name says which release.
      {"box2d", box2d_version},
      {"glibc", [] { return std::string(gnu_get_libc_version()); }},
      {"sundials", sundials_version},
      {"freetype", freetype_version},
      {"libyaml", [] { return std::string(yaml_get_version_string()); }},
  };
  return r;
}

std::map<std::string, std::string> library_versions() {
  std::map<std::string, std::string> v;
  for (const LibraryVersion& r : library_version_readers()) v[r.name] = r.read();
  return v;
}

}  // namespace erts::study
