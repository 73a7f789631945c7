#pragma once
// The overrides of a run from the shipped design of its geometry (configs/designs/), for the tests
// of every manoeuvre with a design space.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "experiments/design/design.hpp"

namespace hexclimb {

/// The design's overlay, then `overrides`.  The test fails when no design of this geometry is
/// stored (a changed default, search or programme code: design again with `hexclimb design`, see
/// configs/designs/README.md); `what` names the geometry in the message.
inline std::vector<std::string> shipped_design(const std::string& scenario, const std::vector<std::string>& overrides,
                                               const std::string& what) {
  std::string note;
  const auto d = designed_overrides(scenario, overrides, false, DesignOptions{}, &note);
  EXPECT_TRUE(d.has_value()) << what << ": " << note;
  return d ? *d : overrides;
}

/// The stored design of the geometry (its figures), or a failed test.
inline Design stored_design(const std::string& scenario, const std::vector<std::string>& overrides, const std::string& what) {
  const std::string digest = design_digest(scenario, overrides);
  const std::optional<Design> d = find_design(scenario, digest);
  EXPECT_TRUE(d.has_value()) << what << ": no stored design of digest " << digest;
  return d ? *d : Design{};
}

}  // namespace hexclimb
