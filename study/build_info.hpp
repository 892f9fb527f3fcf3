#pragma once
// The checkout this binary was compiled from, fixed at build time (cmake/build_info.cmake writes
// the definitions into the build directory at every build). A run records them as its
// provenance's git_commit and git_dirty; --reuse trusts a stored trial only when they are this
// build's. Looked up at build time, not at run time: a binary built before a `git checkout` or
// a commit is still the old code, and says so.
namespace erts {
extern const char* const kBuildGitCommit;  // 40 hex digits, or "unknown" (no git checkout)
extern const bool kBuildGitDirty;          // tracked files differed from the commit
}  // namespace erts
