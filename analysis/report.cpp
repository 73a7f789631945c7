#include "analysis/report.hpp"

#include "analysis/adaptive_report.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "analysis/margin_report.hpp"
#include "analysis/svg.hpp"
#include "analysis/view_replay.hpp"
#include "experiments/run.hpp"
#include "experiments/runner/code_version.hpp"
#include "experiments/runner/record.hpp"

namespace hexclimb::analysis {

using runner::SqlValue;
namespace fs = std::filesystem;

// Where the feasibility map sits on the page, in CSS px: below a header of fixed
// height, at a fixed left padding.  The browser test reads these back from the
// page (data-page-left / data-page-top) and checks the screenshot's pixels there.
inline constexpr int kHeaderHeightPx = 44;
inline constexpr int kPagePadPx = 16;
inline constexpr int kMapTopGapPx = 8;

namespace {

// ------------------------------------------------------------------ helpers

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}
std::string pct(double x) { return fmt("%.1f", 100.0 * x) + " %"; }
std::string pct0(double x) { return fmt("%.0f", 100.0 * x) + " %"; }
std::string g4(double x) { return fmt("%.4g", x); }
std::string esc(const std::string& s) { return svg::escape(s); }

double as_real(const SqlValue& v, double fallback = std::numeric_limits<double>::quiet_NaN()) {
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<std::int64_t>(&v)) return double(*i);
  return fallback;
}
std::string as_text(const SqlValue& v) {
  if (std::holds_alternative<std::monostate>(v)) return "";
  return runner::sql_text(v);
}

std::uint64_t count_success(const std::vector<ReportRun>& runs) {
  std::uint64_t k = 0;
  for (const auto& r : runs) k += r.success ? 1 : 0;
  return k;
}

/// Failure modes in the order the page lists them (SPEC §7), then any other alphabetically.
const std::vector<std::string>& known_modes() {
  static const std::vector<std::string> m{"slip", "fall", "collision", "unreachable", "timeout", "numerical", "error"};
  return m;
}
std::vector<std::string> modes_present(const std::vector<ReportRun>& runs) {
  std::set<std::string> seen;
  for (const auto& r : runs)
    if (!r.success) seen.insert(r.outcome);
  std::vector<std::string> out;
  for (const auto& m : known_modes())
    if (seen.erase(m)) out.push_back(m);
  for (const auto& m : seen) out.push_back(m);
  return out;
}

/// Seconds since the epoch of "YYYY-MM-DDTHH:MM:SS(.mmm)Z"; NaN if it does not parse.
double parse_utc(const std::string& s) {
  int Y, M, D, h, m;
  double sec;
  if (std::sscanf(s.c_str(), "%d-%d-%dT%d:%d:%lfZ", &Y, &M, &D, &h, &m, &sec) != 6)
    return std::numeric_limits<double>::quiet_NaN();
  std::tm tm{};
  tm.tm_year = Y - 1900;
  tm.tm_mon = M - 1;
  tm.tm_mday = D;
  tm.tm_hour = h;
  tm.tm_min = m;
  return double(timegm(&tm)) + sec;
}

std::string duration_text(double s) {
  if (!std::isfinite(s)) return "–";
  if (s < 120) return fmt("%.1f s", s);
  if (s < 7200) return fmt("%.1f min", s / 60);
  return fmt("%.2f h", s / 3600);
}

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
  Stat torque[3], slip, saturation;               // over successful runs
};

/// A map cell at c's bins, marked empty (no runs) or few (fewer than min_runs).
svg::MapCell cell_frame(const FeasibilityCell& c, std::uint64_t runs, int min_runs) {
  svg::MapCell mc;
  mc.x_bin = c.x_bin;
  mc.y_bin = c.y_bin;
  mc.empty = runs == 0;
  mc.few = runs > 0 && runs < std::uint64_t(min_runs);
  return mc;
}

/// Index of a varied key in data.varied.  @pre the key is varied (binning_for checked it)
std::size_t varied_index(const SweepData& d, const std::string& key) {
  for (std::size_t i = 0; i < d.varied.size(); ++i)
    if (d.varied[i] == key) return i;
  throw std::logic_error("report: key '" + key + "' missing from the varied keys");
}

/// Per-cell aggregates over the feasibility table's cells, binned by the table's own
/// AxisBinning::bin_of.  Checks that its counts equal the table's (one binning, one count).
std::vector<CellAgg> aggregate(const SweepData& d, const FeasibilityTable& t) {
  const int nx = t.x.bin_count(), ny = t.y.bin_count();
  std::vector<CellAgg> agg(std::size_t(nx * ny));
  const std::size_t ix = varied_index(d, t.x.key), iy = varied_index(d, t.y.key);
  for (const auto& r : d.runs) {
    const int bx = t.x.bin_of(r.params[ix]), by = t.y.bin_of(r.params[iy]);
    if (bx < 0 || by < 0) continue;
    CellAgg& a = agg[std::size_t(bx * ny + by)];
    ++a.runs;
    if (r.success) {
      ++a.successes;
      for (int k = 0; k < 3; ++k) a.torque[k].add(r.torque_peak_norm[k]);
      a.slip.add(r.slip_total_m);
      a.saturation.add(r.saturation_s);
    } else {
      ++a.failures[r.outcome];
      ++a.stages[r.failure_stage.empty() ? "(none)" : r.failure_stage];
    }
  }
  for (const auto& c : t.cells) {
    const CellAgg& a = agg[std::size_t(c.x_bin * ny + c.y_bin)];
    if (a.runs != c.runs || a.successes != c.successes)
      throw std::logic_error("report: cell (" + c.x_label + ", " + c.y_label + ") counts " + std::to_string(a.runs) +
                             "/" + std::to_string(a.successes) + " runs but feasibility() counts " +
                             std::to_string(c.runs) + "/" + std::to_string(c.successes));
  }
  return agg;
}

/// Label of a bin as shown on axes and in tooltips: numeric grid values to 6 significant
/// digits (0.36000000000000004 shows as 0.36); data-* attributes keep the exact label().
std::string display_label(const AxisBinning& b, int bin) {
  if (b.exact) {
    const SqlValue& v = b.values[std::size_t(bin)];
    if (std::holds_alternative<double>(v)) return fmt("%.6g", std::get<double>(v));
  }
  return b.label(bin);
}

std::vector<std::string> bin_labels(const AxisBinning& b) {
  std::vector<std::string> out;
  for (int i = 0; i < b.bin_count(); ++i) out.push_back(b.label(i));
  return out;
}
std::vector<std::string> display_labels(const AxisBinning& b) {
  std::vector<std::string> out;
  for (int i = 0; i < b.bin_count(); ++i) out.push_back(display_label(b, i));
  return out;
}

std::string unit_of(const SweepData& d, const std::string& key) {
  auto it = d.units.find(key);
  return it == d.units.end() ? known_unit(key) : it->second;
}
runner::AxisScale scale_of(const SweepData& d, const std::string& key) {
  auto it = d.scales.find(key);
  return it == d.scales.end() ? runner::AxisScale::Linear : it->second;
}

const char* kLowerBoundText =
    "a LOWER bound on the friction needed: the LP picks the best force distribution; the servo does not";

/// The static bound over a map with friction on an axis (std::nullopt otherwise, or when no
/// run has one): per bin of the other axis, the largest programme bound (runs.static_min_friction)
/// among the runs of that column of the map, placed along the friction axis by axis_position().
std::optional<svg::BoundOverlay> static_bound_overlay(const SweepData& d, const FeasibilityTable& t,
                                                      const std::string& of = "") {
  if (!d.has_statics) return std::nullopt;
  const bool along_y = is_friction_key(t.y.key);
  if (!along_y && !is_friction_key(t.x.key)) return std::nullopt;
  const AxisBinning& fa = along_y ? t.y : t.x;  // the friction axis
  const AxisBinning& oa = along_y ? t.x : t.y;  // one mark per bin of this one
  if (!axis_position(fa, fa.bin_lo(0)).pos) return std::nullopt;  // a grid that is not numeric and monotonic
  const std::size_t ix = varied_index(d, t.x.key), iy = varied_index(d, t.y.key);
  struct Col {
    std::uint64_t n = 0;
    double max = -std::numeric_limits<double>::infinity();
    const ReportRun* at = nullptr;
  };
  std::vector<Col> cols(std::size_t(oa.bin_count()));
  for (const auto& r : d.runs) {
    if (std::isnan(r.static_bound)) continue;
    const int bx = t.x.bin_of(r.params[ix]), by = t.y.bin_of(r.params[iy]);
    if (bx < 0 || by < 0) continue;
    Col& c = cols[std::size_t(along_y ? bx : by)];
    ++c.n;
    if (r.static_bound > c.max) {
      c.max = r.static_bound;
      c.at = &r;
    }
  }
  svg::BoundOverlay b;
  b.along_y = along_y;
  b.title = "static bound" + of + ": the largest programme bound μ* among the runs at each " + oa.key + " — " +
            kLowerBoundText;
  b.legend_lines = {"static bound μ*" + of + ":", "a LOWER bound on the", "friction needed (the LP",
                    "picks the best force", "distribution; the servo", "does not)"};
  for (int k = 0; k < oa.bin_count(); ++k) {
    const Col& c = cols[std::size_t(k)];
    if (!c.n) continue;
    svg::BoundMark m;
    m.bin = k;
    const bool inf = std::isinf(c.max);
    const AxisPosition ap = inf ? AxisPosition{} : axis_position(fa, c.max);
    m.kind = inf ? svg::BoundMark::Kind::Infinite
             : ap.pos ? svg::BoundMark::Kind::Inside
             : ap.below ? svg::BoundMark::Kind::Below
                        : svg::BoundMark::Kind::Above;
    if (ap.pos) m.pos = *ap.pos;
    const std::string value = inf ? std::string("∞ (no friction is enough)") : g4(c.max);
    m.tooltip = "static bound" + of + " μ* = " + value + " at " + oa.key + " = " + display_label(oa, k) +
                "\nthe largest programme bound of the " + std::to_string(c.n) + " run" + (c.n == 1 ? "" : "s") +
                " in this " + (along_y ? "column" : "row") +
                (m.kind == svg::BoundMark::Kind::Below   ? "\n(below the " + fa.key + " axis)"
                 : m.kind == svg::BoundMark::Kind::Above ? "\n(above the " + fa.key + " axis)"
                                                         : "") +
                (c.at->static_reason.empty() ? "" : "\n" + c.at->static_reason) + "\n" + kLowerBoundText;
    m.data = {{"bin", std::to_string(k)},
              {"bound", inf ? std::string("inf") : format_double(c.max)},
              {"pos", ap.pos ? format_double(*ap.pos) : std::string()},
              {"runs", std::to_string(c.n)},
              {"key", c.at->key}};
    b.marks.push_back(std::move(m));
  }
  if (b.marks.empty()) return std::nullopt;
  return b;
}

svg::MapSpec base_map(const SweepData& d, const FeasibilityTable& t, const std::string& id, const std::string& title) {
  svg::MapSpec m;
  m.id = id;
  m.title = title;
  m.x_title = axis_title(t.x.key, unit_of(d, t.x.key));
  m.y_title = axis_title(t.y.key, unit_of(d, t.y.key));
  m.x_labels = display_labels(t.x);
  m.y_labels = display_labels(t.y);
  if (auto b = static_bound_overlay(d, t)) m.bounds.push_back(std::move(*b));
  return m;
}

std::string cell_where(const FeasibilityTable& t, const FeasibilityCell& c) {
  return t.x.key + " = " + display_label(t.x, c.x_bin) + ", " + t.y.key + " = " + display_label(t.y, c.y_bin);
}

std::string failures_text(const CellAgg& a, const std::vector<std::string>& modes) {
  std::string s;
  for (const auto& m : modes) {
    auto it = a.failures.find(m);
    if (it != a.failures.end()) s += (s.empty() ? "" : ", ") + m + " " + std::to_string(it->second);
  }
  return s.empty() ? "none" : s;
}

