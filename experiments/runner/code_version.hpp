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

  /// "<version>+src.<sha256 16>", the string hashed into run keys: what was
  /// compiled, not which commit it came from (a docs-only commit keeps every key;
  /// the commit and dirty flag are stored with each sweep for provenance).
  std::string id() const;
};

/// The code version of this binary.
CodeVersion this_code_version();

}  // namespace hexclimb::runner
