// The feasibility map (success rate per cell, 50 % contour, Wilson intervals in the
// tooltips) in the page's map block with its caption and axis-spacing note, the map frame
// the other maps share (base_map), and the scatter of the runs of a sampled sweep.
#include <cmath>
#include <limits>
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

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

std::string feasibility_map(const SweepData& d, const FeasibilityTable& t, const std::vector<CellAgg>& agg,
                            int min_runs, const std::string& id, const ViewLinks* links) {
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
                               (mc.few ? "\nfewer than " + std::to_string(min_runs) + " runs" : "") +
                               (cell_variant(a).empty() ? "" : "\nvariant: " + cell_variant(a))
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
    if (d.has_variants) mc.data.push_back({"variant", cell_variant(a)});
    if (links && c.runs) mc.href = "#views-cell-" + std::to_string(c.x_bin) + "-" + std::to_string(c.y_bin);
    m.cells.push_back(std::move(mc));
  }
  m.contour = contour_50(t);
  m.contour_title = "50 % success contour (marching squares over cell centres)";
  m.legend = rate_legend();
  if (d.has_variants) m.regions = variant_regions(t, agg);
  return svg::render_map(m);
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

std::string map_block(const ReportInput& in, const std::optional<std::vector<CellAgg>>& agg, const ViewLinks& links) {
  const SweepData& d = in.data;
  std::ostringstream o;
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
  o << "</section>\n";
  return o.str();
}

std::string sampled_runs_section(const ReportInput& in) {
  const SweepData& d = in.data;
  std::ostringstream o;
  if (in.table && (!in.table->x.exact || !in.table->y.exact)) {
    const std::string sc = scatter_of_runs(d, *in.table);
    if (!sc.empty())
      o << "<h2 id=\"runs\">Runs as sampled</h2>\n<figure>" << sc
        << "<figcaption>Every counted run at its sampled parameter values (the map above bins them).</figcaption>"
           "</figure>\n";
  }
  return o.str();
}

}  // namespace hexclimb::analysis::report_detail
