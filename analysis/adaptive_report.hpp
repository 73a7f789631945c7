#pragma once
// Adaptive sweeps in reports and queries: the design and the boundary estimate read back
// from a result database, the table of `hexclimb query --boundary`, and the report's
// figure (the estimated 50 % boundary with its 95 % band over the runs, coloured by
// outcome) with the achieved precision and the runs spent.
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/table.hpp"
#include "experiments/runner/adaptive.hpp"
#include "experiments/runner/db.hpp"
#include "experiments/runner/store.hpp"

namespace hexclimb::analysis {

struct SweepData;

struct AdaptiveResult {
  runner::SweepRow sweep;
  runner::SweepSpec spec;
  std::vector<runner::DesignRun> runs;       ///< stored runs of the sweep, run-index order (slice, t from their values)
  std::vector<runner::Outcome> outcomes;     ///< 1 success, 0 failure, -1 error / aborted
  std::vector<std::vector<double>> values;   ///< per run: the value of each range (spec.ranges order)
  runner::BoundaryEstimate estimate;
  std::int64_t rounds = 0;                   ///< rounds stored (largest adaptive_round + 1)
};

/// True if the sweep's file says sampler = "adaptive".
bool is_adaptive_sweep(const runner::SweepRow& sweep);
/// Reads an adaptive sweep back.  @throws InputError naming the database if the sweep is not adaptive
AdaptiveResult load_adaptive(runner::Db& db, const runner::SweepRow& sweep);
/// One row per slice: slice values, runs, estimate, band, half-width, boundary point, Wilson, at target.
Table boundary_table(const AdaptiveResult& r);
/// The report's section of an adaptive sweep ("" for any other sweep).
std::string adaptive_section(const SweepData& d);

}  // namespace hexclimb::analysis
