#pragma once
// Internal to the report page (analysis/report/*.cpp): the pieces its parts share and
// the parts themselves, each rendering one piece of the page as HTML/SVG text.  The
// public interface is analysis/report.hpp; only the report's sources and its tests
// include this header.
//
//   common.cpp           formatting, failure modes, per-cell aggregates, bin labels, units
//   feasibility_map.cpp  the feasibility map and the map block, base_map, scatter of runs
//   static_bound.cpp     the static-bound overlay of maps over friction, axis_position
//   failures.cpp         "Why it fails": failure-mode, breakdown and stage maps, stage chart
//   costs.cpp            "What it costs": torque, slip and saturation maps
//   one_parameter.cpp    success rate against each varied key
//   stage_statics.cpp    the per-stage charts of the static bound of one run
//   view_links.cpp       which runs get 3-D views, and the section linking them
//   summary.cpp          sweep facts, reproduce, how to read the page
//   designs.cpp          design = true: each geometry's design and static bound beside its threshold
//   page.cpp             the page's frame (HTML skeleton, CSS, header) and its sections' order
//   compare.cpp          the comparison page of two sweeps
//   data.cpp             reading a sweep's data from the database
//   write.cpp            writing index.html and the views
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/report.hpp"
#include "analysis/svg.hpp"

namespace hexclimb::analysis::report_detail {

using runner::SqlValue;
namespace fs = std::filesystem;

// Where the feasibility map sits on the page, in CSS px: below a header of fixed
// height, at a fixed left padding.  The browser test reads these back from the
// page (data-page-left / data-page-top) and checks the screenshot's pixels there.
inline constexpr int kHeaderHeightPx = 44;
inline constexpr int kPagePadPx = 16;
inline constexpr int kMapTopGapPx = 8;

// ------------------------------------------------------------------ common.cpp

std::string fmt(const char* f, double x);  ///< snprintf of one double
std::string pct(double x);                 ///< "12.3 %" of a fraction
std::string pct0(double x);                ///< "12 %" of a fraction
std::string g4(double x);                  ///< %.4g
std::string esc(const std::string& s);     ///< svg::escape

double as_real(const SqlValue& v, double fallback = std::numeric_limits<double>::quiet_NaN());
std::string as_text(const SqlValue& v);    ///< "" for NULL

std::uint64_t count_success(const std::vector<ReportRun>& runs);
/// Failure modes in the order the page lists them (SPEC §7), then any other alphabetically.
const std::vector<std::string>& known_modes();
/// The failure modes of `runs`, in known_modes() order, then any other alphabetically.
std::vector<std::string> modes_present(const std::vector<ReportRun>& runs);

/// Seconds since the epoch of "YYYY-MM-DDTHH:MM:SS(.mmm)Z"; NaN if it does not parse.
double parse_utc(const std::string& s);
std::string duration_text(double s);       ///< "12.3 s", "4.5 min", "1.20 h"; "–" if not finite

// Per-cell statistics of a value over the successful runs of the cell.
struct Stat {
  std::size_t n = 0;
  double sum = 0, min = std::numeric_limits<double>::infinity(), max = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    ++n;
    sum += v;
    min = std::min(min, v);
    max = std::max(max, v);
  }
  double mean() const { return n ? sum / double(n) : std::numeric_limits<double>::quiet_NaN(); }
};

struct CellAgg {
  std::uint64_t runs = 0, successes = 0;
  std::map<std::string, std::uint64_t> failures;  // mode → count
  std::map<std::string, std::uint64_t> stages;    // first-failure stage → count
  std::map<std::string, std::uint64_t> variants;  // pole_ledge variant that ran → count (none for other manoeuvres)
  std::map<std::string, std::uint64_t> variant_successes;  // variant → successes
  Stat torque[3], slip, saturation;               // over successful runs
};

/// A map cell at c's bins, marked empty (no runs) or few (fewer than min_runs).
svg::MapCell cell_frame(const FeasibilityCell& c, std::uint64_t runs, int min_runs);
/// Index of a varied key in data.varied.  @pre the key is varied (binning_for checked it)
std::size_t varied_index(const SweepData& d, const std::string& key);
/// Per-cell aggregates over the feasibility table's cells (index x_bin · ny + y_bin), binned by
/// the table's own AxisBinning::bin_of.  @throws std::logic_error if its counts differ from the table's
std::vector<CellAgg> aggregate(const SweepData& d, const FeasibilityTable& t);

/// Label of a bin as shown on axes and in tooltips: numeric grid values to 6 significant
/// digits (0.36000000000000004 shows as 0.36); data-* attributes keep the exact label().
std::string display_label(const AxisBinning& b, int bin);
std::vector<std::string> bin_labels(const AxisBinning& b);      ///< label() of every bin
std::vector<std::string> display_labels(const AxisBinning& b);  ///< display_label() of every bin
std::string unit_of(const SweepData& d, const std::string& key);
runner::AxisScale scale_of(const SweepData& d, const std::string& key);

/// "x.key = x label, y.key = y label" of a cell.
std::string cell_where(const FeasibilityTable& t, const FeasibilityCell& c);
/// "slip 2, fall 1" of a cell's failures in `modes` order; "none" if it has none.
std::string failures_text(const CellAgg& a, const std::vector<std::string>& modes);
/// "success", or "slip in step.2 at 1.20 s".
std::string outcome_of(const ReportRun& r);

// ------------------------------------------------------------------ static_bound.cpp