/// The 50 % contour of a table's success rates (cells without runs excluded).
std::vector<svg::Segment> contour_50(const FeasibilityTable& t) {
  const int nx = t.x.bin_count(), ny = t.y.bin_count();
  std::vector<double> v(std::size_t(nx * ny), 0.0);
  std::vector<bool> ok(std::size_t(nx * ny), false);
  for (const auto& c : t.cells) {
    v[std::size_t(c.x_bin * ny + c.y_bin)] = c.success_rate;
    ok[std::size_t(c.x_bin * ny + c.y_bin)] = c.runs > 0;
  }
  return svg::marching_squares(v, ok, nx, ny, 0.5);
}

svg::Legend rate_legend() {
  svg::Legend lg;
  lg.title = "success rate";
  lg.lo = 0;
  lg.hi = 1;
  lg.tick_format = "%.0f";
  lg.tick_scale = 100;
  lg.tick_suffix = " %";
  lg.scale = &svg::viridis;
  lg.marks = {0.5};
  return lg;
}

/// How a grid axis' values lie in its scale: one column per value is to scale only if Even.
enum class Spacing { NotNumeric, Even, Uneven };
Spacing grid_spacing(const AxisBinning& b, runner::AxisScale scale) {
  std::vector<double> t;
  for (const auto& v : b.values) {
    const double x = as_real(v);
    if (!std::isfinite(x) || (scale == runner::AxisScale::Log && !(x > 0))) return Spacing::NotNumeric;
    t.push_back(scale == runner::AxisScale::Log ? std::log(x) : x);
  }
  if (t.size() < 2) return Spacing::Even;
  const double span = t.back() - t.front(), step = span / double(t.size() - 1);
  if (!(span > 0)) return Spacing::Uneven;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (std::abs(t[i] - t.front() - double(i) * step) > 1e-6 * span) return Spacing::Uneven;
  return Spacing::Even;
}

/// Note under the map for grid axes the maps do not draw to their scale (one column or row
/// per grid value, equally spaced), and for log grid axes that they do.
std::string spacing_note(const SweepData& d, const FeasibilityTable& t) {
  std::string text;
  for (const AxisBinning* b : {&t.x, &t.y}) {
    if (!b->exact) continue;
    const bool log = scale_of(d, b->key) == runner::AxisScale::Log;
    const Spacing sp = grid_spacing(*b, scale_of(d, b->key));
    const std::string k = "<code>" + esc(b->key) + "</code>";
    if (sp == Spacing::Uneven)
      text += std::string(text.empty() ? "" : " ") + (log ? "Log axis " : "Axis ") + k +
              ": its grid values are not equally spaced" + (log ? " in log" : "") +
              ", but the maps draw one column (row) per value, equally spaced — not to scale. Its one-parameter view "
              "below is drawn to scale" + (log ? " on a log axis." : ".");
    else if (log && sp == Spacing::Even)
      text += std::string(text.empty() ? "" : " ") + "Log axis " + k +
              ": one column (row) per grid value, equally spaced — to scale in log. Its one-parameter view below "
              "uses a log axis.";
  }
  return text.empty() ? "" : "<p class=\"note\" id=\"axis-spacing-note\">" + text + "</p>\n";
}

std::string views_row_id(const ViewLinks::Cell& c, std::size_t index) {
  return c.x_bin >= 0 ? "views-cell-" + std::to_string(c.x_bin) + "-" + std::to_string(c.y_bin)
                      : "views-cell-" + std::to_string(index);
}

std::string feasibility_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg,
                            int min_runs, const std::string& id, const ViewLinks* links = nullptr) {
  svg::MapSpec m = base_map(d, t, id, "Feasibility: success rate per cell over " + t.x.key + " and " + t.y.key);
  const int ny = t.y.bin_count();
  const auto modes = modes_present(d.runs);
  for (const auto& c : t.cells) {
    const CellAgg& a = agg[std::size_t(c.x_bin * ny + c.y_bin)];
    svg::MapCell mc;
    mc.x_bin = c.x_bin;
    mc.y_bin = c.y_bin;
    mc.empty = c.runs == 0;
    mc.few = c.runs > 0 && c.runs < std::uint64_t(min_runs);
    mc.fill = svg::viridis(c.success_rate);
    if (!mc.empty) mc.text = pct0(c.success_rate) + "\n" + std::to_string(c.successes) + "/" + std::to_string(c.runs);
    mc.tooltip = cell_where(t, c) + "\n" +
                 (c.runs ? "success " + std::to_string(c.successes) + " of " + std::to_string(c.runs) + " runs = " +
                               pct(c.success_rate) + "\n95 % Wilson interval [" + pct(c.ci95.lo) + ", " +
                               pct(c.ci95.hi) + "]\nfailures: " + failures_text(a, modes) +
                               (mc.few ? "\nfewer than " + std::to_string(min_runs) + " runs" : "")
                         : std::string("no runs"));
    mc.data = {{"x", c.x_label},
               {"y", c.y_label},
               {"x-bin", std::to_string(c.x_bin)},
               {"y-bin", std::to_string(c.y_bin)},
               {"n", std::to_string(c.runs)},
               {"k", std::to_string(c.successes)},
               {"rate", c.runs ? format_double(c.success_rate) : ""},
               {"ci-lo", format_double(c.ci95.lo)},
               {"ci-hi", format_double(c.ci95.hi)},
               {"few", mc.few ? "1" : "0"},
               {"fill", svg::hex(mc.fill)}};
    if (links && c.runs) mc.href = "#views-cell-" + std::to_string(c.x_bin) + "-" + std::to_string(c.y_bin);
    m.cells.push_back(std::move(mc));
  }
  m.contour = contour_50(t);
  m.contour_title = "50 % success contour (marching squares over cell centres)";
  m.legend = rate_legend();
  return svg::render_map(m);
}

/// Short name of a mode for cell text.
std::string short_mode(const std::string& m) { return m.size() > 6 ? m.substr(0, 5) + "." : m; }

std::string dominant_mode_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg,
                              int min_runs) {
  svg::MapSpec m = base_map(d, t, "failure-mode-map", "Dominant failure mode per cell");
  const auto modes = modes_present(d.runs);
  const svg::Rgb none{0xe8, 0xe8, 0xe8};
  const int ny = t.y.bin_count();
  for (const auto& c : t.cells) {
    const CellAgg& a = agg[std::size_t(c.x_bin * ny + c.y_bin)];
    svg::MapCell mc = cell_frame(c, a.runs, min_runs);
    std::string dom;
    std::uint64_t best = 0;
    for (const auto& mode : modes) {  // ties: the first in the listed order
      auto it = a.failures.find(mode);
      if (it != a.failures.end() && it->second > best) {
        best = it->second;
        dom = mode;
      }
    }
    mc.fill = dom.empty() ? none : svg::outcome_colour(dom);
    const std::uint64_t failed = a.runs - a.successes;
    if (!mc.empty) mc.text = dom.empty() ? "none" : short_mode(dom) + "\n" + std::to_string(best) + "/" + std::to_string(failed);
    mc.tooltip = cell_where(t, c) + "\n" +
                 (a.runs ? std::to_string(failed) + " of " + std::to_string(a.runs) + " runs failed" +
                               (dom.empty() ? "" : "; dominant: " + dom + " (" + std::to_string(best) + ")") +
                               "\nfailures: " + failures_text(a, modes)
                         : std::string("no runs"));
    mc.data = {{"x", c.x_label}, {"y", c.y_label}, {"n", std::to_string(a.runs)}, {"mode", dom}};
    m.cells.push_back(std::move(mc));
  }
  m.legend.continuous = false;
  m.legend.title = "dominant failure";
  for (const auto& mode : modes) m.legend.categories.push_back({mode, svg::outcome_colour(mode)});
  m.legend.categories.push_back({"no failure", none});
  return svg::render_map(m);
}

std::string breakdown_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg,
                          int min_runs) {
  svg::MapSpec m = base_map(d, t, "failure-breakdown-map", "Outcome breakdown per cell (stacked, left to right)");
  const auto modes = modes_present(d.runs);
  const int ny = t.y.bin_count();
  for (const auto& c : t.cells) {
    const CellAgg& a = agg[std::size_t(c.x_bin * ny + c.y_bin)];
    svg::MapCell mc = cell_frame(c, a.runs, min_runs);
    mc.fill = svg::outcome_colour("success");
    std::string counts = "success " + std::to_string(a.successes);
    if (a.runs) {
      mc.stack.push_back({double(a.successes) / double(a.runs), svg::outcome_colour("success")});
      for (const auto& mode : modes) {
        auto it = a.failures.find(mode);
        if (it == a.failures.end()) continue;
        mc.stack.push_back({double(it->second) / double(a.runs), svg::outcome_colour(mode)});
        counts += ", " + mode + " " + std::to_string(it->second);
      }
    }
    mc.tooltip = cell_where(t, c) + "\n" + (a.runs ? counts + " (of " + std::to_string(a.runs) + ")" : "no runs");
    mc.data = {{"x", c.x_label}, {"y", c.y_label}, {"n", std::to_string(a.runs)}};
    m.cells.push_back(std::move(mc));
  }
  m.legend.continuous = false;
  m.legend.title = "outcome";
  m.legend.categories.push_back({"success", svg::outcome_colour("success")});
  for (const auto& mode : modes) m.legend.categories.push_back({mode, svg::outcome_colour(mode)});
  return svg::render_map(m);
}

/// First-failure stages in chronological order (earliest failure time first).
std::vector<std::string> stage_order(const std::vector<ReportRun>& runs) {
  std::map<std::string, double> first;
  for (const auto& r : runs) {
    if (r.success) continue;
    const std::string s = r.failure_stage.empty() ? "(none)" : r.failure_stage;
    const double t = std::isfinite(r.failure_time_s) ? r.failure_time_s : std::numeric_limits<double>::infinity();
    auto it = first.find(s);
    if (it == first.end() || t < it->second) first[s] = t;
  }
  std::vector<std::pair<double, std::string>> v;
  for (const auto& [s, t] : first) v.push_back({t, s});
  std::sort(v.begin(), v.end());
  std::vector<std::string> out;
  for (const auto& p : v) out.push_back(p.second);
  return out;
}

std::string stage_chart(const SweepData& d) {
  svg::StackedChart ch;
  ch.id = "failure-stage-chart";
  ch.title = "Stage of the first failure, by failure mode";
  ch.x_title = "failed runs (count)";
  const auto modes = modes_present(d.runs);
  for (const auto& stage : stage_order(d.runs)) {
    svg::StackedRow row;
    row.label = stage;
    for (const auto& mode : modes) {
      std::int64_t n = 0;
      for (const auto& r : d.runs)
        if (!r.success && r.outcome == mode && (r.failure_stage.empty() ? "(none)" : r.failure_stage) == stage) ++n;
      row.segments.push_back({mode, n});
    }
    ch.rows.push_back(std::move(row));
  }
  for (const auto& mode : modes) ch.categories.push_back({mode, svg::outcome_colour(mode)});
  return svg::render_stacked_chart(ch);
}

std::string stage_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg, int min_runs) {
  svg::MapSpec m = base_map(d, t, "failure-stage-map", "Most frequent first-failure stage per cell");
  const auto order = stage_order(d.runs);
  const svg::Rgb none{0xe8, 0xe8, 0xe8};
  auto colour_of = [&](const std::string& s) {
    for (std::size_t i = 0; i < order.size(); ++i)
      if (order[i] == s) return svg::viridis(order.size() == 1 ? 0.5 : double(i) / double(order.size() - 1));
    return none;
  };
  const int ny = t.y.bin_count();
  for (const auto& c : t.cells) {
    const CellAgg& a = agg[std::size_t(c.x_bin * ny + c.y_bin)];
    svg::MapCell mc = cell_frame(c, a.runs, min_runs);
    std::string best;
    std::uint64_t bn = 0;
    for (const auto& s : order) {
      auto it = a.stages.find(s);
      if (it != a.stages.end() && it->second > bn) {
        bn = it->second;
        best = s;
      }
    }
    mc.fill = best.empty() ? none : colour_of(best);
    if (!mc.empty) mc.text = best.empty() ? "none" : best;
    std::string all;
    for (const auto& s : order) {
      auto it = a.stages.find(s);
      if (it != a.stages.end()) all += (all.empty() ? "" : ", ") + s + " " + std::to_string(it->second);
    }
    mc.tooltip = cell_where(t, c) + "\n" + (a.runs ? "first failures: " + (all.empty() ? "none" : all) : "no runs");
    mc.data = {{"x", c.x_label}, {"y", c.y_label}, {"stage", best}};
    m.cells.push_back(std::move(mc));
  }
  m.legend.continuous = false;
  m.legend.title = "stage (early → late)";
  for (const auto& s : order) m.legend.categories.push_back({s, colour_of(s)});
  m.legend.categories.push_back({"no failure", none});
  return svg::render_map(m);
}

