#pragma once
// A run derived from a stored run by extra overrides: the evaluations of
// `hexclimb margin` perturb their parent this way, and `verify` / `replay`
// rebuild them the same way (experiments/runner/verify.cpp).
#include <string>
#include <vector>

#include "experiments/runner/plan.hpp"

namespace hexclimb::runner {

/// `run` with `extra` ("key=value") appended to its overrides; a varied key among them
/// takes the new value, so its p_* column holds what the run used.  Index, seed, key
/// and parent are left to the caller.
/// @throws InputError for a malformed assignment or a varied key whose new value does
///         not parse as the varied value's type
PlannedRun with_extra_overrides(const PlannedRun& run, const std::vector<std::string>& extra);

}  // namespace hexclimb::runner
