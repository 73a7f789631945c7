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
#include <limits>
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
  /// The programme's static bound (runs.static_min_friction, SPEC §9): +inf where no friction
  /// is enough (NULL with a reason), NaN where the run has none (no stances, an error run, an
  /// older database).
  double static_bound = std::numeric_limits<double>::quiet_NaN();
  std::string static_reason;             ///< runs.static_reason
  std::string variant;                   ///< runs.ledge_variant: the pole_ledge variant that ran ("" for other manoeuvres)
};

/// A sweep with design = true: one designed geometry (table designs) and its runs.
struct GeometryDesign {
  std::string digest;
  std::string geometry;        ///< "pole.radius = 0.3": the sweep's varied keys the design depends on (else all its geometry keys)
  std::string status;          ///< "clean" or "none" (no design: its runs are unreachable at stage design)
  double mu_star = std::numeric_limits<double>::quiet_NaN();  ///< the design's static bound at its torque share (+inf: none)
  double torque_share = 1;
  std::string binding;         ///< status none: what bounds the geometry
  std::uint64_t runs = 0, successes = 0;
  std::string friction_key;    ///< the sweep's friction axis ("" none)
  double threshold = std::numeric_limits<double>::quiet_NaN();  ///< lowest friction at which a run of it succeeds (NaN: none)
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
  bool has_statics = false;              ///< runs has static_min_friction (schema version 3)
  bool has_variants = false;             ///< some run names a pole_ledge variant (runs.ledge_variant)
  std::vector<GeometryDesign> designs;   ///< design = true: per designed geometry, in run order (else empty)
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

/// Is `key` a friction coefficient, so that a map over it shows the static bound beside the
/// 50 % contour?  ("contact.friction", per-surface "contact.friction_pole", …)
bool is_friction_key(const std::string& key);

/// Position of a value along a map axis in the contour's cell-centre coordinates (bin b's
/// centre at b, the grid's edges at −0.5 and n − 0.5): a sampled range to scale (linear or
/// log, as binned); a numeric grid axis linearly (in log for a log axis) between the centres
/// of neighbouring values, as the contour interpolates, and half a cell beyond the end values
/// with the end interval's spacing.  No `pos` when the value lies beyond the edges, with
/// `below` (before −0.5: under the map, or left of it) or `above` (beyond n − 0.5) set; none of
/// the three for a grid axis whose values are not numeric and strictly monotonic.
struct AxisPosition {
  std::optional<double> pos;
  bool below = false, above = false;
};
AxisPosition axis_position(const AxisBinning& b, double v);

/// One row of table stage_statics.
struct StageStaticsRow {
  int stage_index = 0;
  std::string stage;
  double min_friction = std::numeric_limits<double>::quiet_NaN();  ///< +inf: no friction is enough; NaN: no sample
  double time_s = std::numeric_limits<double>::quiet_NaN();        ///< [s]
  std::string binding;
};
/// The stage_statics rows of run `key`, by stage index (empty when the table or the rows are missing).
std::vector<StageStaticsRow> load_stage_statics(runner::Db& db, const std::string& key);

inline constexpr int kDefaultViews = 12;  ///< views a report pre-renders unless told otherwise (--views)

/// The runs a report links to 3-D views (issue 19), chosen from the data alone: per map cell
/// the failure with the earliest failure time and the first success (run order), where the cell
/// has them, and the run nearest the 50 % boundary.
struct ViewLinks {
  struct Cell {
    std::string where;             ///< "contact.friction = 0.3, walk.step_length = 0.15"
    int x_bin = -1, y_bin = -1;    ///< the map cell (−1 without a map: a one-parameter bin)
    std::uint64_t runs = 0, successes = 0;
    int failure = -1;              ///< index into SweepData::runs, −1 none
    int success = -1;
  };
  std::vector<Cell> cells;         ///< the map's cells in table order (or the one varied key's bins)
  int boundary = -1;               ///< the run nearest the 50 % boundary, −1 none
  std::string boundary_why;        ///< how it was chosen
  int limit = 0;                   ///< at most this many views are pre-rendered
  /// Runs to pre-render, at most `limit`, in priority order: the boundary run, then the cells
  /// from the one whose success rate is nearest 50 %, each with its failure then its success.
  std::vector<int> render;
  std::size_t linked = 0;          ///< distinct runs linked
};
ViewLinks choose_view_links(const SweepData& d, const std::optional<FeasibilityTable>& t, int limit);

/// A view write_report pre-rendered (or tried to).
struct RenderedView {
  std::string file;                ///< relative to index.html ("views/KEY.html"); empty: not written
  bool reproduces = false;         ///< the re-simulation's digest and columns equal the stored run's
  std::string note;                ///< why it was not written, or how it differs from the stored run
  std::uintmax_t bytes = 0;
};

struct ReportInput {
  SweepData data;
  std::optional<FeasibilityTable> table;  ///< absent when the sweep varies a single key
  int min_runs = kDefaultMinRuns;
  std::string generated_at;                ///< UTC time stamp printed on the page
  std::string generator;                   ///< "hexclimb VERSION (COMMIT)"
  int view_limit = kDefaultViews;          ///< as given to choose_view_links
  std::string views_dir = "views";         ///< where `replay --view` commands on the page write (DIR/views)
  std::map<std::string, RenderedView> views;  ///< run key → its pre-rendered view
  std::string stage_statics_key;           ///< run of the per-stage chart ("" none)
  std::vector<StageStaticsRow> stage_statics;  ///< its rows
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
  int views = kDefaultViews;  ///< views pre-rendered into DIR/views (0: none)
  std::string base_dir = {};  ///< directory the sweep file was in, if the stored one is not valid here (views)
  bool check = false;         ///< PRAGMA quick_check of the file first (else the cheap check on open only)
};
/// What write_report wrote besides the page.
struct ReportWritten {
  std::filesystem::path index;
  int views = 0;                 ///< view pages written
  int views_not_reproduced = 0;  ///< of which the re-simulation differs from the stored run
  int views_failed = 0;          ///< runs that could not be re-simulated
  std::uintmax_t view_bytes = 0;
  double view_s = 0;             ///< time to re-simulate and write them [s]
};
/// Builds and writes DIR/index.html and its views (DIR/views/KEY.html, re-simulated as
/// `replay --view` does; view files of earlier reports that are no longer linked are removed);
/// returns the page's path.  @throws InputError for bad input
std::filesystem::path write_report(const ReportOptions& opt, ReportWritten* written = nullptr);

struct CompareOptions {
  std::string db_a, db_b;
  std::string sweep_a, sweep_b;  ///< name or id in each; empty = latest
  std::string x_key, y_key;
  std::string out_dir;           ///< empty = results/compare_<A>_vs_<B>/report
  int min_runs = kDefaultMinRuns;
  bool check = false;            ///< PRAGMA quick_check of both files first (else the cheap check on open only)
};
std::filesystem::path write_compare(const CompareOptions& opt);

}  // namespace hexclimb::analysis
