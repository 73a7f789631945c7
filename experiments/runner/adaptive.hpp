#pragma once
// Adaptive sweeps (sampler = "adaptive", SPEC §8): rounds of runs placed where the
// feasibility boundary is, until its position is known to a stated precision.
//
// Method: a profile-likelihood bisection per slice.  The axes other than the boundary
// axis are cut into slices (their `slices` values, ends included); along the boundary
// axis y, in each slice, success is modelled as p(y) = logistic(d (t - m) / w), t the
// position of y in [0, 1] on the axis' scale, d = +1 or -1 the direction success grows in
// (pooled over all runs), m the 50 % point and w > 0 the width.  The 95 % band of m is its
// profile-likelihood interval (w maximised out; 2 ΔlogL <= 3.841).  Noise-free outcomes make
// the band the bracket between the last failure and the first success, so the rule
// "place the next runs inside the band" is bisection; with noise the band is a
// confidence interval and the runs land where p is near 0.5.
//
// Round 0 is the initial design (sobol / lhs over the unit cube, the slice coordinates
// snapped to the nearest slice; or a grid of initial_count / slices points per slice).
// Each later round takes the slices not yet at target, widest band (relative to the
// target) first, and gives them `batch` runs in turn: k runs of one slice go to the k
// interior points that cut its band into k + 1 equal parts; a slice whose band is at
// target but whose boundary point (the design point nearest the estimate) still has a
// Wilson half-width above target gets replicates there.  It stops when every slice is at
// target or the budget is spent.
//
// Everything here is a pure function of the sweep spec and the outcomes of the completed
// rounds, evaluated serially in run-index order: the design is the same at any thread
// count and after an interruption.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "experiments/runner/sweep_spec.hpp"

namespace hexclimb::runner {

/// One run of an adaptive design.
struct DesignRun {
  std::uint64_t run_index = 0;  ///< order of the design: round 0's runs first, then each round's
  std::uint64_t point = 0;      ///< a distinct (slice, t); replicates share it
  std::uint64_t replicate = 0;
  std::int64_t round = 0;       ///< 0 = initial design
  std::size_t slice = 0;        ///< mixed radix over the non-boundary axes, first slowest
  double t = 0;                 ///< position along the boundary axis in [0, 1] (axis scale)
};

/// Outcome of a design run: 1 success, 0 failure, -1 none (error, aborted, not run): not used.
using Outcome = int;

/// The boundary estimate of one slice.
struct SliceBoundary {
  std::size_t slice = 0;
  std::vector<double> slice_values;  ///< value of each non-boundary axis (ranges order) [their units]
  int runs = 0, successes = 0;       ///< runs with an outcome in the slice
  double estimate = 0;               ///< 50 % point [boundary axis unit]
  double band_lo = 0, band_hi = 0;   ///< its 95 % band [boundary axis unit]
  double t_lo = 0, t_hi = 1, t_est = 0.5;  ///< the same in [0, 1]
  double half_width = 0;             ///< (band_hi - band_lo) / 2 [boundary axis unit]
  bool at_edge = false;              ///< the band reaches an end of the range (boundary maybe outside it)
  double boundary_point = 0;         ///< the design point nearest the estimate [boundary axis unit]
  int boundary_point_runs = 0;
  double wilson_half_width = 1;      ///< of the success rate there (95 %); 1 without runs
  double score = 0;                  ///< max over the targets of achieved / target; <= 1: at target
  bool done = false;
};

struct BoundaryEstimate {
  int direction = 1;                 ///< +1: success grows with the boundary axis
  std::vector<SliceBoundary> slices;
  bool target_met = false;           ///< every slice at target
  double worst_half_width = 0;       ///< largest band half-width over the slices
  double worst_wilson = 0;           ///< largest boundary-point Wilson half-width
};

/// Index of the boundary axis in spec.ranges.
std::size_t boundary_axis_index(const SweepSpec& spec);
/// Number of slices (product of the non-boundary axes' `slices`; 1 with one axis).
std::size_t slice_count(const SweepSpec& spec);
/// Value of slice `i` of range `r` (ends included; one slice: the middle).
double slice_value(const SampledRange& r, int i);
/// Position t in [0, 1] on the boundary axis → its value (linear or log), and back.
double boundary_value(const SampledRange& r, double t);
double boundary_position(const SampledRange& r, double value);
/// Values of every varied key of a design run, in spec.varied_keys() order.
std::vector<double> design_values(const SweepSpec& spec, const DesignRun& run);

/// Round 0: the initial design, run indices 0 …, `replicates` runs per point.
std::vector<DesignRun> initial_design(const SweepSpec& spec);

/// The boundary estimate from `runs` and their outcomes (same length, run-index order).
BoundaryEstimate estimate_boundary(const SweepSpec& spec, const std::vector<DesignRun>& runs,
                                   const std::vector<Outcome>& outcomes);

/// The runs of round `round` (>= 1) given the completed rounds; empty when every slice is
/// at target or the budget is spent.
std::vector<DesignRun> next_round(const SweepSpec& spec, const std::vector<DesignRun>& runs,
                                  const std::vector<Outcome>& outcomes, std::int64_t round);

/// 95 % Wilson score half-width of k successes in n runs (1 for n = 0).
double wilson_half_width(int k, int n);

}  // namespace hexclimb::runner