/// A cost map: the maximum over the successful runs of each cell.
std::string cost_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg, int min_runs,
                     const std::string& id, const std::string& title, const std::string& legend_title,
                     const Stat CellAgg::*stat, int torque_class, double floor_hi, const std::string& unit_text) {
  svg::MapSpec m = base_map(d, t, id, title);
  const int ny = t.y.bin_count();
  auto get = [&](const CellAgg& a) -> const Stat& { return torque_class >= 0 ? a.torque[torque_class] : a.*stat; };
  double hi = floor_hi;
  for (const auto& a : agg)
    if (get(a).n) hi = std::max(hi, get(a).max);
  if (!(hi > 0)) hi = 1;
  for (const auto& c : t.cells) {
    const CellAgg& a = agg[std::size_t(c.x_bin * ny + c.y_bin)];
    const Stat& s = get(a);
    svg::MapCell mc;
    mc.x_bin = c.x_bin;
    mc.y_bin = c.y_bin;
    mc.empty = s.n == 0;
    mc.few = !mc.empty && a.runs < std::uint64_t(min_runs);
    mc.fill = svg::viridis(mc.empty ? 0 : s.max / hi);
    if (!mc.empty) mc.text = fmt("%.3g", s.max);
    mc.tooltip = cell_where(t, c) + "\n" +
                 (mc.empty ? std::string(a.runs ? "no successful run" : "no runs")
                           : "max " + g4(s.max) + unit_text + ", mean " + g4(s.mean()) + unit_text + ", min " +
                                 g4(s.min) + unit_text + " over " + std::to_string(s.n) + " successful run" +
                                 (s.n == 1 ? "" : "s"));
    mc.data = {{"x", c.x_label}, {"y", c.y_label}, {"max", mc.empty ? "" : format_double(s.max)},
               {"n-success", std::to_string(s.n)}};
    m.cells.push_back(std::move(mc));
  }
  m.legend.title = legend_title;
  m.legend.lo = 0;
  m.legend.hi = hi;
  m.legend.scale = &svg::viridis;
  if (floor_hi == 1) m.legend.marks = {1.0};
  m.target_width_px = 300;
  m.target_height_px = 230;
  return svg::render_map(m);
}

std::string one_parameter_chart(const SweepData& d, const std::string& key) {
  const AxisBinning b = binning_for(d.spec, key);
  const std::size_t ix = varied_index(d, b.key);
  std::vector<std::uint64_t> n(std::size_t(b.bin_count()), 0), k(std::size_t(b.bin_count()), 0);
  for (const auto& r : d.runs) {
    const int bin = b.bin_of(r.params[ix]);
    if (bin < 0) continue;
    ++n[std::size_t(bin)];
    if (r.success) ++k[std::size_t(bin)];
  }
  svg::IntervalChart ch;
  ch.id = "one-param-" + runner::param_column(b.key).substr(2);
  ch.title = "Success rate against " + b.key + " with 95 % Wilson intervals";
  ch.x_title = axis_title(b.key, unit_of(d, b.key));
  ch.y_title = "success rate";
  // A log axis (scale = "log" in the sweep file, stored in sweep_params.scale) is drawn to
  // scale: grid values at their values, sampled bins at their geometric centres.
  if (scale_of(d, b.key) == runner::AxisScale::Log) {
    svg::NumericAxis ax{std::numeric_limits<double>::infinity(), 0, true};
    for (int i = 0; i < b.bin_count(); ++i) {
      const double lo = b.exact ? b.bin_center(i) : b.bin_lo(i), hi = b.exact ? b.bin_center(i) : b.bin_hi(i);
      ax.lo = std::min(ax.lo, lo);
      ax.hi = std::max(ax.hi, hi);
    }
    if (ax.lo > 0 && std::isfinite(ax.hi)) {
      if (!(ax.hi > ax.lo)) {  // a single value
        ax.lo /= 2;
        ax.hi *= 2;
      }
      ch.numeric = ax;
      ch.x_title += " (log scale)";
    }
  } else if (b.exact && grid_spacing(b, runner::AxisScale::Linear) == Spacing::Uneven) {
    // Unequally spaced grid values: at their values (equal spacing would misstate the trend).
    svg::NumericAxis ax{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), false};
    for (int i = 0; i < b.bin_count(); ++i) {
      ax.lo = std::min(ax.lo, b.bin_center(i));
      ax.hi = std::max(ax.hi, b.bin_center(i));
    }
    if (ax.hi > ax.lo) ch.numeric = ax;
  }
  for (int i = 0; i < b.bin_count(); ++i) {
    svg::IntervalPoint p;
    p.label = display_label(b, i);
    p.x = b.bin_center(i);
    const auto ci = wilson_interval(k[std::size_t(i)], n[std::size_t(i)]);
    p.lo = ci.lo;
    p.hi = ci.hi;
    if (n[std::size_t(i)]) p.value = double(k[std::size_t(i)]) / double(n[std::size_t(i)]);
    p.tooltip = b.key + " = " + p.label + "\n" +
                (p.value ? "success " + std::to_string(k[std::size_t(i)]) + " of " + std::to_string(n[std::size_t(i)]) +
                               " = " + pct(*p.value) + "\n95 % Wilson interval [" + pct(ci.lo) + ", " + pct(ci.hi) + "]"
                         : std::string("no runs"));
    p.data = {{"value", b.label(i)}, {"n", std::to_string(n[std::size_t(i)])}, {"k", std::to_string(k[std::size_t(i)])}};
    ch.points.push_back(std::move(p));
  }
  return svg::render_interval_chart(ch);
}

/// Runs as points over the map's axes, for sweeps that sample a continuous range.
/// Grid axes with numeric values are placed by value.  Empty when an axis is not numeric.
std::string scatter_of_runs(const SweepData& d, const FeasibilityTable& t) {
  auto axis = [&](const AxisBinning& b, svg::ScatterAxis* a) {
    a->title = axis_title(b.key, unit_of(d, b.key));
    if (!b.exact) {
      a->lo = b.lo;
      a->hi = b.hi;
      a->log = b.scale == runner::AxisScale::Log;
      return true;
    }
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& v : b.values) {
      const double x = as_real(v);
      if (!std::isfinite(x)) return false;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (scale_of(d, b.key) == runner::AxisScale::Log && lo > 0) {
      const double f = hi > lo ? std::pow(hi / lo, 0.05) : 2.0;
      a->log = true;
      a->lo = lo / f;
      a->hi = hi * f;
      return true;
    }
    const double pad = hi > lo ? 0.05 * (hi - lo) : 0.5;
    a->lo = lo - pad;
    a->hi = hi + pad;
    return true;
  };
  svg::ScatterChart ch;
  ch.id = "runs-scatter";
  ch.title = "Every run at its sampled parameters, by outcome";
  if (!axis(t.x, &ch.x) || !axis(t.y, &ch.y)) return "";
  const std::size_t ix = varied_index(d, t.x.key), iy = varied_index(d, t.y.key);
  for (const auto& r : d.runs) {
    const double x = as_real(r.params[ix]), y = as_real(r.params[iy]);
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    ch.points.push_back({x, y, r.outcome,
                         t.x.key + " = " + g4(x) + ", " + t.y.key + " = " + g4(y) + "\n" + r.outcome +
                             (r.success ? "" : " in " + (r.failure_stage.empty() ? std::string("?") : r.failure_stage)) +
                             "\nrun " + r.key.substr(0, 12)});
  }
  if (count_success(d.runs)) ch.outcomes.push_back("success");
  for (const auto& m : modes_present(d.runs)) ch.outcomes.push_back(m);
  return svg::render_scatter(ch);
}

// ------------------------------------------------------------------ static bound and views

std::string friction_text(double mu) {
  if (std::isinf(mu)) return "∞";
  if (std::isnan(mu)) return "–";
  return fmt("%.4g", mu);
}

/// The run's value of the first varied friction key (NaN when none is varied).
std::pair<std::string, double> run_friction(const SweepData& d, const ReportRun& r) {
  for (std::size_t i = 0; i < d.varied.size(); ++i)
    if (is_friction_key(d.varied[i])) return {d.varied[i], as_real(r.params[i])};
  return {"", std::numeric_limits<double>::quiet_NaN()};
}

const ReportRun* run_by_key(const SweepData& d, const std::string& key) {
  for (const auto& r : d.runs)
    if (r.key == key) return &r;
  return nullptr;
}

std::string outcome_of(const ReportRun& r) {
  if (r.success) return "success";
  return r.outcome + (r.failure_stage.empty() ? "" : " in " + r.failure_stage) +
         (std::isfinite(r.failure_time_s) ? " at " + fmt("%.2f", r.failure_time_s) + " s" : "");
}

/// The per-stage chart of μ* of one run (table stage_statics) and its table.
std::string stage_statics_section(const ReportInput& in, const ViewLinks& links) {
  const SweepData& d = in.data;
  std::ostringstream o;
  o << "<h2 id=\"statics\">The static bound per stage</h2>\n";
  if (!d.has_statics) {
    o << "<p class=\"note\">This database predates the statics (no column <code>static_min_friction</code>).</p>\n";
    return o.str();
  }
  const ReportRun* r = run_by_key(d, in.stage_statics_key);
  if (!r || in.stage_statics.empty()) {
    o << "<p class=\"note\" id=\"no-stage-statics\">No run of this sweep has per-stage statics (table "
         "<code>stage_statics</code>).</p>\n";
    return o.str();
  }
  const bool boundary = links.boundary >= 0 && d.runs[std::size_t(links.boundary)].key == r->key;
  svg::BarChart ch;
  ch.id = "stage-statics-chart";
  ch.title = "Static bound μ* per stage of run " + r->key.substr(0, 12) + " — " + kLowerBoundText;
  ch.x_title = "stage (programme order)";
  ch.y_title = "μ* [–]";
  for (const auto& row : in.stage_statics) {
    svg::Bar b;
    b.label = row.stage;
    b.missing = std::isnan(row.min_friction);
    if (std::isfinite(row.min_friction)) b.value = row.min_friction;
    b.tooltip = "stage " + std::to_string(row.stage_index) + ": " + row.stage + "\nμ* = " +
                (b.missing ? std::string("– (no sample)") : friction_text(row.min_friction)) +
                (std::isfinite(row.time_s) ? " at " + fmt("%.2f", row.time_s) + " s" : "") +
                "\nbinding: " + (row.binding.empty() ? std::string("–") : row.binding) + "\n" + kLowerBoundText;
    b.data = {{"stage-index", std::to_string(row.stage_index)},
              {"stage", row.stage},
              {"min-friction", b.missing ? std::string() : std::isinf(row.min_friction) ? "inf" : format_double(row.min_friction)},
              {"binding", row.binding}};
    ch.bars.push_back(std::move(b));
  }
  const auto [fkey, kf] = run_friction(d, *r);
  if (std::isfinite(kf)) ch.ref_lines.push_back({kf, "this run: " + fkey + " = " + g4(kf)});
  o << "<figure id=\"stage-statics\" data-key=\"" << esc(r->key) << "\">" << svg::render_bar_chart(ch)
    << "<figcaption>Static bound μ* of each stage of run <code>"
    << esc(r->key.substr(0, 16)) << "</code> (" << esc(outcome_of(*r)) << "; "
    << (boundary ? "the run " + esc(links.boundary_why) : std::string("the first run with per-stage statics"))
    << "): the least friction at which the stage's stances can stand still, the largest over its samples, "
       "from table <code>stage_statics</code>. It is a <strong>lower bound</strong> on the friction the robot "
       "needs: the LP picks the best force distribution; the servo does not get to choose one. "
    << (r->static_reason.empty() ? "" : "The run's bound: " + esc(r->static_reason) + ". ")
    << "Hover a bar for its binding constraint, or read the table.</figcaption></figure>\n";
  o << "<details><summary>Per-stage table (" << in.stage_statics.size()
    << " stages)</summary>\n<table class=\"facts\" id=\"stage-statics-table\"><tr><th>#</th><th>stage</th>"
       "<th>μ*</th><th>at [s]</th><th>binding</th></tr>\n";
  for (const auto& row : in.stage_statics)
    o << "<tr><td class=\"num\">" << row.stage_index << "</td><td>" << esc(row.stage) << "</td><td class=\"num\">"
      << friction_text(row.min_friction) << "</td><td class=\"num\">"
      << (std::isfinite(row.time_s) ? fmt("%.2f", row.time_s) : std::string("–")) << "</td><td>" << esc(row.binding)
      << "</td></tr>\n";
  o << "</table></details>\n";
  return o.str();
}