/// "a LOWER bound on the friction needed: …", said wherever the page shows μ*.
extern const char* kLowerBoundText;
/// The static bound over a map with friction on an axis (std::nullopt otherwise, or when no
/// run has one): per bin of the other axis, the largest programme bound (runs.static_min_friction)
/// among the runs of that column of the map, placed along the friction axis by axis_position().
/// `of` is appended to its names (" of A" on the comparison page).
std::optional<svg::BoundOverlay> static_bound_overlay(const SweepData& d, const FeasibilityTable& t,
                                                      const std::string& of = "");

// ------------------------------------------------------------------ feasibility_map.cpp

/// A map over the table's axes with their titles and labels, and the static bound where it has one.
svg::MapSpec base_map(const SweepData& d, const FeasibilityTable& t, const std::string& id, const std::string& title);
/// The 50 % contour of a table's success rates (cells without runs excluded).
std::vector<svg::Segment> contour_50(const FeasibilityTable& t);
svg::Legend rate_legend();  ///< viridis 0..100 %, a mark at 50 %
/// How a grid axis' values lie in its scale: one column per value is to scale only if Even.
enum class Spacing { NotNumeric, Even, Uneven };
Spacing grid_spacing(const AxisBinning& b, runner::AxisScale scale);
/// Note under the map for grid axes the maps do not draw to their scale; "" if none.
std::string spacing_note(const SweepData& d, const FeasibilityTable& t);
/// The feasibility map's SVG: one cell per table cell with its rate, k/n and Wilson interval;
/// cells link to their row of the views table when `links` is given.
std::string feasibility_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg,
                            int min_runs, const std::string& id, const ViewLinks* links = nullptr);
/// Runs as points over the map's axes, for sweeps that sample a continuous range.
/// Grid axes with numeric values are placed by value.  Empty when an axis is not numeric.
std::string scatter_of_runs(const SweepData& d, const FeasibilityTable& t);
/// The page's <section id="map-block">: the feasibility map and its caption, or the note that
/// a one-key sweep has no map.  `agg` is aggregate() of in.table (set when in.table is).
std::string map_block(const ReportInput& in, const std::optional<std::vector<CellAgg>>& agg, const ViewLinks& links);
/// "Runs as sampled" (the scatter) for a map with a sampled axis; "" otherwise.
std::string sampled_runs_section(const ReportInput& in);

// ------------------------------------------------------------------ one_parameter.cpp

std::string one_parameter_chart(const SweepData& d, const std::string& key);
std::string one_parameter_section(const SweepData& d);  ///< "One parameter at a time"

// ------------------------------------------------------------------ failures.cpp

std::string dominant_mode_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg,
                              int min_runs);
std::string breakdown_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg,
                          int min_runs);
std::string stage_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg, int min_runs);
/// The chart of the first failures' stages (rows, earliest first) by failure mode.
std::string stage_chart(const SweepData& d);
/// "Why it fails": the three failure maps (with a table) and the stage chart.
std::string failures_section(const ReportInput& in, const std::optional<std::vector<CellAgg>>& agg);
/// The variant of each cell of a pole_ledge map (analysis/report/variants.cpp): "" for other sweeps.
std::string variants_section(const ReportInput& in, const std::optional<std::vector<CellAgg>>& agg);
// designs.cpp: a sweep with design = true, its geometries' designs beside their simulated thresholds
std::string designs_section(const SweepData& d);
/// The variant most of a cell's runs ran ("" where none names one); ties: alphabetical.
std::string cell_variant(const CellAgg& a);
/// A pole -> ledge variant's colour in the report (level, tilt, side; grey for none).
svg::Rgb variant_colour(const std::string& v);
/// Each variant's cells (the variant most of a cell's runs ran) as an outline for the feasibility map.
std::vector<svg::RegionOutline> variant_regions(const FeasibilityTable& t, const std::vector<CellAgg>& agg);

// ------------------------------------------------------------------ costs.cpp

/// A cost map: the maximum over the successful runs of each cell.
std::string cost_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg, int min_runs,
                     const std::string& id, const std::string& title, const std::string& legend_title,
                     const Stat CellAgg::*stat, int torque_class, double floor_hi, const std::string& unit_text);
/// "What it costs" (with a table; "" without one).
std::string costs_section(const ReportInput& in, const std::optional<std::vector<CellAgg>>& agg);

// ------------------------------------------------------------------ stage_statics.cpp

/// "The static bound per stage": the chart of μ* of run in.stage_statics_key and its table.
std::string stage_statics_section(const ReportInput& in, const ViewLinks& links);

// ------------------------------------------------------------------ view_links.cpp

/// A link to a run's pre-rendered view, or the command that writes it.
std::string view_ref(const ReportInput& in, const ReportRun& r);
/// "Runs to look at: 3-D views": the boundary run and each cell's failure and success.
std::string views_section(const ReportInput& in, const ViewLinks& links);

// ------------------------------------------------------------------ summary.cpp

/// The varied parameters: how each was varied, its unit, scale and allowed range.
std::string varied_table(const SweepData& d, const std::string& id_prefix);
/// The sweep's facts and its varied parameters; ids prefixed with `id_prefix` ("a-" on the comparison page).
std::string sweep_facts_table(const SweepData& d, const std::string& id_prefix = "");
std::string reproduce_section(const SweepData& d);
std::string method_notes(const SweepData& d, const std::optional<FeasibilityTable>& t, int min_runs);

// ------------------------------------------------------------------ page.cpp

/// From <!DOCTYPE html> to <body>: the title and the page's CSS.
std::string page_head(const std::string& title);

}  // namespace hexclimb::analysis::report_detail
