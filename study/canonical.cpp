// The canonical text of a configuration and its hashes: cell ids, trial ids, the manifest hash,
// and a study's trials (cells x seeds, each with its id).
#include "study/canonical.hpp"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/trial_log.hpp"

namespace erts::study {

std::string hash_hex(const std::string& text) {
  Digest d;
  d.add(text);
  // FNV-1a's last bytes barely reach the high bits ("seed=0" and "seed=1" would share most
  // digits); MurmurHash3's fmix64 finaliser spreads every input bit over the whole id.
  std::uint64_t h = d.value();
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string trial_id(const std::string& cell_id, std::uint64_t seed) {
  return hash_hex(cell_id + "/seed=" + std::to_string(seed));
}

std::vector<Trial> StudySpec::trials() const {
  std::vector<Trial> out;
  out.reserve(cells.size() * seeds.size());
  for (const auto& c : cells)
    for (auto s : seeds) out.push_back({trial_id(c.id, s), &c, s});
  return out;
}

std::string manifest_hash(const StudySpec& spec) {
  nlohmann::json h = {{"cells", nlohmann::json::array()}, {"seeds", spec.seeds},
                      {"eval", {spec.eval.every, spec.eval.episodes, spec.eval.greedy}}};
  for (const auto& c : spec.cells) h["cells"].push_back(c.id);
  return hash_hex(h.dump());
}

// nlohmann::json(text).dump(), without building a json for the common case of plain ASCII.
void append_json_string(std::string& out, const std::string& text) {
  const bool plain = std::all_of(text.begin(), text.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u >= 0x20 && u < 0x80 && c != '"' && c != '\\';
  });
  if (!plain) {
    out += nlohmann::json(text).dump();
    return;
  }
  out += '"';
  out += text;
  out += '"';
}

// {"k":"v",...} as nlohmann's dump() prints an object of strings (keys sorted, no spaces).
void append_json_object(std::string& out, const std::map<std::string, std::string>& kv,
                        std::string_view skip) {
  out += '{';
  bool first = true;
  for (const auto& [k, v] : kv) {
    if (!skip.empty() && k == skip) continue;
    if (!first) out += ',';
    first = false;
    append_json_string(out, k);
    out += ':';
    append_json_string(out, v);
  }
  out += '}';
}

}  // namespace erts::study
