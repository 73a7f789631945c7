#pragma once
// The code version that run keys and resume checks use: git commit, dirty flag,
// and a hash of the compiled sources, regenerated at every build.
#include <string>

namespace hexclimb::runner {

struct CodeVersion {
  std::string git_commit;   ///< 40 hex digits, or "unknown" outside a git checkout
  bool git_dirty = false;   ///< uncommitted changes under core/ experiments/ analysis/ cmake/ CMakeLists.txt
  std::string source_sha256;
  std::string hexclimb_version, compiler, flags;

  /// "<commit 12>[-dirty]+src.<sha256 16>", the string hashed into run keys.
  std::string id() const;
};

/// The code version of this binary.
CodeVersion this_code_version();

}  // namespace hexclimb::runner
