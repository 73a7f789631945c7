#pragma once
// `hexclimb margin`: how far a successful stored run is from failing.  For each selected
// successful run (and, for a push, each stage) it finds by bisection the smallest
// perturbation that makes the run fail (experiments/margin/bisect.hpp).  Every evaluation
// is an ordinary stored run (verifiable, replayable) with `runs.parent` = the run it
// perturbs, in a sweep of its own registered in `margin_sweeps`; each finished search is a
// row of `margins` (analysis/SCHEMA.md).
//
// Kinds and their sizes (s0 = the unperturbed run):
//   friction  factor f on every surface's k_f; size 1 − f; value: the factor below which it fails
//   push      horizontal force on the body, centred on the middle of a stage, for a fixed
//             duration; size and value in units of m·g; the minimum over 4 (or 8) directions
//   umax      factor f on U_max of every drive (or one class); size 1 − f; value: the factor
//   noise     σ of the encoder-angle noise [rad]; size and value σ.  For every σ > 0 the noise
//             is σ times one fixed sequence of standard normal draws (core/control/sensors.hpp
//             draws per joint and step whenever σ > 0), so the family is a scaling of one draw.
#include <atomic>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "experiments/runner/code_version.hpp"
#include "experiments/runner/plan.hpp"

namespace hexclimb::margin {

struct MarginOptions {
  std::string db_path;
  std::string sweep;          ///< name or id of the sweep whose successful runs are measured ("" = latest plain sweep)
  std::string run;            ///< a run key (or unique prefix) instead
  std::string kind;           ///< friction | push | umax | noise
  std::string stage;          ///< push: only this stage ("" = every stage)
  std::string drive_class;    ///< umax: alpha | beta | gamma ("" = every drive)
  double duration_s = 0.5;    ///< push duration [s]
  int directions = 4;         ///< push: 4 or 8 horizontal directions
  double tol = 0;             ///< half-width of the final bracket, in the value's unit (0 = the kind's default)
  int budget = 0;             ///< runs per margin at most (0 = kDefaultBudget)
  int checks = 3;             ///< interior points of the final bracket evaluated (monotonicity)
  int threads = 1;
  std::string base_dir;       ///< as for verify: where the sweep file was, if the stored one is not valid here
  std::string command_line;   ///< recorded in `executions`
};

inline constexpr int kDefaultBudget = 60;
/// Evaluations of margin m of a margin sweep have run_index m · kEvalStride + e (e < budget).
inline constexpr std::int64_t kEvalStride = 4096;
/// Margins per parent run at most (stages of a push): margin m = parent run_index · kMaxStages + stage.
inline constexpr std::int64_t kMaxStages = 1024;

/// The default tolerance of a kind, in its value's unit.
double default_tolerance(const std::string& kind);

struct MarginRow {
  std::string key, kind, stage, status, unit, ok_key, fail_key, failure_mode, failure_stage, sizes;
  std::optional<double> value, tolerance, ok_value, fail_value, direction_deg;
  int evaluations = 0;
};

struct MarginOutcome {
  std::int64_t margin_sweep = 0;
  std::size_t margins = 0;        ///< selected (run, stage) searches
  std::size_t already = 0;        ///< of them finished before (resume)
  std::size_t evaluated = 0;      ///< runs simulated now
  std::size_t reused = 0;         ///< evaluations found stored
  std::vector<std::string> notes; ///< e.g. failed runs skipped
  std::vector<MarginRow> rows;    ///< every margin of the selection, in canonical order
  double wall_s = 0;
};

/// Runs (or resumes) the margins of the selection into the database.
/// @throws InputError for a bad option, a selected run that failed (no margin from a failure),
///         a run computed by another code version than `code`, a kind the run cannot take
///         (e.g. a push margin of a run that already has a push).
MarginOutcome run_margins(const MarginOptions& opts, const runner::Engine& engine, const runner::CodeVersion& code,
                          std::ostream& progress);

/// The stored margins of a database (all margin sweeps, or those perturbing `parent_sweep`).
std::vector<MarginRow> load_margins(const std::string& db_path, std::optional<std::int64_t> parent_sweep);

}  // namespace hexclimb::margin
