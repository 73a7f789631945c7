#include "experiments/runner/code_version.hpp"

#include "hexclimb/code_version.hpp"
#include "hexclimb/version.hpp"

namespace hexclimb::runner {

std::string CodeVersion::id() const {
  return hexclimb_version + "+src." + source_sha256.substr(0, 16);
}

CodeVersion this_code_version() {
  return CodeVersion{build::code_git_commit, build::code_git_dirty, build::code_source_sha256,
                     build::version, build::compiler, build::flags};
}

}  // namespace hexclimb::runner
