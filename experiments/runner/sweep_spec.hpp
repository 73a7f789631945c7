#pragma once
// Sweep files (configs/sweeps/*.toml): what to run, parsed into a plain struct.
//
//   name = "walk_friction"              # identifies the sweep inside a database (resume key)
//   description = "..."                 # optional, free text
//   scenario = "../scenarios/walk.toml" # relative to the sweep file's directory
//   seed = 1                            # sweep seed, non-negative integer
//   replicates = 1                      # runs per point, each with its own derived seed
//   design = true                       # optional (default false): design each geometry first (below)
//   design_budget = 240                 # optional: candidate evaluations per design (integer >= 1)
//   design_seed = 1                     # optional: seed of each design's search (integer >= 0)
//   [set]                               # fixed overrides, applied in file order
//   "walk.distance" = 0.2
//   [grid]                              # grid axes: explicit list or start/stop/count
//   "contact.friction" = [0.3, 0.5, 0.8]
//   "walk.step_length" = { start = 0.04, stop = 0.10, count = 4 }            # scale = "linear" (default) or "log"
//   "contact.stiffness" = { values = [1e4, 1e5, 1e6], scale = "log" }    # a list, used as given; scale: how reports draw it
//   [sample]                            # a sampler over ranges (optional; crossed with the grid)
//   method = "sobol"                    # "random" | "lhs" | "sobol"
//   count = 64
//   [sample.ranges]
//   "drive.beta.kp" = { lo = 50.0, hi = 400.0, scale = "log", bins = 8 }    # bins: feasibility binning, default 10
//
//   sampler = "adaptive"                # instead of [grid] / [sample]: rounds placed at the 50 % boundary
//   [adaptive]                          # (experiments/runner/adaptive.hpp)
//   initial = "sobol"                   # initial design: "sobol" | "lhs" | "grid"
//   initial_count = 20                  # runs of the initial design (grid: a multiple of the slice count)
//   budget = 120                        # at most this many runs in all (>= initial_count)
//   batch = 5                           # runs per later round
//   boundary_axis = "contact.friction"  # the range along which the 50 % point is located, per slice
//   resolution = 0.025                  # target: half-width of the boundary's 95 % band, in its unit
//   wilson_half_width = 0.2             # and/or: 95 % Wilson half-width at each slice's boundary point
//   [adaptive.ranges]                   # one to three continuous axes, in physical units
//   "contact.friction" = { lo = 0.3, hi = 1.3 }
//   "pole.height_ratio" = { lo = 1.6, hi = 4.0, slices = 5 }  # other axes: slices, ends included
//
// design = true (docs/design-sweeps.md): before the first run, every selected run's geometry is
// keyed by design_digest (experiments/design/design.hpp) and each distinct geometry is designed
// once (`hexclimb design`, all threads in one design), unless the database's `designs` table, the
// shipped designs (configs/designs/) or the design cache already hold it; each run then applies
// its geometry's design overlay before its own overrides.  A geometry with no clean design is an
// outcome: its runs are `unreachable` at stage `design`.  Not with sampler = "adaptive".
//
// Parsing checks structure and types only; whether the keys exist in the scenario
// is checked when the runs are planned (plan.hpp), before any run starts.
#include <cstdint>
#include <string>
#include <vector>

#include "core/sim/params.hpp"

