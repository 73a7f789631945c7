# Regenerates generated/hexclimb/code_version.hpp at every build (cmake -P, see CMakeLists.txt):
# git commit, dirty flag, and a SHA-256 over every compiled source file (core/, experiments/,
# analysis/, cli/, CMakeLists.txt, cmake/).  The header is only rewritten when its content changes,
# so an unchanged tree does not recompile anything.
#   cmake -DSRC=<source dir> -DOUT=<header path> -P cmake/code_version.cmake
file(GLOB_RECURSE files RELATIVE "${SRC}"
     "${SRC}/core/*.cpp" "${SRC}/core/*.hpp" "${SRC}/core/*.in"
     "${SRC}/experiments/*.cpp" "${SRC}/experiments/*.hpp"
     "${SRC}/analysis/*.cpp" "${SRC}/analysis/*.hpp"
     "${SRC}/cli/*.cpp" "${SRC}/cli/*.hpp" "${SRC}/cmake/*.cmake")
list(APPEND files CMakeLists.txt)
list(SORT files)
set(listing "")
foreach(f IN LISTS files)
  file(SHA256 "${SRC}/${f}" h)
  string(APPEND listing "${f} ${h}\n")
endforeach()
string(SHA256 source_hash "${listing}")

execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY "${SRC}"
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT commit)
  set(commit "unknown")
  set(dirty 1)
else()
  execute_process(COMMAND git status --porcelain -- core experiments analysis cli cmake CMakeLists.txt
                  WORKING_DIRECTORY "${SRC}" OUTPUT_VARIABLE status OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(status)
    set(dirty 1)
  else()
    set(dirty 0)
  endif()
endif()

set(content "#pragma once
// Generated at build time by cmake/code_version.cmake — do not edit.
namespace hexclimb::build {
inline constexpr const char* code_git_commit = \"${commit}\";
inline constexpr bool code_git_dirty = ${dirty};
inline constexpr const char* code_source_sha256 = \"${source_hash}\";
}  // namespace hexclimb::build
")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUT}" "${content}")
endif()