/// A link to a run's pre-rendered view, or the command that writes it.
std::string view_ref(const ReportInput& in, const ReportRun& r) {
  std::ostringstream o;
  auto it = in.views.find(r.key);
  const RenderedView* v = it == in.views.end() ? nullptr : &it->second;
  o << "<code>" << esc(r.key.substr(0, 12)) << "</code> " << esc(outcome_of(r)) << " ";
  if (v && !v->file.empty()) {
    o << "<a class=\"view-link\" href=\"" << esc(v->file) << "\" data-key=\"" << esc(r.key) << "\">3-D view</a>";
    if (!v->reproduces)
      o << " <span class=\"warn\" title=\"" << esc(v->note) << "\">does NOT reproduce the stored run</span>";
  } else {
    if (v) o << "<span class=\"warn\">" << esc(v->note) << "</span> ";
    o << "<code class=\"view-command\" data-key=\"" << esc(r.key) << "\">"
      << esc(replay_view_command(in.data.db_path, r.key, in.views_dir + "/" + r.key + ".html")) << "</code>";
  }
  return o.str();
}

std::string views_section(const ReportInput& in, const ViewLinks& links) {
  const SweepData& d = in.data;
  std::ostringstream o;
  int written = 0;
  for (const auto& [key, v] : in.views) written += v.file.empty() ? 0 : 1;
  o << "<h2 id=\"views\">Runs to look at: 3-D views</h2>\n<p class=\"note\" id=\"views-note\" data-limit=\""
    << links.limit << "\" data-linked=\"" << links.linked << "\" data-written=\"" << written
    << "\">Each cell links its earliest failure and its first success; the run nearest the 50 % boundary comes first. "
       "Up to "
    << links.limit << " views are pre-rendered into <code>views/</code> beside this page (<code>hexclimb report "
    << "--views N</code>, default " << kDefaultViews << "; copy the report folder with them): " << written << " of the "
    << links.linked << " linked runs here, re-simulated as <code>hexclimb replay --view</code> does (a run whose "
       "re-simulation differs from the stored one is marked, and its page says so). For any other run, the "
       "command shown writes its view (<code>hexclimb replay --db DB --run KEY --view FILE.html</code>).</p>\n";
  if (links.boundary >= 0) {
    const ReportRun& r = d.runs[std::size_t(links.boundary)];
    o << "<p id=\"boundary-run\" data-key=\"" << esc(r.key) << "\">Nearest the boundary (" << esc(links.boundary_why)
      << "): " << view_ref(in, r) << "</p>\n";
  }
  o << "<table class=\"facts\" id=\"views-table\"><tr><th>cell</th><th>success</th><th>earliest failure</th>"
       "<th>a success</th></tr>\n";
  for (std::size_t c = 0; c < links.cells.size(); ++c) {
    const auto& cell = links.cells[c];
    if (!cell.runs) continue;
    o << "<tr id=\"" << views_row_id(cell, c) << "\"" << (cell.failure >= 0 ? " data-failure=\"" + esc(d.runs[std::size_t(cell.failure)].key) + "\"" : "")
      << (cell.success >= 0 ? " data-success=\"" + esc(d.runs[std::size_t(cell.success)].key) + "\"" : "") << "><td>"
      << esc(cell.where) << "</td><td class=\"num\">" << cell.successes << "/" << cell.runs << "</td><td>"
      << (cell.failure >= 0 ? view_ref(in, d.runs[std::size_t(cell.failure)]) : std::string("–")) << "</td><td>"
      << (cell.success >= 0 ? view_ref(in, d.runs[std::size_t(cell.success)]) : std::string("–")) << "</td></tr>\n";
  }
  o << "</table>\n";
  return o.str();
}

// ------------------------------------------------------------------ page

