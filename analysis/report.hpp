#pragma once
// `hexclimb report`: one self-contained HTML page (inline SVG and CSS, no
// network) answering "which parameters are feasible, why do the others fail,
// and what do the feasible ones cost?" for one sweep of a result database, and
// a comparison page for two sweeps.
//
// The cells of every map come from analysis::feasibility() — the binning of
// `hexclimb query --feasibility` — and each run is placed in a cell with the same
// AxisBinning::bin_of().  Counted runs are those feasibility() counts (status
// 'done' or 'error'; an error is a failure with mode "error"; 'aborted' never counts).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/feasibility.hpp"
#include "experiments/runner/db.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/runner/sweep_spec.hpp"

namespace hexclimb::analysis {

inline constexpr int kDefaultMinRuns = 3;  ///< cells with fewer counted runs are marked "few runs"

/// One counted run as the report uses it.  NaN where the database has no value.
struct ReportRun {
  std::string key;
  std::vector<runner::SqlValue> params;  ///< value of each varied key, in SweepSpec::varied_keys() order
  bool success = false;
  std::string outcome;                   ///< "success", the failure mode, or "error" (status error)
  std::string failure_stage;             ///< "" on success or when not recorded
  double failure_time_s = 0;
  double wall_time_s = 0;
  double slip_total_m = 0;               ///< total slip distance of the run (runs.slip_total_m)
  double saturation_s = 0;               ///< time at saturation, all joints (runs.saturation_s_total, else Σ torque_peaks)
  double torque_peak_norm[3] = {0, 0, 0};  ///< peak |M| / T_n per joint class α, β, γ (max over torque_peaks)
};

/// Everything one sweep's report shows, read from the database.
struct SweepData {
  std::string db_path;
  runner::SweepRow sweep;
  runner::SweepSpec spec;
  std::vector<std::string> varied;       ///< spec.varied_keys()
  std::map<std::string, std::string> units;  ///< varied key → unit ("-" dimensionless, "" unknown)
  std::string units_source;              ///< where the units came from (for the notes)
  /// Rows of table sweep_params for this sweep (units, allowed ranges, scales, docs), in varied
  /// order; empty when the database predates the table (schema 1) or holds no rows for the sweep.
  std::vector<runner::SweepParamRow> params;
  std::map<std::string, runner::AxisScale> scales;  ///< varied key → axis scale (sweep_params, else the sweep file)
  std::vector<ReportRun> runs;           ///< counted runs, in run_index order
  std::int64_t stored_done = 0, stored_error = 0, stored_aborted = 0;  ///< rows by status
  std::vector<std::vector<std::string>> executions;  ///< started, finished, host, threads, shard, max_runs, completed, outcome, command
  bool has_slip = false, has_saturation = false, has_torque = false;  ///< which cost data the database holds
};

/// Picks a sweep: `selector` = a sweep name (its latest sweep of that name) or a numeric id;
/// empty = the latest sweep.  @throws InputError naming the database and the sweeps it holds
runner::SweepRow select_sweep(runner::Db& db, const std::string& selector);

/// Reads a sweep's runs and facts.  @throws InputError if the sweep has no counted run yet
SweepData load_sweep_data(runner::Db& db, const runner::SweepRow& sweep);

/// The default map axes: (height ratio, friction) when the sweep varies both — an
/// obstacle height key "*.height" stands in for the ratio — else its first two varied keys.  Returns nullopt when it varies fewer than two keys.
std::optional<std::pair<std::string, std::string>> default_axes(const std::vector<std::string>& varied);

/// Unit of a parameter key from the built-in table of known keys ("" if unknown).
/// Only for databases without sweep_params rows (schema version 1) whose scenario file
/// cannot be loaded to ask the parameter set itself.
std::string known_unit(const std::string& key);
/// Axis title: "key [unit]"; "-" shows as "[–]" (dimensionless), unknown units show nothing.
std::string axis_title(const std::string& key, const std::string& unit);

struct ReportInput {
  SweepData data;
  std::optional<FeasibilityTable> table;  ///< absent when the sweep varies a single key
  int min_runs = kDefaultMinRuns;
  std::string generated_at;                ///< UTC time stamp printed on the page
  std::string generator;                   ///< "hexclimb VERSION (COMMIT)"
  std::string margins_html;                ///< the margins section (analysis/margin_report.hpp), "" = none
};

/// The whole page.  Pure: the same input gives the same bytes.
std::string render_report_html(const ReportInput& in);

struct CompareInput {
  SweepData a, b;
  FeasibilityTable ta, tb;
  int min_runs = kDefaultMinRuns;
  std::string generated_at, generator;
};
/// Difference of success rates (B − A) per cell.  @throws InputError if the two tables' cells differ
std::string render_compare_html(const CompareInput& in);

struct ReportOptions {
  std::string db_path;
  std::string sweep;       ///< name or id; empty = latest
  std::string x_key, y_key;  ///< empty = default_axes()
  std::string out_dir;     ///< empty = results/<sweep name>/report
  int min_runs = kDefaultMinRuns;
};
/// Builds and writes DIR/index.html; returns its path.  @throws InputError for bad input
std::filesystem::path write_report(const ReportOptions& opt);

struct CompareOptions {
  std::string db_a, db_b;
  std::string sweep_a, sweep_b;  ///< name or id in each; empty = latest
  std::string x_key, y_key;
  std::string out_dir;           ///< empty = results/compare_<A>_vs_<B>/report
  int min_runs = kDefaultMinRuns;
};
std::filesystem::path write_compare(const CompareOptions& opt);

}  // namespace hexclimb::analysis
