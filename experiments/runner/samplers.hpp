#pragma once
// Samplers over the sweep's ranges: unit-cube points, then mapped to each range.
//
// random: coordinate (s, d) = unit_interval(counter_hash(seed, "random", {s, d})).
// lhs:    per dimension a permutation of the count strata (Fisher–Yates driven by
//         counter_hash(seed, "lhs-perm", {d, i})), jittered inside its stratum.
// sobol:  Boost's Sobol generator (boost/random/sobol.hpp), points 1..count
//         (Boost skips the all-zero point), unscrambled: the seed does not move it.
#include <cstdint>
#include <vector>

#include "experiments/runner/sweep_spec.hpp"

namespace hexclimb::runner {

/// count × dims coordinates in [0, 1); row s is sample s.
std::vector<std::vector<double>> sample_unit_cube(SamplerKind kind, std::uint64_t seed, std::size_t dims,
                                                  std::uint64_t count);

/// Maps u ∈ [0, 1) into [lo, hi) linearly or logarithmically.
double map_to_range(const SampledRange& r, double u);

/// The value of every varied key at point `point`, in spec.varied_keys() order.
/// `unit_samples` is sample_unit_cube(...) for spec's sampler (empty without one).
std::vector<ParamValue> point_values(const SweepSpec& spec, const std::vector<std::vector<double>>& unit_samples,
                                     std::uint64_t point);

}  // namespace hexclimb::runner