const char* kCss = R"CSS(
*{box-sizing:border-box}
body{margin:0;font:14px/1.45 "DejaVu Sans","Liberation Sans",Arial,Helvetica,sans-serif;color:#111;background:#fff}
header.top{height:44px;padding:0 16px;overflow:hidden;white-space:nowrap;display:flex;align-items:center;gap:18px;
  background:#f3f3f3;border-bottom:1px solid #bbb}
header.top h1{font-size:17px;margin:0}
header.top .facts{color:#333;font-size:13px}
#map-block{margin:0;padding:8px 16px 0 16px}
#map-block svg{display:block}
main{padding:0 16px 32px 16px;max-width:1200px}
h2{font-size:18px;margin:28px 0 8px 0;border-bottom:1px solid #ccc;padding-bottom:2px}
h3{font-size:15px;margin:18px 0 6px 0}
p.caption,p.note{margin:4px 0 10px 0;max-width:900px;color:#222}
.row{display:flex;flex-wrap:wrap;gap:18px;align-items:flex-start}
figure{margin:0}
figcaption{font-size:13px;margin:2px 0 0 0}
svg text{font-family:"DejaVu Sans","Liberation Sans",Arial,Helvetica,sans-serif}
svg .tick{font-size:11px;fill:#222}
svg .axis-title{font-size:13px;fill:#000}
svg .legend-title{font-size:12px;font-weight:bold;fill:#000}
svg .cell-text{font-size:10px;fill:#000}
svg .cell-text.on-dark{fill:#fff}
svg rect.cell:hover{stroke:#000;stroke-width:2}
table.facts{border-collapse:collapse;font-size:13px}
table.facts td,table.facts th{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}
table.facts th{background:#f3f3f3}
table.facts td.num{text-align:right;font-variant-numeric:tabular-nums}
pre{background:#f6f6f6;border:1px solid #ddd;padding:8px;overflow:auto;font-size:12px;max-width:1000px}
code{font-size:12px}
.warn{color:#7a3d00}
@media print{header.top{background:none} svg rect.cell:hover{stroke:none}}
)CSS";

std::string page_head(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
         "<meta name=\"generator\" content=\"hexclimb report\">\n<title>" +
         esc(title) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n";
}

std::string kv_row(const std::string& k, const std::string& v_html) {
  return "<tr><th>" + esc(k) + "</th><td>" + v_html + "</td></tr>\n";
}

/// The varied parameters: how each was varied, its unit, scale and allowed range.
std::string varied_table(const SweepData& d, const std::string& id_prefix) {
  std::ostringstream o;
  o << "<h3>Varied parameters</h3>\n<table class=\"facts\" id=\"" << id_prefix
    << "varied-params\"><tr><th>key</th><th>varied as</th><th>scale</th><th>unit</th><th>allowed range</th>"
       "<th>meaning</th></tr>\n";
  for (const auto& key : d.varied) {
    std::string how, range = "–", doc;
    for (const auto& a : d.spec.grid)
      if (a.key == key) how = std::to_string(a.values.size()) + " grid values" + (a.expanded ? " (start/stop/count)" : "");
    for (const auto& r : d.spec.ranges)
      if (r.key == key)
        how = runner::to_string(d.spec.sampler) + " over [" + g4(r.lo) + ", " + g4(r.hi) + "), " +
              std::to_string(r.bins) + " bins";
    for (const auto& p : d.params)
      if (p.key == key) {
        if (p.lo || p.hi) range = "[" + (p.lo ? g4(*p.lo) : std::string("−∞")) + ", " + (p.hi ? g4(*p.hi) : std::string("∞")) + "]";
        doc = p.doc;
      }
    const std::string unit = unit_of(d, key);
    o << "<tr data-key=\"" << esc(key) << "\" data-scale=\"" << runner::to_string(scale_of(d, key)) << "\" data-unit=\""
      << esc(unit) << "\"><td><code>" << esc(key) << "</code></td><td>" << esc(how) << "</td><td>"
      << runner::to_string(scale_of(d, key)) << "</td><td>" << esc(unit.empty() ? "?" : unit == "-" ? "–" : unit)
      << "</td><td>" << esc(range) << "</td><td>" << esc(doc) << "</td></tr>\n";
  }
  o << "</table>\n";
  return o.str();
}

std::string sweep_facts_table(const SweepData& d, const std::string& id_prefix = "") {
  const auto& s = d.sweep;
  const std::uint64_t n = d.runs.size(), k = count_success(d.runs);
  const auto ci = wilson_interval(k, n);
  double wall_sum = 0;
  for (const auto& r : d.runs) wall_sum += std::isfinite(r.wall_time_s) ? r.wall_time_s : 0;
  const double elapsed = parse_utc(s.finished_at) - parse_utc(s.created_at);
  std::map<std::string, std::uint64_t> fails;
  for (const auto& r : d.runs)
    if (!r.success) ++fails[r.outcome];
  std::string fail_text;
  for (const auto& m : modes_present(d.runs))
    fail_text += (fail_text.empty() ? "" : ", ") + m + " " + std::to_string(fails[m]);
  std::string varied;
  for (const auto& key : d.varied) varied += (varied.empty() ? "" : ", ") + axis_title(key, unit_of(d, key));
  std::ostringstream o;
  o << "<table class=\"facts\">\n";
  o << kv_row("sweep", esc(s.name) + " (id " + std::to_string(s.id) + ")" +
                           (s.finished_at.empty() ? " <span class=\"warn\">— not finished (running or interrupted)</span>" : ""));
  o << kv_row("database", "<code>" + esc(d.db_path) + "</code>");
  o << kv_row("scenario", "<code>" + esc(s.scenario) + "</code> (sha1 " + esc(s.scenario_hash.substr(0, 12)) + ")");
  o << kv_row("varied", esc(varied));
  o << kv_row("runs", "<span id=\"" + id_prefix + "summary-runs\">" + std::to_string(n) + "</span> counted of " +
                          std::to_string(s.total_runs) + " planned (stored: " + std::to_string(d.stored_done) +
                          " done, " + std::to_string(d.stored_error) + " error, " + std::to_string(d.stored_aborted) +
                          " aborted; aborted runs never count)");
  o << kv_row("success rate", "<span id=\"" + id_prefix + "summary-rate\" data-k=\"" + std::to_string(k) + "\" data-n=\"" +
                                  std::to_string(n) + "\">" + std::to_string(k) + " / " + std::to_string(n) + " = " +
                                  (n ? pct(double(k) / double(n)) : std::string("–")) + "</span>, 95 % Wilson interval [" +
                                  pct(ci.lo) + ", " + pct(ci.hi) + "]");
  o << kv_row("failures", esc(fail_text.empty() ? "none" : fail_text));
  o << kv_row("wall time", duration_text(wall_sum) + " summed over runs; " + duration_text(elapsed) +
                               " from creation to finish, " + std::to_string(s.threads) + " thread" +
                               (s.threads == 1 ? "" : "s"));
  o << kv_row("created / finished", esc(s.created_at) + " / " + esc(s.finished_at.empty() ? "–" : s.finished_at));
  o << kv_row("git commit", "<code>" + esc(s.git_commit) + "</code>" +
                                (s.git_dirty ? " <span class=\"warn\">(dirty working tree)</span>" : ""));
  o << kv_row("code version", "<code>" + esc(s.code_version) + "</code>");
  o << kv_row("hexclimb version", esc(s.hexclimb_version));
  o << kv_row("compiler / flags", esc(s.compiler) + " / <code>" + esc(s.flags) + "</code>");
  o << kv_row("host", esc(s.host));
  o << kv_row("sweep seed / replicates", std::to_string(d.spec.seed) + " / " + std::to_string(d.spec.replicates));
  o << kv_row("sampler", esc(runner::to_string(d.spec.sampler)) +
                             (d.spec.sampler == runner::SamplerKind::None ? "" : ", " + std::to_string(d.spec.sample_count) + " samples"));
  o << "</table>\n";
  o << varied_table(d, id_prefix);
  return o.str();
}

std::string reproduce_section(const SweepData& d) {
  const auto& s = d.sweep;
  std::ostringstream o;
  o << "<h2 id=\"reproduce\">Reproduce</h2>\n";
  o << "<p class=\"note\">Check out commit <code>" << esc(s.git_commit) << "</code>, build, then:</p>\n<pre>"
    << esc("hexclimb sweep " + s.sweep_path + " --db " + d.db_path + " -j " + std::to_string(s.threads) + "\n" +
           "hexclimb verify --db " + d.db_path + " --sweep " + std::to_string(s.id) + " --sample 20\n" +
           "hexclimb report --db " + d.db_path + " --sweep " + s.name)
    << "</pre>\n";
  o << "<h3>Sweep file <code>" << esc(s.sweep_path) << "</code> (sha1 " << esc(s.sweep_hash.substr(0, 12))
    << ")</h3>\n<pre id=\"sweep-file\">" << esc(s.sweep_text) << "</pre>\n";
  if (!d.executions.empty()) {
    o << "<h3>Executions</h3>\n<table class=\"facts\" id=\"executions\"><tr><th>started</th><th>finished</th><th>host</th>"
         "<th>threads</th><th>shard</th><th>max runs</th><th>completed</th><th>outcome</th><th>command</th></tr>\n";
    for (const auto& e : d.executions) {
      o << "<tr>";
      for (std::size_t i = 0; i < e.size(); ++i)
        o << "<td" << (i == 3 || i == 5 || i == 6 ? " class=\"num\"" : "") << ">" << (i == 8 ? "<code>" : "")
          << esc(e[i]) << (i == 8 ? "</code>" : "") << "</td>";
      o << "</tr>\n";
    }
    o << "</table>\n";
  }
  return o.str();
}

std::string method_notes(const SweepData& d, const std::optional<FeasibilityTable>& t, int min_runs) {
  std::ostringstream o;
  o << "<h2 id=\"notes\">How to read this page</h2>\n<ul>\n";
  o << "<li>Counted runs: status <code>done</code> (a physics outcome) or <code>error</code> (the run threw; "
       "counted as a failure with mode <em>error</em>). Runs stopped by the wall-clock guard (<code>aborted</code>) "
       "are never counted.</li>\n";
  o << "<li>Cells: the binning of <code>hexclimb query --feasibility</code> (analysis/feasibility.hpp): one cell per grid "
       "value; a sampled range (random, LHS, Sobol) is cut into its declared number of equal-width bins (equal in "
       "log for <code>scale = \"log\"</code>), labelled [lo, hi), the last one [lo, hi] (it holds the "
       "range's upper end).</li>\n";
  o << "<li>Intervals: 95 % Wilson score intervals. Hatched cells hold fewer than " << min_runs
    << " runs (<code>--min-runs</code>); a crossed white cell holds none.</li>\n";
  o << "<li>The dashed black line is the 50 % contour of the success rate, drawn by marching squares between cell "
       "centres (cells without runs are left out).</li>\n";
  o << "<li>Static bound (maps with friction on an axis): each run's programme bound μ* (<code>runs.static_min_friction"
       "</code>, SPEC §9: the least friction at which every stance of the programme can stand still, with the "
       "drives' torque limits), the largest among the runs of each column (row) of the map — per grid value, or per "
       "bin of a sampled range — placed on the friction axis as the contour is (between the centres of neighbouring "
       "grid values; to scale within the bins of a sampled range). A filled triangle at the edge: no friction is "
       "enough; a hollow one: the bound lies beyond the axis. It is a lower bound: the LP picks the best force "
       "distribution, the servo does not.</li>\n";
  o << "<li>Colours: viridis (sampled at 9 fixed stops) for quantities — monotonic in lightness, so it prints in "
       "grey, and readable with colour-vision deficiencies; the Okabe–Ito palette for outcomes, with the mode "
       "written in the cell. Hover a cell for its exact numbers.</li>\n";
  o << "<li>Costs are the maximum over the <em>successful</em> runs of a cell (what a feasible run needed); the "
       "tooltip also gives mean and minimum. Torque: peak |M| / T<sub>n</sub> per joint class over the six legs "
       "(table <code>torque_peaks</code>, joint = 3(leg−1)+k).</li>\n";
  o << "<li>Units: " << esc(d.units_source) << ".</li>\n";
  o << "<li>Axes: the maps draw one column (row) per grid value or bin, equally spaced, also for a log axis; the "
       "one-parameter views of log axes (<code>scale = \"log\"</code>) use a log x axis, and those of unequally "
       "spaced grid values a linear one, to scale.</li>\n";
  if (t && (!t->x.exact || !t->y.exact))
    o << "<li>This sweep samples a continuous range: its runs are binned as listed above.</li>\n";
  o << "</ul>\n";
  return o.str();
}

}  // namespace

// ------------------------------------------------------------------ public

std::string known_unit(const std::string& key) {
  // Keys of the parameter set (core/sim/params.hpp) whose unit the report needs when
  // it cannot load the scenario; `hexclimb params SCENARIO.toml` lists the full set.
  static const std::vector<std::pair<std::string, std::string>> exact{
      {"contact.friction", "-"},      {"contact.stiffness", "N/m"},  {"contact.damping", "N*s/m^2"},
      {"walk.distance", "m"},         {"walk.step_length", "m"},     {"walk.step_height", "m"},
      {"walk.stage_time", "s"},       {"walk.body_height", "m"},     {"walk.foot_span", "m"},
      {"walk.settle_time", "s"},      {"walk.hold_time", "s"},       {"sim.dt_s", "s"},
      {"perturb.noise.rate_rads", "rad/s"}, {"perturb.drive.factor", "-"}, {"perturb.drive.joint", "-"}};
  for (const auto& [k, u] : exact)
    if (k == key) return u;
  auto ends = [&](const std::string& suf) {
    return key.size() >= suf.size() && key.compare(key.size() - suf.size(), suf.size(), suf) == 0;
  };
  if (key.find("friction") != std::string::npos || key.find("ratio") != std::string::npos) return "-";
  if (ends(".kp")) return "N*m/rad";
  if (ends(".kd") || ends(".c_e")) return "N*m*s/rad";
  if (ends(".u_max")) return "N*m";
  if (ends("_mass")) return "kg";
  if (ends("_m") || ends("_radius") || ends("height") || ends("width")) return "m";
  if (ends("_s") || ends("_time")) return "s";
  if (ends("_deg")) return "deg";
  if (ends("_rad")) return "rad";
  if (ends("_n")) return "N";
  if (ends("_mps")) return "m/s";
  return "";
}

bool is_friction_key(const std::string& key) { return key.find("friction") != std::string::npos; }

AxisPosition axis_position(const AxisBinning& b, double v) {
  AxisPosition out;
  const bool log = b.scale == runner::AxisScale::Log;
  auto t = [&](double x) { return log ? std::log(x) : x; };
  auto place = [&](double pos, double n) {
    if (pos < -0.5) out.below = true;
    else if (pos > n - 0.5) out.above = true;
    else out.pos = pos;
  };
  if (!b.exact) {
    if (!(b.hi > b.lo) || (log && !(b.lo > 0))) return out;
    if (log && !(v > 0)) {
      out.below = true;
      return out;
    }
    place((t(v) - t(b.lo)) / (t(b.hi) - t(b.lo)) * b.bins - 0.5, b.bins);
    return out;
  }
  std::vector<double> c;  // the values' centres, transformed
  for (const auto& x : b.values) {
    const double r = as_real(x);
    if (!std::isfinite(r) || (log && !(r > 0))) return out;
    c.push_back(t(r));
  }
  if (c.empty()) return out;
  if (c.size() == 1) {  // no spacing to scale by: only the value itself is on the axis
    if (!(log && !(v > 0)) && t(v) == c[0]) out.pos = 0;
    else (v < b.bin_lo(0) ? out.below : out.above) = true;
    return out;
  }
  const double sign = c[1] > c[0] ? 1 : -1;
  for (std::size_t k = 1; k < c.size(); ++k)
    if (!(sign * (c[k] - c[k - 1]) > 0)) return out;  // not strictly monotonic
  if (log && !(v > 0)) {
    (sign > 0 ? out.below : out.above) = true;
    return out;
  }
  const double tv = t(v);
  const std::size_t n = c.size();
  double pos;
  if (sign * (tv - c[0]) <= 0) pos = (tv - c[0]) / (c[1] - c[0]);
  else if (sign * (tv - c[n - 1]) >= 0) pos = double(n - 1) + (tv - c[n - 1]) / (c[n - 1] - c[n - 2]);
  else {
    std::size_t k = 1;
    while (sign * (tv - c[k]) > 0) ++k;
    pos = double(k - 1) + (tv - c[k - 1]) / (c[k] - c[k - 1]);
  }
  place(pos, double(n));
  return out;
}

std::vector<StageStaticsRow> load_stage_statics(runner::Db& db, const std::string& key) {
  std::vector<StageStaticsRow> out;
  if (db.rows("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'stage_statics'").empty()) return out;
  for (const auto& row : db.rows("SELECT stage_index, stage, min_friction, time_s, binding FROM stage_statics "
                                 "WHERE key = ?1 ORDER BY stage_index",
                                 {key})) {
    StageStaticsRow r;
    r.stage_index = int(as_real(row[0], -1));
    r.stage = as_text(row[1]);
    r.time_s = as_real(row[3]);
    r.binding = as_text(row[4]);
    // NULL: no friction is enough where the stage has a sample (a time), else no sample.
    r.min_friction = std::holds_alternative<std::monostate>(row[2])
                         ? (std::isfinite(r.time_s) ? std::numeric_limits<double>::infinity()
                                                    : std::numeric_limits<double>::quiet_NaN())
                         : as_real(row[2]);
    out.push_back(std::move(r));
  }
  return out;
}

namespace {
/// A run's place on the map in the contour's cell-centre coordinates (grid axes: its bin).
std::optional<std::pair<double, double>> run_position(const SweepData& d, const FeasibilityTable& t, const ReportRun& r) {
  auto one = [&](const AxisBinning& b, const SqlValue& v) -> std::optional<double> {
    const int bin = b.bin_of(v);
    if (bin < 0) return std::nullopt;
    if (b.exact) return double(bin);
    const AxisPosition p = axis_position(b, as_real(v));
    return p.pos ? *p.pos : double(bin);
  };
  const auto x = one(t.x, r.params[varied_index(d, t.x.key)]), y = one(t.y, r.params[varied_index(d, t.y.key)]);
  if (!x || !y) return std::nullopt;
  return std::make_pair(*x, *y);
}

double segment_distance(double px, double py, const svg::Segment& s) {
  const double dx = s.x1 - s.x0, dy = s.y1 - s.y0, l2 = dx * dx + dy * dy;
  const double u = l2 > 0 ? std::clamp(((px - s.x0) * dx + (py - s.y0) * dy) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(px - (s.x0 + u * dx), py - (s.y0 + u * dy));
}
}  // namespace

ViewLinks choose_view_links(const SweepData& d, const std::optional<FeasibilityTable>& t, int limit) {
  ViewLinks out;
  out.limit = std::max(0, limit);
  std::vector<std::vector<int>> members;  // per cell: its runs, in run order
  if (t) {
    const int ny = t->y.bin_count();
    for (const auto& c : t->cells) {
      ViewLinks::Cell cell;
      cell.where = cell_where(*t, c);
      cell.x_bin = c.x_bin;
      cell.y_bin = c.y_bin;
      out.cells.push_back(cell);
    }
    members.resize(out.cells.size());
    const std::size_t ix = varied_index(d, t->x.key), iy = varied_index(d, t->y.key);
    for (std::size_t i = 0; i < d.runs.size(); ++i) {
      const int bx = t->x.bin_of(d.runs[i].params[ix]), by = t->y.bin_of(d.runs[i].params[iy]);
      if (bx >= 0 && by >= 0) members[std::size_t(bx * ny + by)].push_back(int(i));
    }
  } else if (!d.varied.empty()) {
    const AxisBinning b = binning_for(d.spec, d.varied[0]);
    for (int k = 0; k < b.bin_count(); ++k) out.cells.push_back({b.key + " = " + display_label(b, k), -1, -1, 0, 0, -1, -1});
    members.resize(out.cells.size());
    const std::size_t ix = varied_index(d, b.key);
    for (std::size_t i = 0; i < d.runs.size(); ++i) {
      const int bin = b.bin_of(d.runs[i].params[ix]);
      if (bin >= 0) members[std::size_t(bin)].push_back(int(i));
    }
  } else {
    out.cells.push_back({"all runs", -1, -1, 0, 0, -1, -1});
    members.resize(1);
    for (std::size_t i = 0; i < d.runs.size(); ++i) members[0].push_back(int(i));
  }
  auto failure_time = [&](int i) {
    const double ft = d.runs[std::size_t(i)].failure_time_s;
    return std::isfinite(ft) ? ft : std::numeric_limits<double>::infinity();
  };
  for (std::size_t c = 0; c < out.cells.size(); ++c) {
    ViewLinks::Cell& cell = out.cells[c];
    for (int i : members[c]) {
      const ReportRun& r = d.runs[std::size_t(i)];
      ++cell.runs;
      if (r.success) {
        ++cell.successes;
        if (cell.success < 0) cell.success = i;
      } else if (cell.failure < 0 || failure_time(i) < failure_time(cell.failure)) {
        cell.failure = i;  // the earliest failure (ties: the first); an error run has no time
      }
    }
  }
  // The boundary run: nearest the 50 % contour of the map; without one, the first run of the
  // cell whose success rate is nearest 50 %.
  const std::vector<svg::Segment> contour = t ? contour_50(*t) : std::vector<svg::Segment>{};
  if (!contour.empty()) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < d.runs.size(); ++i) {
      const auto p = run_position(d, *t, d.runs[i]);
      if (!p) continue;
      double dist = std::numeric_limits<double>::infinity();
      for (const auto& sg : contour) dist = std::min(dist, segment_distance(p->first, p->second, sg));
      if (dist < best) {
        best = dist;
        out.boundary = int(i);
      }
    }
    out.boundary_why = "nearest the 50 % contour of the map (" + fmt("%.2f", best) + " cells from it)";
  }
  if (out.boundary < 0) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < out.cells.size(); ++c) {
      if (!out.cells[c].runs) continue;
      const double gap = std::abs(double(out.cells[c].successes) / double(out.cells[c].runs) - 0.5);
      if (gap < best) {
        best = gap;
        out.boundary = members[c].front();
        out.boundary_why = "the first run of the cell whose success rate is nearest 50 % (" + out.cells[c].where +
                           "; the map has no 50 % contour)";
      }
    }
  }
  // Priority: the boundary run, then the cells nearest 50 % success (stable: table order).
  std::vector<std::size_t> order(out.cells.size());
  for (std::size_t c = 0; c < order.size(); ++c) order[c] = c;
  auto gap = [&](std::size_t c) {
    const auto& cell = out.cells[c];
    return cell.runs ? std::abs(double(cell.successes) / double(cell.runs) - 0.5) : 1.0;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return gap(a) < gap(b); });
  std::vector<int> all;
  auto add = [&](int i) {
    if (i >= 0 && std::find(all.begin(), all.end(), i) == all.end()) all.push_back(i);
  };
  add(out.boundary);
  for (std::size_t c : order) {
    add(out.cells[c].failure);
    add(out.cells[c].success);
  }
  out.linked = all.size();
  out.render.assign(all.begin(), all.begin() + long(std::min<std::size_t>(all.size(), std::size_t(out.limit))));
  return out;
}

std::string axis_title(const std::string& key, const std::string& unit) {
  if (unit == "-") return key + " [–]";
  if (unit.empty()) return key;
  std::string u;
  for (char c : unit) u += c == '*' ? std::string("·") : std::string(1, c);
  return key + " [" + u + "]";
}

std::optional<std::pair<std::string, std::string>> default_axes(const std::vector<std::string>& varied) {
  if (varied.size() < 2) return std::nullopt;
  // The paper's map: height (ratio) on x, friction on y.  An obstacle height
  // ("pole.height", "ledge.height") stands in for the ratio when no ratio is varied.
  std::string ratio, height, friction;
  for (const auto& k : varied) {
    if (ratio.empty() && k.find("height_ratio") != std::string::npos) ratio = k;
    if (height.empty() && k.size() > 7 && k.compare(k.size() - 7, 7, ".height") == 0) height = k;
    if (friction.empty() && k.find("friction") != std::string::npos) friction = k;
  }
  if (ratio.empty()) ratio = height;
  if (!ratio.empty() && !friction.empty()) return std::make_pair(ratio, friction);
  return std::make_pair(varied[0], varied[1]);
}

runner::SweepRow select_sweep(runner::Db& db, const std::string& selector) {
  const auto sweeps = runner::load_sweeps(db);
  if (sweeps.empty()) throw InputError(db.path() + ": the database holds no sweep (run `hexclimb sweep` into it first)");
  if (selector.empty())  // the latest sweep of its own, not one of margin evaluations
    for (auto it = sweeps.rbegin(); it != sweeps.rend(); ++it)
      if (!is_margin_sweep(db, it->id)) return *it;
  const bool numeric = std::all_of(selector.begin(), selector.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (numeric)
    for (const auto& s : sweeps)
      if (std::to_string(s.id) == selector) return s;
  if (auto s = runner::latest_sweep_named(db, selector)) return *s;
  std::string have;
  for (const auto& s : sweeps) have += (have.empty() ? "" : ", ") + s.name + " (id " + std::to_string(s.id) + ")";
  throw InputError(db.path() + ": no sweep named or numbered '" + selector + "' (sweeps: " + have + ")");
}

namespace {
InputError no_runs_error(runner::Db& db, const runner::SweepRow& sweep) {
  return InputError(db.path() + ": sweep '" + sweep.name + "' (id " + std::to_string(sweep.id) +
                    ") has no finished run yet (0 of " + std::to_string(sweep.total_runs) +
                    " planned runs with status done or error): nothing to report");
}
}  // namespace

SweepData load_sweep_data(runner::Db& db, const runner::SweepRow& sweep) {
  SweepData d;
  d.db_path = db.path();
  d.sweep = sweep;
  d.spec = runner::parse_sweep_text(sweep.sweep_text, "sweep '" + sweep.name + "' in " + db.path());
  d.varied = d.spec.varied_keys();

  // Units and scales: stored with the sweep (table sweep_params, schema version 2).
  const auto stored = runner::load_sweep_params(db, sweep.id);
  bool complete = stored && !stored->empty();
  for (const auto& key : d.varied) {
    bool found = false;
    if (stored)
      for (const auto& r : *stored) found |= r.key == key;
    complete = complete && found;
  }
  for (const auto& a : d.spec.grid) d.scales[a.key] = a.scale;
  for (const auto& r : d.spec.ranges) d.scales[r.key] = r.scale;
  if (complete) {
    d.params = *stored;
    for (const auto& r : d.params) {
      d.units[r.key] = r.unit;
      d.scales[r.key] = r.scale == "log" ? runner::AxisScale::Log : runner::AxisScale::Linear;
    }
    d.units_source = "stored with the sweep (table sweep_params: the scenario's parameter set when the sweep was created)";
  } else {
    // An older database: ask the scenario's own parameter set if its file is still there, else the known-unit table.
    const std::string why = !stored ? "this database (schema version " + std::to_string(runner::schema_version(db)) +
                                          ") predates table sweep_params"
                                    : "table sweep_params holds no rows for this sweep";
    try {
      fs::path scen = sweep.scenario;
      if (scen.is_relative()) scen = fs::path(sweep.base_dir) / scen;
      const auto rows = list_params(scen.string(), {});
      for (const auto& key : d.varied)
        for (const auto& r : rows)
          if (r.key == key) d.units[key] = r.unit;
      d.units_source = why + "; units from the parameter set of the scenario " + scen.lexically_normal().string() +
                       " as it is now (as `hexclimb params` lists them)";
    } catch (const std::exception& e) {
      d.units_source = why + "; units from the report's table of known keys (the scenario could not be loaded: " +
                       std::string(e.what()) + ")";
    }
    for (const auto& key : d.varied)
      if (!d.units.count(key)) d.units[key] = known_unit(key);
  }

  for (const auto& row : db.rows("SELECT r.status, count(*) FROM runs r JOIN sweep_runs m ON m.key = r.key "
                                 "WHERE m.sweep = ?1 GROUP BY r.status",
                                 {sweep.id})) {
    const std::string st = as_text(row[0]);
    const std::int64_t n = std::get<std::int64_t>(row[1]);
    if (st == "done") d.stored_done = n;
    else if (st == "error") d.stored_error = n;
    else if (st == "aborted") d.stored_aborted = n;
  }

  if (d.stored_done + d.stored_error == 0) throw no_runs_error(db, sweep);

  const auto cols = runner::run_columns(db);
  auto has = [&](const std::string& c) { return std::find(cols.begin(), cols.end(), c) != cols.end(); };
  d.has_slip = has("slip_total_m");
  d.has_saturation = has("saturation_s_total");
  std::string sel = "SELECT r.key, r.status, r.success, r.failure_mode, r.failure_stage, r.failure_time_s, r.wall_time_s, " +
                    std::string(d.has_slip ? "r.slip_total_m" : "NULL") + ", " +
                    (d.has_saturation ? "r.saturation_s_total" : "NULL");
  for (const auto& key : d.varied) {
    const std::string c = runner::param_column(key);
    if (!has(c))
      throw InputError(db.path() + ": sweep '" + sweep.name + "' varies '" + key + "' but table runs has no column " + c);
    sel += ", r.\"" + c + "\"";
  }
  d.has_statics = has("static_min_friction") && has("static_reason");
  sel += d.has_statics ? ", r.static_min_friction, r.static_reason" : ", NULL, NULL";
  sel += " FROM runs r JOIN sweep_runs m ON m.key = r.key WHERE m.sweep = ?1 AND r.status IN ('done', 'error') "
         "ORDER BY m.run_index";
  std::map<std::string, std::size_t> index;
  for (const auto& row : db.rows(sel, {sweep.id})) {
    ReportRun r;
    r.key = as_text(row[0]);
    const std::string status = as_text(row[1]);
    r.success = status == "done" && as_real(row[2], 0) == 1;  // as feasibility(): success = 1
    r.outcome = r.success ? "success" : status == "error" ? "error" : as_text(row[3]);
    if (r.outcome.empty()) r.outcome = "unknown";
    r.failure_stage = r.success ? "" : as_text(row[4]);
    r.failure_time_s = as_real(row[5]);
    r.wall_time_s = as_real(row[6]);
    r.slip_total_m = as_real(row[7]);
    r.saturation_s = as_real(row[8]);
    for (std::size_t i = 0; i < d.varied.size(); ++i) r.params.push_back(row[9 + i]);
    // The static bound: NULL with a reason is "no friction is enough", unless the programme
    // has no stances at all (then there is no bound); an error run has neither.
    const SqlValue& bound = row[9 + d.varied.size()];
    r.static_reason = as_text(row[10 + d.varied.size()]);
    if (!std::holds_alternative<std::monostate>(bound)) r.static_bound = as_real(bound);
    else if (status == "done" && !r.static_reason.empty() && r.static_reason.rfind("no stances", 0) != 0)
      r.static_bound = std::numeric_limits<double>::infinity();
    for (double& t : r.torque_peak_norm) t = std::numeric_limits<double>::quiet_NaN();
    index[r.key] = d.runs.size();
    d.runs.push_back(std::move(r));
  }
  if (d.runs.empty()) throw no_runs_error(db, sweep);

  // Torque peaks per joint class, and saturation when runs has no total column.
  std::vector<double> sat_sum(d.runs.size(), 0.0);
  for (const auto& row : db.rows("SELECT t.key, t.joint % 3, max(t.peak_norm), sum(t.saturation_s) FROM torque_peaks t "
                                 "JOIN sweep_runs m ON m.key = t.key WHERE m.sweep = ?1 GROUP BY t.key, t.joint % 3",
                                 {sweep.id})) {
    auto it = index.find(as_text(row[0]));
    if (it == index.end()) continue;
    const auto cls = std::get<std::int64_t>(row[1]);
    if (cls < 0 || cls > 2) continue;
    d.runs[it->second].torque_peak_norm[cls] = as_real(row[2]);
    sat_sum[it->second] += as_real(row[3], 0);
    d.has_torque = true;
  }
  if (!d.has_saturation && d.has_torque) {
    for (std::size_t i = 0; i < d.runs.size(); ++i) d.runs[i].saturation_s = sat_sum[i];
    d.has_saturation = true;
  }

  for (const auto& row : db.rows("SELECT started_at, finished_at, host, threads, shard, max_runs, completed, outcome, "
                                 "command FROM executions WHERE sweep = ?1 ORDER BY id",
                                 {sweep.id})) {
    std::vector<std::string> e;
    for (const auto& v : row) e.push_back(as_text(v));
    d.executions.push_back(std::move(e));
  }
  return d;
}

std::string render_report_html(const ReportInput& in) {
  const SweepData& d = in.data;
  const std::uint64_t n = d.runs.size(), k = count_success(d.runs);
  std::ostringstream o;
  o << page_head("hexclimb report — " + d.sweep.name);
  o << "<header class=\"top\"><h1>Feasibility report — sweep " << esc(d.sweep.name) << "</h1><span class=\"facts\">"
    << n << " runs, " << (n ? pct(double(k) / double(n)) : std::string("–")) << " success · "
    << esc(d.sweep.scenario) << " · " << esc(d.sweep.git_commit.substr(0, 12)) << "</span></header>\n";

  std::optional<std::vector<CellAgg>> agg;
  if (in.table) agg = aggregate(d, *in.table);
  const ViewLinks links = choose_view_links(d, in.table, in.view_limit);

  o << "<section id=\"map-block\" data-page-left=\"" << kPagePadPx << "\" data-page-top=\""
    << kHeaderHeightPx + kMapTopGapPx << "\">\n";
  if (in.table) {
    const auto& t = *in.table;
    o << feasibility_map(d, t, *agg, in.min_runs, "feasibility-map", &links) << "\n";
    const bool bound = static_bound_overlay(d, t).has_value();
    o << "<p class=\"caption\"><strong>Feasibility map.</strong> Success rate per cell over <code>" << esc(t.x.key)
      << "</code> and <code>" << esc(t.y.key) << "</code>: percentage and successes/runs in each cell, hatched when "
      << "fewer than " << in.min_runs << " runs, dashed line at 50 %"
      << (bound ? std::string(", solid line: the static bound μ* (the largest programme bound among the runs of each ") +
                      (is_friction_key(t.y.key) ? "column" : "row") +
                      "; a filled triangle at the edge where no friction is enough) — a <strong>lower bound</strong> on "
                      "the friction needed, since the LP picks the best force distribution and the servo does not; "
                      "the gap to the 50 % line is the dynamic margin"
                : std::string())
      << ". Click a cell for its runs' 3-D views. Same cells and numbers as <code>hexclimb query --db "
      << esc(d.db_path) << " --feasibility " << esc(t.x.key) << " " << esc(t.y.key) << " --sweep " << d.sweep.id
      << "</code>.</p>\n" << spacing_note(d, t);
  } else {
    o << "<p class=\"note\" id=\"no-map\">This sweep varies a single parameter (" << esc(d.varied.empty() ? "none" : d.varied[0])
      << "): no two-parameter map; see the one-parameter view below.</p>\n";
  }
  o << "</section>\n<main>\n";

  if (in.table && (!in.table->x.exact || !in.table->y.exact)) {
    const std::string sc = scatter_of_runs(d, *in.table);
    if (!sc.empty())
      o << "<h2 id=\"runs\">Runs as sampled</h2>\n<figure>" << sc
        << "<figcaption>Every counted run at its sampled parameter values (the map above bins them).</figcaption>"
           "</figure>\n";
  }

  o << stage_statics_section(in, links);
  o << "<h2 id=\"summary\">Summary</h2>\n" << sweep_facts_table(d);

  if (in.table) {
    const auto& t = *in.table;
    o << "<h2 id=\"why\">Why it fails</h2>\n<div class=\"row\">\n<figure>" << dominant_mode_map(d, t, *agg, in.min_runs)
      << "<figcaption>Dominant failure mode per cell (most frequent among the failed runs).</figcaption></figure>\n"
      << "<figure>" << breakdown_map(d, t, *agg, in.min_runs)
      << "<figcaption>Stacked breakdown per cell: the cell's width split by outcome, success first.</figcaption>"
         "</figure>\n</div>\n";
    o << "<div class=\"row\">\n<figure>" << stage_map(d, t, *agg, in.min_runs)
      << "<figcaption>Most frequent stage of the first failure per cell.</figcaption></figure>\n";
  } else {
    o << "<h2 id=\"why\">Why it fails</h2>\n<div class=\"row\">\n";
  }
  o << "<figure>" << stage_chart(d)
    << "<figcaption>Stage in which the first failure happened (all failed runs), stages in order of their earliest "
       "failure time.</figcaption></figure>\n</div>\n";

  if (in.table) {
    const auto& t = *in.table;
    o << "<h2 id=\"costs\">What it costs</h2>\n<p class=\"note\">Maximum over the successful runs of each cell; "
         "crossed cells have no successful run.</p>\n";
    if (d.has_torque) {
      o << "<div class=\"row\">\n";
      const char* names[3] = {"alpha", "beta", "gamma"};
      const char* greek[3] = {"α", "β", "γ"};
      for (int c = 0; c < 3; ++c)
        o << "<figure>"
          << cost_map(d, t, *agg, in.min_runs, std::string("torque-") + names[c] + "-map",
                      std::string("Peak normalised torque, ") + greek[c] + " joints",
                      std::string("|M|/Tn ") + greek[c], nullptr, c, 1.0, "")
          << "<figcaption>Peak |M| / T<sub>n</sub> of the " << greek[c] << " joints.</figcaption></figure>\n";
      o << "</div>\n";
    } else {
      o << "<p class=\"note\">The database holds no torque peaks for this sweep.</p>\n";
    }
    o << "<div class=\"row\">\n";
    if (d.has_slip)
      o << "<figure>"
        << cost_map(d, t, *agg, in.min_runs, "slip-map", "Total slip distance", "slip [m]", &CellAgg::slip, -1, 0, " m")
        << "<figcaption>Total slip distance of the feet (m).</figcaption></figure>\n";
    if (d.has_saturation)
      o << "<figure>"
        << cost_map(d, t, *agg, in.min_runs, "saturation-map", "Time at saturation", "saturation [s]",
                    &CellAgg::saturation, -1, 0, " s")
        << "<figcaption>Time at drive saturation, summed over the joints (s).</figcaption></figure>\n";
    o << "</div>\n";
  }

  o << "<h2 id=\"one-parameter\">One parameter at a time</h2>\n<p class=\"note\">Success rate against each varied "
       "parameter over all other values, with 95 % Wilson intervals.</p>\n<div class=\"row\">\n";
  for (const auto& key : d.varied) o << "<figure>" << one_parameter_chart(d, key) << "</figure>\n";
  o << "</div>\n";

  o << views_section(in, links);
  o << adaptive_section(d);  // adaptive sweeps only (analysis/adaptive_report.cpp)
  o << in.margins_html;
  o << reproduce_section(d);
  o << method_notes(d, in.table, in.min_runs);
  o << "<p class=\"note\">Generated " << esc(in.generated_at) << " by " << esc(in.generator) << ".</p>\n";
  o << "</main>\n</body>\n</html>\n";
  return o.str();
}

std::string render_compare_html(const CompareInput& in) {
  const auto &ta = in.ta, &tb = in.tb;
  if (ta.x.key != tb.x.key || ta.y.key != tb.y.key)
    throw InputError("report --compare: the sweeps are binned over different keys (" + ta.x.key + " × " + ta.y.key +
                     " vs " + tb.x.key + " × " + tb.y.key + ")");
  if (bin_labels(ta.x) != bin_labels(tb.x) || bin_labels(ta.y) != bin_labels(tb.y))
    throw InputError("report --compare: sweep '" + in.a.sweep.name + "' and sweep '" + in.b.sweep.name +
                     "' have different cells over " + ta.x.key + " × " + ta.y.key +
                     " (their grid values or sampled ranges and bins differ)");
  const auto agg_a = aggregate(in.a, ta), agg_b = aggregate(in.b, tb);
  std::ostringstream o;
  const std::string name = in.a.sweep.name + " vs " + in.b.sweep.name;
  o << page_head("hexclimb comparison — " + name);
  o << "<header class=\"top\"><h1>Comparison — B − A: " << esc(name) << "</h1><span class=\"facts\">A: "
    << esc(in.a.db_path) << " · B: " << esc(in.b.db_path) << "</span></header>\n";
  svg::MapSpec m = base_map(in.a, ta, "difference-map", "Difference of success rates B − A per cell");
  m.bounds.clear();
  if (auto ba = static_bound_overlay(in.a, ta, " of A")) {
    ba->css_class = "static-bound static-bound-a";
    ba->dash = "2 3";
    m.bounds.push_back(std::move(*ba));
  }
  if (auto bb = static_bound_overlay(in.b, tb, " of B")) {
    bb->css_class = "static-bound static-bound-b";
    m.bounds.push_back(std::move(*bb));
  }
  for (std::size_t i = 0; i < ta.cells.size(); ++i) {
    const auto &ca = ta.cells[i], &cb = tb.cells[i];
    svg::MapCell mc;
    mc.x_bin = ca.x_bin;
    mc.y_bin = ca.y_bin;
    mc.empty = ca.runs == 0 || cb.runs == 0;
    mc.few = !mc.empty && (ca.runs < std::uint64_t(in.min_runs) || cb.runs < std::uint64_t(in.min_runs));
    const double diff = cb.success_rate - ca.success_rate;
    // Intervals that do not overlap: the difference is unlikely to be chance.
    const bool clear = !mc.empty && (cb.ci95.lo > ca.ci95.hi || ca.ci95.lo > cb.ci95.hi);
    mc.fill = svg::diverging(mc.empty ? 0 : diff);
    if (!mc.empty) mc.text = fmt("%+.0f", 100 * diff) + (clear ? " *" : "");
    auto side = [](const char* nm, const FeasibilityCell& c) {
      return std::string(nm) + ": " +
             (c.runs ? std::to_string(c.successes) + "/" + std::to_string(c.runs) + " = " + pct(c.success_rate) +
                           " [" + pct(c.ci95.lo) + ", " + pct(c.ci95.hi) + "]"
                     : std::string("no runs"));
    };
    mc.tooltip = cell_where(ta, ca) + "\n" + side("A", ca) + "\n" + side("B", cb) +
                 (mc.empty ? "" : "\nB − A = " + fmt("%+.1f", 100 * diff) + " percentage points" +
                                      (clear ? " (95 % intervals do not overlap)" : ""));
    mc.data = {{"x", ca.x_label},
               {"y", ca.y_label},
               {"n-a", std::to_string(ca.runs)},
               {"n-b", std::to_string(cb.runs)},
               {"rate-a", ca.runs ? format_double(ca.success_rate) : ""},
               {"rate-b", cb.runs ? format_double(cb.success_rate) : ""},
               {"diff", mc.empty ? "" : format_double(diff)},
               {"clear", clear ? "1" : "0"}};
    m.cells.push_back(std::move(mc));
  }
  m.legend.title = "B − A";
  m.legend.lo = -1;
  m.legend.hi = 1;
  m.legend.tick_format = "%+.0f";
  m.legend.tick_scale = 100;
  m.legend.tick_suffix = " pp";
  m.legend.scale = &svg::diverging;
  m.legend.diverging = true;
  m.legend.marks = {0};
  o << "<section id=\"map-block\" data-page-left=\"" << kPagePadPx << "\" data-page-top=\""
    << kHeaderHeightPx + kMapTopGapPx << "\">\n"
    << svg::render_map(m)
    << "<p class=\"caption\"><strong>Difference map.</strong> Success rate of B minus that of A per cell, in "
       "percentage points (purple: B better, orange: A better); * marks cells whose 95 % Wilson intervals do not "
       "overlap. Crossed cells lack runs in A or B; hatched cells have fewer than "
    << in.min_runs << " runs in A or B.</p>\n</section>\n<main>\n";
  o << "<h2>A and B</h2>\n<div class=\"row\">\n<figure>" << feasibility_map(in.a, ta, agg_a, in.min_runs, "feasibility-map-a")
    << "<figcaption>A: sweep " << esc(in.a.sweep.name) << " in <code>" << esc(in.a.db_path)
    << "</code></figcaption></figure>\n<figure>" << feasibility_map(in.b, tb, agg_b, in.min_runs, "feasibility-map-b")
    << "<figcaption>B: sweep " << esc(in.b.sweep.name) << " in <code>" << esc(in.b.db_path)
    << "</code></figcaption></figure>\n</div>\n";
  o << "<h2>Summary of A</h2>\n" << sweep_facts_table(in.a, "a-") << "<h2>Summary of B</h2>\n" << sweep_facts_table(in.b, "b-");
  o << "<h3>Sweep file of A</h3><pre>" << esc(in.a.sweep.sweep_text) << "</pre>\n";
  o << "<h3>Sweep file of B</h3><pre>" << esc(in.b.sweep.sweep_text) << "</pre>\n";
  o << "<p class=\"note\">Generated " << esc(in.generated_at) << " by " << esc(in.generator) << ".</p>\n";
  o << "</main>\n</body>\n</html>\n";
  return o.str();
}

namespace {

std::string generator_text() {
  const runner::CodeVersion v = runner::this_code_version();
  return "hexclimb report " + v.hexclimb_version + " (code version " + v.id() + ")";
}

// index.html is replaced atomically: the page is written to a temporary file of this
// process (index.html.tmp.<host>.<pid>), synced, then renamed over index.html, so a report
// killed part-way (or two reports into one directory) never leaves a half-written page in
// place.  Temporary files left by killed reports of this host are removed.
void write_file(const fs::path& dir, const std::string& html, fs::path* out) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the output directory (" + ec.message() + ")");
  const std::string host = runner::host_name(), prefix = "index.html.tmp." + host + ".";
  const fs::path file = dir / "index.html", tmp = dir / (prefix + std::to_string(::getpid()));
  {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) throw InputError(tmp.string() + ": cannot write the report (" + std::strerror(errno) + ")");
    std::size_t at = 0;
    while (at < html.size()) {
      const ssize_t n = ::write(fd, html.data() + at, std::min<std::size_t>(html.size() - at, 1 << 16));
      if (n <= 0) {
        const int err = errno;
        ::close(fd);
        fs::remove(tmp, ec);
        throw InputError(tmp.string() + ": write failed (" + std::strerror(err) + "); " + file.string() +
                         " is left as it was");
      }
      at += std::size_t(n);
    }
    const bool synced = ::fsync(fd) == 0;
    const int err = errno;
    ::close(fd);
    if (!synced) {
      fs::remove(tmp, ec);
      throw InputError(tmp.string() + ": write failed (" + std::strerror(err) + "); " + file.string() + " is left as it was");
    }
  }
  fs::rename(tmp, file, ec);
  if (ec) throw InputError(file.string() + ": cannot write the report (" + ec.message() + ")");
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
    if (pid > 0 && end && *end == 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove(e.path(), ec);
  }
  *out = file;
}

/// One read transaction: every query of a report sees the same snapshot of the
/// database, also while a sweep is writing it (WAL), so the map's counts and the
/// per-cell aggregates agree.
class ReadSnapshot {
 public:
  explicit ReadSnapshot(runner::Db& db) : db_(db) { db_.exec("BEGIN"); }
  ~ReadSnapshot() {
    try {
      db_.exec("COMMIT");
    } catch (...) {
    }
  }
  ReadSnapshot(const ReadSnapshot&) = delete;
  ReadSnapshot& operator=(const ReadSnapshot&) = delete;

 private:
  runner::Db& db_;
};

FeasibilityTable table_for(runner::Db& db, const SweepData& d, const std::string& x, const std::string& y) {
  if (x == y) throw InputError("report: --x and --y are the same key '" + x + "'");
  return feasibility(db, d.sweep.id, x, y);
}

std::pair<std::string, std::string> axes_for(const SweepData& d, const std::string& x, const std::string& y) {
  if (x.empty() != y.empty()) throw InputError("report: give both --x and --y, or neither");
  if (!x.empty()) return {x, y};
  auto def = default_axes(d.varied);
  if (!def) return {"", ""};
  return *def;
}

}  // namespace

namespace {

bool is_view_file_name(const std::string& name) {  // KEY.html, KEY a run key (40 hex digits)
  if (name.size() != 45 || name.compare(40, 5, ".html") != 0) return false;
  return std::all_of(name.begin(), name.begin() + 40, [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
}

/// Re-simulates and writes the views of `links.render` into DIR/views (as `replay --view`),
/// recording each in in.views; removes view files of earlier reports that are not linked now.
void write_views(runner::Db& db, const ViewLinks& links, const std::string& base_dir, const fs::path& dir,
                 ReportInput& in, ReportWritten& w) {
  const fs::path vdir = dir / "views";
  std::set<std::string> keep;
  const auto t0 = std::chrono::steady_clock::now();
  if (!links.render.empty()) {
    std::error_code ec;
    fs::create_directories(vdir, ec);
    if (ec) throw InputError(vdir.string() + ": cannot create the views directory (" + ec.message() + ")");
  }
  for (int i : links.render) {
    const std::string& key = in.data.runs[std::size_t(i)].key;
    const std::string name = key + ".html";
    RenderedView v;
    try {
      const StoredRunView sv = write_stored_run_view(db, key, base_dir, vdir / name, analysis::kDefaultViewHz);
      v.file = "views/" + name;
      v.bytes = sv.written.bytes;
      v.reproduces = sv.mismatches.empty();
      v.note = mismatch_warning(key, sv.mismatches);
      keep.insert(name);
      ++w.views;
      w.view_bytes += v.bytes;
      if (!v.reproduces) ++w.views_not_reproduced;
    } catch (const InputError& e) {
      v.note = std::string("could not be re-simulated here: ") + e.what();
      ++w.views_failed;
    }
    in.views[key] = std::move(v);
  }
  std::error_code ec;
  if (fs::is_directory(vdir, ec))
    for (const auto& e : fs::directory_iterator(vdir, ec)) {
      const std::string name = e.path().filename().string();
      if (is_view_file_name(name) && !keep.count(name)) fs::remove(e.path(), ec);
    }
  w.view_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

fs::path write_report(const ReportOptions& opt, ReportWritten* written) {
  if (opt.min_runs < 1) throw InputError("report: --min-runs must be at least 1 (got " + std::to_string(opt.min_runs) + ")");
  if (opt.views < 0) throw InputError("report: --views must be 0 or more (got " + std::to_string(opt.views) + ")");
  runner::Db db = runner::open_store_read_only(opt.db_path);
  db.require_intact();
  std::optional<ReadSnapshot> snapshot(std::in_place, db);
  const runner::SweepRow sweep = select_sweep(db, opt.sweep);
  ReportInput in;
  in.data = load_sweep_data(db, sweep);
  const auto [x, y] = axes_for(in.data, opt.x_key, opt.y_key);
  if (!x.empty()) in.table = table_for(db, in.data, x, y);
  in.view_limit = opt.views;
  const ViewLinks links = choose_view_links(in.data, in.table, in.view_limit);
  // The per-stage chart: the boundary run, else the first run with per-stage statics.
  if (links.boundary >= 0) {
    in.stage_statics_key = in.data.runs[std::size_t(links.boundary)].key;
    in.stage_statics = load_stage_statics(db, in.stage_statics_key);
  }
  if (in.stage_statics.empty() &&
      !db.rows("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'stage_statics'").empty()) {
    const auto first = db.rows("SELECT s.key FROM stage_statics s JOIN sweep_runs m ON m.key = s.key "
                               "WHERE m.sweep = ?1 ORDER BY m.run_index LIMIT 1",
                               {sweep.id});
    in.stage_statics_key = first.empty() ? "" : as_text(first[0][0]);
    if (!first.empty()) in.stage_statics = load_stage_statics(db, in.stage_statics_key);
  }
  in.margins_html = margins_section(db, in.data, x, y);
  snapshot.reset();
  in.min_runs = opt.min_runs;
  in.generated_at = runner::utc_now();
  in.generator = generator_text();
  const fs::path dir = opt.out_dir.empty() ? fs::path("results") / sweep.name / "report" : fs::path(opt.out_dir);
  in.views_dir = (dir / "views").string();
  ReportWritten w;
  write_views(db, links, opt.base_dir, dir, in, w);
  write_file(dir, render_report_html(in), &w.index);
  if (written) *written = w;
  return w.index;
}

fs::path write_compare(const CompareOptions& opt) {
  if (opt.min_runs < 1) throw InputError("report: --min-runs must be at least 1 (got " + std::to_string(opt.min_runs) + ")");
  runner::Db da = runner::open_store_read_only(opt.db_a);
  runner::Db db = runner::open_store_read_only(opt.db_b);
  da.require_intact();
  if (opt.db_b != opt.db_a) db.require_intact();
  ReadSnapshot snap_a(da), snap_b(db);
  CompareInput in;
  in.a = load_sweep_data(da, select_sweep(da, opt.sweep_a));
  in.b = load_sweep_data(db, select_sweep(db, opt.sweep_b));
  if (opt.db_a == opt.db_b && in.a.sweep.id == in.b.sweep.id)
    throw InputError("report --compare: A and B are the same sweep '" + in.a.sweep.name + "' of " + opt.db_a +
                     " (choose two with --sweep and --sweep-b)");
  const auto [x, y] = axes_for(in.a, opt.x_key, opt.y_key);
  if (x.empty())
    throw InputError("report --compare: sweep '" + in.a.sweep.name + "' varies fewer than two keys; nothing to map");
  in.ta = table_for(da, in.a, x, y);
  in.tb = table_for(db, in.b, x, y);
  in.min_runs = opt.min_runs;
  in.generated_at = runner::utc_now();
  in.generator = generator_text();
  const std::string html = render_compare_html(in);
  const fs::path dir = opt.out_dir.empty()
                           ? fs::path("results") / ("compare_" + in.a.sweep.name + "_vs_" + in.b.sweep.name) / "report"
                           : fs::path(opt.out_dir);
  fs::path out;
  write_file(dir, html, &out);
  return out;
}

}  // namespace hexclimb::analysis
