#pragma once
// Building blocks of the report's inline SVG figures: text escaping, colour
// scales, the 50 % contour (marching squares) and a cell-map renderer.
// Pure functions of their arguments; no state.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hexclimb::analysis::svg {

/// Escapes & < > " ' for use in XML text and attribute values.
std::string escape(std::string_view s);
/// Fixed-point number for SVG coordinates (2 decimals, no trailing zeros).
std::string num(double x);

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};
std::string hex(Rgb c);                ///< "#rrggbb"
double luminance(Rgb c);               ///< relative luminance in [0, 1] (sRGB, WCAG)

/// Viridis sampled at 9 fixed stops, linear in between; t in [0, 1] (clamped).
/// Perceptually uniform, monotonic in lightness (prints in grey), colour-blind safe.
Rgb viridis(double t);
/// The 9 stops of viridis(), t = 0, 1/8, ..., 1.
const std::vector<Rgb>& viridis_stops();
/// Diverging orange–white–purple (ColorBrewer PuOr, 9 stops), t in [-1, 1]:
/// −1 orange, 0 white, +1 purple.  Colour-blind safe; its lightness is symmetric,
/// so the sign is read from the cell text when printed in grey.
Rgb diverging(double t);
/// Okabe–Ito colour of an outcome: "success", a failure mode, "error", or anything else (grey).
Rgb outcome_colour(const std::string& outcome);

/// One contour segment in cell-centre coordinates: the centre of cell (i, j) is (i, j).
struct Segment {
  double x0, y0, x1, y1;
};
/// Marching squares at `level` over a nx × ny grid of values (index i·ny + j, i = x bin,
/// j = y bin); `valid` marks cells with data (a square touching an invalid cell is skipped).
/// A value ≥ level counts as inside.  Saddles are resolved by the mean of the four corners.
std::vector<Segment> marching_squares(const std::vector<double>& values, const std::vector<bool>& valid, int nx, int ny,
                                      double level);

/// One cell of a map.
struct MapCell {
  int x_bin = 0, y_bin = 0;
  Rgb fill;
  bool empty = false;                 ///< no data: drawn blank with a cross
  bool few = false;                   ///< too few runs: hatched
  std::string text;                   ///< drawn inside the cell if it fits ('\n' separates lines)
  std::string tooltip;                ///< <title>: exact numbers
  std::vector<std::pair<std::string, std::string>> data;  ///< data-* attributes (name without "data-")
  std::string href;                   ///< the cell links here when not empty (e.g. "#views-cell-0-1")
  /// Optional horizontal stacked breakdown drawn instead of a flat fill: (fraction, colour).
  std::vector<std::pair<double, Rgb>> stack;
};

/// A colour legend: either a continuous bar (stops sampled from `scale`) or categories.
struct Legend {
  std::string title;
  bool continuous = true;
  double lo = 0, hi = 1;              ///< continuous: value range
  std::string tick_format = "%.3g";   ///< printf format of the tick values
  double tick_scale = 1;              ///< tick value shown = value · tick_scale (e.g. 100 for %)
  std::string tick_suffix;            ///< e.g. " %"
  Rgb (*scale)(double) = nullptr;     ///< continuous: colour of a t in [0, 1]
  bool diverging = false;             ///< continuous: scale takes t in [-1, 1]
  std::vector<double> marks;          ///< continuous: values marked by a line (e.g. 0.5 for the contour)
  std::vector<std::pair<std::string, Rgb>> categories;
};

/// A bound drawn over a map beside the 50 % contour (the static friction bound): one value per
/// column when it is a value of the y axis (`along_y`), else one per row, each placed in the
/// contour's cell-centre coordinates (the centre of bin b at b, the grid's edges at −0.5 and
/// n − 0.5).  Drawn as a level across each column, joined into a staircase between neighbours,
/// with a marker at the column's centre; an infinite bound is a filled triangle at the top
/// (right) edge, a finite one beyond the axis' range a hollow triangle at that edge.
struct BoundMark {
  enum class Kind { Inside, Below, Above, Infinite };
  int bin = 0;                        ///< x bin (along_y) or y bin
  double pos = 0;                     ///< Inside: position along the bound's axis (cell-centre coordinates)
  Kind kind = Kind::Inside;
  std::string tooltip;
  std::vector<std::pair<std::string, std::string>> data;  ///< data-* attributes of the marker
};
struct BoundOverlay {
  std::string css_class = "static-bound";  ///< class of its <g> (also data-* on it: data-axis)
  std::string title;                  ///< <title> of the line
  bool along_y = true;
  std::vector<BoundMark> marks;       ///< ascending bins
  Rgb colour{0xD5, 0x5E, 0x00};
  std::string dash;                   ///< stroke-dasharray ("" solid)
  std::vector<std::string> legend_lines;  ///< its legend entry, one text line each
};

