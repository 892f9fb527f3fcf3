// Two small helpers the study layer uses in several places: the time stamp every store row,
// lock owner and Slurm plan carries, and reading a whole file.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

namespace erts {

// The current time in UTC, ISO 8601 to the second: "2026-12-21T14:00:00Z".
std::string now_utc();

// A whole file's bytes; nullopt when it cannot be opened.
std::optional<std::string> read_file(const std::filesystem::path& path);

}  // namespace erts
