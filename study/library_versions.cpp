#include "study/library_versions.hpp"

#include <box2d/b2_common.h>
#include <ft2build.h>
#include FT_FREETYPE_H
#include <gnu/libc-version.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>
#include <sundials/sundials_version.h>
#include <yaml.h>

#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <link.h>

#include <climits>
#include <cstdlib>
#include <cstring>

namespace erts::study {

namespace {
std::string dotted(int a, int b, int c) {
  return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
}

// The version in the real file name of the loaded shared library whose path contains `name`
// (".../libbox2d.so.2" -> libbox2d.so.2.4.1 -> "2.4.1"), or "" if none is loaded.
std::string loaded_file_version(const char* name) {
  struct Search {
    const char* name;
    std::string path;
  } s{name, {}};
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
  if (s.path.empty()) return "";
  char real[PATH_MAX];
  if (realpath(s.path.c_str(), real) == nullptr) return "";
  const std::string file(real);
  const std::size_t at = file.rfind(".so.");
  return at == std::string::npos ? "" : file.substr(at + 4);
}
}  // namespace

std::map<std::string, std::string> library_versions() {
  std::map<std::string, std::string> v;
  v["eigen"] = dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
  v["sqlite"] = sqlite3_libversion();
  v["nlohmann_json"] = dotted(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                              NLOHMANN_JSON_VERSION_PATCH);
  v["cli11"] = CLI11_VERSION;
  // Box2D 2.4.1 reports itself as 2.4.0 (b2_version); its file name says which release it is.
  const std::string box2d = loaded_file_version("/libbox2d.so");
  v["box2d"] = !box2d.empty() ? box2d
                              : dotted(b2_version.major, b2_version.minor, b2_version.revision);
  v["glibc"] = gnu_get_libc_version();
  char sundials[64] = {};
  v["sundials"] = SUNDIALSGetVersion(sundials, sizeof sundials) == 0 ? sundials : "unknown";
  FT_Library ft = nullptr;
  if (FT_Init_FreeType(&ft) == 0) {
    FT_Int major = 0, minor = 0, patch = 0;
    FT_Library_Version(ft, &major, &minor, &patch);
    v["freetype"] = dotted(major, minor, patch);
    FT_Done_FreeType(ft);
  } else {
    v["freetype"] = "unknown";
  }
  v["libyaml"] = yaml_get_version_string();
  return v;
}

const std::vector<std::string>& library_version_keys() {
  static const std::vector<std::string> k = {"eigen", "sqlite", "nlohmann_json", "cli11", "box2d",
                                             "glibc", "sundials", "freetype", "libyaml"};
  return k;
}

}  // namespace erts::study
