#pragma once
// The checkout this binary was compiled from, fixed at build time (cmake/build_info.cmake writes
// the definitions into the build directory at every build). A run records them as its
// provenance's git_commit, code_tree and git_dirty; --reuse and `erts merge` trust a stored
// trial only when its code_tree (and compiler, flags, libraries) are this build's. Looked up at
// build time, not at run time: a binary built before a `git checkout` or a commit is still the
// old code, and says so.
namespace erts {
extern const char* const kBuildGitCommit;  // 40 hex digits, or "unknown" (no git checkout)
// SHA-1 over `git ls-tree -r HEAD` of the code the binary is compiled from (CMakeLists.txt,
// cmake/, components/, core/, envs/, reports/, study/), or "unknown": equal for two commits
// that differ only in docs, manifests, tests or scripts.
extern const char* const kBuildCodeTree;
extern const bool kBuildGitDirty;  // those code files differed from the commit (or were new)
}  // namespace erts
