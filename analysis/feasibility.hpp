#pragma once
// Feasibility tables: success rate per cell of two swept parameters, with a 95 %
// Wilson score interval.  THE one place that defines the binning (the HTML report
// reuses it):
//   - a grid axis: one bin per grid value, exactly (in the sweep file's order);
//   - a sampled range (random / lhs / sobol): `bins` equal-width bins over the
//     declared [lo, hi) — equal in log(value) for scale = "log" — where a value v
//     falls in bin floor(bins · (t(v) − t(lo)) / (t(hi) − t(lo))), clamped to
//     [0, bins − 1], with t = identity or log.  So v == hi is in the last bin,
//     which is labelled "[lo_b, hi]" (closed); every other bin "[lo_b, hi_b)".
// Counted runs: status 'done' or 'error' (an error is a failure); 'aborted' never counts.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "experiments/runner/db.hpp"
#include "experiments/runner/sweep_spec.hpp"

namespace hexclimb::analysis {

struct Interval {
  double lo = 0, hi = 1;
};
/// Wilson score interval for `successes` out of `n` (n = 0 gives [0, 1]); z = 1.96 for 95 %.
Interval wilson_interval(std::uint64_t successes, std::uint64_t n, double z = 1.959963984540054);

struct AxisBinning {
  std::string key;                        ///< parameter key, e.g. "contact.friction"
  bool exact = true;                      ///< grid axis
  std::vector<runner::SqlValue> values;   ///< exact: the grid values
  double lo = 0, hi = 1;                  ///< range: declared [lo, hi)
  runner::AxisScale scale = runner::AxisScale::Linear;  ///< range: of the bins; grid: of the axis (display only)
  int bins = 1;

  int bin_count() const { return exact ? int(values.size()) : bins; }
  /// Bin of a stored value, or -1 if it is in none.
  int bin_of(const runner::SqlValue& v) const;
  double bin_lo(int b) const;      ///< exact: the value itself (numeric axes)
  double bin_hi(int b) const;
  double bin_center(int b) const;  ///< log axes: geometric centre
  std::string label(int b) const;  ///< exact: the value; range: "[lo, hi)", the last bin "[lo, hi]"
};

/// Binning of a varied key of a sweep.  @throws InputError if `key` is not varied in it.
AxisBinning binning_for(const runner::SweepSpec& spec, const std::string& key);

struct FeasibilityCell {
  int x_bin = 0, y_bin = 0;
  std::string x_label, y_label;
  double x_center = 0, y_center = 0;
  std::uint64_t runs = 0, successes = 0;
  double success_rate = 0;  ///< NaN-free: 0 when runs = 0
  Interval ci95;
};

struct FeasibilityTable {
  AxisBinning x, y;
  std::vector<FeasibilityCell> cells;  ///< every (x bin, y bin), x slowest, including empty ones
};

/// Feasibility of sweep `sweep` over keys x and y (keys as in the sweep file, or their p_ column names).
/// @throws InputError naming the sweep and the key
FeasibilityTable feasibility(runner::Db& db, std::int64_t sweep, const std::string& x_key, const std::string& y_key);

/// The latest sweep of the database that varies both keys.  @throws InputError if none does
std::int64_t latest_sweep_varying(runner::Db& db, const std::string& x_key, const std::string& y_key);

}  // namespace hexclimb::analysis