namespace hexclimb::runner {

enum class AxisScale { Linear, Log };
enum class SamplerKind { None, Random, Lhs, Sobol, Adaptive };

std::string to_string(AxisScale s);
std::string to_string(SamplerKind k);

/// A point of a { start, stop, count } grid axis as the decimal a user would write: the
/// computed value x (start + i (stop - start) / (count - 1), or its log-scale counterpart)
/// becomes the decimal of the fewest significant digits, at most kGridDecimalDigits, that
/// lies within kGridDecimalTolerance * max(magnitude, |x|) of it (printf's %.{p}g, p = 1, 2,
/// ...), 0 where |x| itself is that small; x itself where there is none.  The tolerance is
/// relative: `magnitude` is the axis' largest |start|, |stop| on a linear axis (its floating
/// error is a few ulps of that; 0 on a log axis: relative to x).  So { start = 0.8,
/// stop = 1.3, count = 6 } gives 0.8, 0.9, 1.0, 1.1, 1.2, 1.3 — the doubles of those decimals,
/// found by `WHERE p_contact_friction = 1.2` — and a step of 1/3 keeps its computed values
/// (0.3333333333 is 3e-11 away, far outside the tolerance).  Why 1e-12 and 10 digits: the
/// floating error is ~1e-16 of the magnitude, so 1e-12 leaves a margin of 1e4; a looser
/// tolerance such as 1e-9 would snap every value (a 10-digit decimal lies within 5e-10 of any
/// number of magnitude 1), non-decimal steps included.
constexpr double kGridDecimalTolerance = 1e-12;
constexpr int kGridDecimalDigits = 10;
double grid_decimal(double x, double magnitude);

struct GridAxis {
  std::string key;                 ///< parameter key, e.g. "contact.friction"
  std::vector<ParamValue> values;  ///< in file order (start/stop/count expanded)
  AxisScale scale = AxisScale::Linear;  ///< start/stop/count: its `scale`; an explicit list: Linear
  bool expanded = false;           ///< given as { start, stop, count[, scale] } (else an explicit list)
};

struct SampledRange {
  std::string key;
  double lo = 0, hi = 1;  ///< inclusive-exclusive sampling range, in the parameter's unit
  AxisScale scale = AxisScale::Linear;
  int bins = 10;          ///< number of equal-width bins (in `scale`) for feasibility tables
  int slices = 0;         ///< adaptive sweeps: slices of a non-boundary axis (ends included); 0 on the boundary axis
};

/// The `[adaptive]` table of a sweep file (sampler = "adaptive").
struct AdaptiveSpec {
  std::string initial = "sobol";          ///< initial design: "sobol" | "lhs" | "grid"
  std::int64_t initial_count = 0;         ///< points of the initial design (each run `replicates` times)
  std::int64_t budget = 0;                ///< most runs in all, initial design included
  std::int64_t batch = 0;                 ///< runs per later round
  std::string boundary_axis;              ///< key of the range along which the 50 % point is located
  double resolution = 0;                  ///< target half-width of the 95 % band [boundary axis unit]; 0 = no target
  double wilson_half_width = 0;           ///< target 95 % Wilson half-width at boundary points; 0 = no target
};

struct SweepSpec {
  std::string source;       ///< file path (or a label) used in error messages
  std::string text;         ///< full file text, stored in the database and hashed
  std::string name;
  std::string description;
  std::string scenario;     ///< as written in the file
  std::uint64_t seed = 0;
  std::int64_t replicates = 1;
  std::vector<std::string> fixed_overrides;  ///< "key=value", file order
  std::vector<GridAxis> grid;                ///< first axis varies slowest
  SamplerKind sampler = SamplerKind::None;
  std::int64_t sample_count = 0;
  std::vector<SampledRange> ranges;         ///< [sample.ranges], or [adaptive.ranges] of an adaptive sweep
  AdaptiveSpec adaptive;                    ///< sampler == Adaptive only
  bool design = false;                      ///< design each distinct geometry before the first run
  std::int64_t design_budget = 240;         ///< candidate evaluations per design
  std::uint64_t design_seed = 1;            ///< seed of each design's search

  std::uint64_t grid_point_count() const;    ///< product of axis sizes (1 without a grid)
  std::uint64_t samples_per_grid_point() const;  ///< sample_count, or 1 without a sampler
  std::uint64_t point_count() const { return grid_point_count() * samples_per_grid_point(); }
  /// Runs of the sweep; an adaptive sweep: its budget (the most it runs).
  std::uint64_t run_count() const {
    return sampler == SamplerKind::Adaptive ? std::uint64_t(adaptive.budget) : point_count() * std::uint64_t(replicates);
  }
  /// Every varied key (grid axes then sampled ranges).
  std::vector<std::string> varied_keys() const;
};

/// Reads and parses a sweep file.  @throws InputError naming the file, the key and what was expected.
SweepSpec load_sweep_file(const std::string& path);
/// Parses sweep text; `source` names it in errors.  @throws InputError
SweepSpec parse_sweep_text(const std::string& text, const std::string& source);

}  // namespace hexclimb::runner
