// "What it costs": per-cell maps of the peak normalised torque per joint class, the slip
// and the time at saturation, the maximum over the successful runs of each cell.
#include <algorithm>
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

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

std::string costs_section(const ReportInput& in, const std::optional<std::vector<CellAgg>>& agg) {
  const SweepData& d = in.data;
  std::ostringstream o;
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
  return o.str();
}

}  // namespace hexclimb::analysis::report_detail