/// A region of cells outlined over a map (for example the cells one pole -> ledge variant ran in):
/// its boundary as cell edges, in cell-edge coordinates (x 0 … nx, y 0 … ny, y 0 at the bottom).
struct RegionOutline {
  std::string name;                   ///< its legend entry and data-region attribute
  Rgb colour;
  std::vector<Segment> edges;
};
/// The boundary of the cells marked in `in` (index i·ny + j): every edge between a marked cell and an
/// unmarked one or the map's border.
std::vector<Segment> region_edges(const std::vector<bool>& in, int nx, int ny);

struct MapSpec {
  std::string id;                     ///< SVG element id (unique in the page)
  std::string css_class = "map";
  std::string title;                  ///< <title> of the whole figure (accessibility)
  std::string x_title, y_title;       ///< axis titles with units
  std::vector<std::string> x_labels, y_labels;  ///< one per bin; y bin 0 at the bottom
  std::vector<MapCell> cells;
  std::vector<Segment> contour;       ///< drawn over the cells (cell-centre coordinates)
  std::string contour_title;
  std::vector<BoundOverlay> bounds;   ///< drawn over the contour; with a bound, the legend also explains the lines
  std::vector<RegionOutline> regions;  ///< outlined over the cells, under the contour; each in the legend
  Legend legend;
  int target_width_px = 480, target_height_px = 360;  ///< size of the cell area, before clamping
};

/// Layout of a map: where the cell area is inside the SVG (CSS px = SVG user units).
struct MapLayout {
  double left, top, cell_w, cell_h, width, height;
};
MapLayout layout_of(const MapSpec& spec);

/// Renders the map as one <svg> element (width/height in CSS px, no viewBox scaling).
std::string render_map(const MapSpec& spec);

/// A point-with-interval chart: success rate against one parameter, the points at
/// equally spaced (categorical) positions labelled with IntervalPoint::label, or at
/// their values `x` on a numeric axis (linear or log) with its own ticks.
struct IntervalPoint {
  std::string label;
  double x = 0;                       ///< position on a numeric axis (ignored on a categorical one)
  std::optional<double> value;        ///< none: no runs in this bin
  double lo = 0, hi = 1;
  std::string tooltip;
  std::vector<std::pair<std::string, std::string>> data;
};
struct NumericAxis {
  double lo = 0, hi = 1;              ///< value range drawn (log: lo > 0)
  bool log = false;
};
struct IntervalChart {
  std::string id, title, x_title, y_title;
  std::vector<IntervalPoint> points;
  std::optional<NumericAxis> numeric;  ///< set: points at x on this axis; the svg has data-x-scale="log"/"linear"
};
/// Tick values of a log axis over [lo, hi] (0 < lo < hi): decades, or 1-2-5 or 1…9 per
/// decade when the range spans too few decades for three ticks.
std::vector<double> log_ticks(double lo, double hi);
std::string render_interval_chart(const IntervalChart& chart);

/// Horizontal stacked bars: one bar per row, segments (count, category colour).
struct StackedRow {
  std::string label;
  std::vector<std::pair<std::string, std::int64_t>> segments;  ///< category → count
};
struct StackedChart {
  std::string id, title, x_title;
  std::vector<StackedRow> rows;
  std::vector<std::pair<std::string, Rgb>> categories;  ///< legend order
};
std::string render_stacked_chart(const StackedChart& chart);

/// Vertical bars over categories (labels rotated when they do not fit), on a linear value axis
/// from 0: the static bound of each stage of a run.  An infinite value is a full-height bar
/// drawn hatched with "∞" above it; a missing one a dash.
struct Bar {
  std::string label;
  std::optional<double> value;        ///< finite value; none: infinite (unless missing)
  bool missing = false;               ///< no value (e.g. a stage without a sample)
  std::string tooltip;
  std::vector<std::pair<std::string, std::string>> data;  ///< data-* attributes of the bar's <g>
};
struct BarChart {
  std::string id, title, x_title, y_title;
  std::vector<Bar> bars;
  Rgb colour{0xD5, 0x5E, 0x00};
  std::vector<std::pair<double, std::string>> ref_lines;  ///< dashed horizontal lines (value, label)
};
std::string render_bar_chart(const BarChart& chart);

/// Runs as points over two continuous axes: successes as filled circles, failures as
/// crosses (the shape tells them apart in grey), both in their outcome colour.
struct ScatterPoint {
  double x = 0, y = 0;
  std::string outcome;                ///< "success" or the failure mode
  std::string tooltip;
};
struct ScatterAxis {
  std::string title;
  double lo = 0, hi = 1;
  bool log = false;
};
struct ScatterChart {
  std::string id, title;
  ScatterAxis x, y;
  std::vector<ScatterPoint> points;
  std::vector<std::string> outcomes;  ///< legend order
};
std::string render_scatter(const ScatterChart& chart);

}  // namespace hexclimb::analysis::svg
