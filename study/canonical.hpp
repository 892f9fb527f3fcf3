// The canonical text of a configuration and the ids hashed from it: a cell's id hashes its
// canonical JSON (sorted keys, defaults filled in, budget.wall_s left out), a trial's id hashes
// (cell id, seed), and the manifest hash hashes the resolved study (cells, seeds, eval).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include "study/study_spec.hpp"

namespace erts::study {

// Stable ids: 16 hex digits, FNV-1a 64 (core/trial_log.hpp's Digest) with MurmurHash3's fmix64
// finaliser. Changing either changes every id and orphans stored results.
std::string hash_hex(const std::string& text);
std::string trial_id(const std::string& cell_id, std::uint64_t seed);

// The hash of a resolved study: its cells' ids in design order, its seeds and its eval protocol.
std::string manifest_hash(const StudySpec& spec);

// nlohmann::json(text).dump() appended to `out`.
void append_json_string(std::string& out, const std::string& text);
// {"k":"v",...} as nlohmann's dump() prints an object of strings (keys sorted, no spaces),
// appended to `out`, without the key `skip` (if not empty).
void append_json_object(std::string& out, const std::map<std::string, std::string>& kv,
                        std::string_view skip = {});

}  // namespace erts::study
