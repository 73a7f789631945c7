// "Variants": for a pole_ledge map (runs.ledge_variant), the variant that ran in each cell, drawn as a
// map of its own (colour per variant, the cell's successes in its text), and per variant and x value
// its runs, its successes and the lowest y with a success: the figures `report --compare` of two
// versions shows side by side, so that a change that moves a variant's region shows.
#include <cmath>
#include <map>
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

std::string cell_variant(const CellAgg& a) {
  std::string best;
  std::uint64_t n = 0;
  for (const auto& [v, k] : a.variants)
    if (k > n) {
      best = v;
      n = k;
    }
  return best;
}

svg::Rgb variant_colour(const std::string& v) {
  if (v == "level") return svg::Rgb{0x56, 0xB4, 0xE9};
  if (v == "tilt") return svg::Rgb{0xE6, 0x9F, 0x00};
  if (v == "side") return svg::Rgb{0x00, 0x9E, 0x73};
  return svg::Rgb{0x99, 0x99, 0x99};
}

std::vector<svg::RegionOutline> variant_regions(const FeasibilityTable& t, const std::vector<CellAgg>& agg) {
  const int nx = t.x.bin_count(), ny = t.y.bin_count();
  std::map<std::string, std::vector<bool>> cells;
  for (const auto& c : t.cells) {
    const std::string v = cell_variant(agg[std::size_t(c.x_bin * ny + c.y_bin)]);
    if (v.empty()) continue;
    auto& in = cells[v];
    in.resize(std::size_t(nx * ny), false);
    in[std::size_t(c.x_bin * ny + c.y_bin)] = true;
  }
  std::vector<svg::RegionOutline> out;
  for (const auto& [v, in] : cells)
    out.push_back({v == "none" ? "no variant serves" : "variant " + v, variant_colour(v), svg::region_edges(in, nx, ny)});
  return out;
}

std::string variants_section(const ReportInput& in, const std::optional<std::vector<CellAgg>>& agg) {
  const SweepData& d = in.data;
  if (!d.has_variants || !in.table || !agg) return "";
  const FeasibilityTable& t = *in.table;
  const int ny = t.y.bin_count();
  svg::MapSpec m = base_map(d, t, "variant-map", "The variant that ran in each cell (pole_ledge)");
  std::map<std::string, bool> seen;
  for (const auto& c : t.cells) {
    const CellAgg& a = (*agg)[std::size_t(c.x_bin * ny + c.y_bin)];
    svg::MapCell mc = cell_frame(c, a.runs, in.min_runs);
    const std::string v = cell_variant(a);
    mc.fill = variant_colour(v);
    if (!v.empty()) seen[v] = true;
    if (!mc.empty) mc.text = (v.empty() ? "–" : v) + "\n" + std::to_string(a.successes) + "/" + std::to_string(a.runs);
    std::string counts;
    for (const auto& [name, k] : a.variants) {
      auto it = a.variant_successes.find(name);
      counts += "\n" + name + ": " + std::to_string(k) + " runs, " + std::to_string(it == a.variant_successes.end() ? 0 : it->second) +
                " successes";
    }
    mc.tooltip = cell_where(t, c) + (a.runs ? counts : "\nno runs");
    mc.data = {{"x", c.x_label}, {"y", c.y_label}, {"n", std::to_string(a.runs)}, {"k", std::to_string(a.successes)},
               {"variant", v}};
    m.cells.push_back(std::move(mc));
  }
  m.legend.continuous = false;
  m.legend.title = "variant";
  for (const auto& [v, on] : seen) m.legend.categories.push_back({v, variant_colour(v)});

  // Per variant and x value: runs, successes, the lowest y with a success.
  std::ostringstream rows;
  for (const auto& [v, on] : seen)
    for (int bx = 0; bx < t.x.bin_count(); ++bx) {
      std::uint64_t runs = 0, ok = 0;
      std::string lowest = "–", x_label;
      for (const auto& c : t.cells) {
        if (c.x_bin != bx) continue;
        x_label = c.x_label;
        const CellAgg& a = (*agg)[std::size_t(c.x_bin * ny + c.y_bin)];
        auto it = a.variants.find(v);
        if (it == a.variants.end()) continue;
        runs += it->second;
        auto s = a.variant_successes.find(v);
        const std::uint64_t k = s == a.variant_successes.end() ? 0 : s->second;
        ok += k;
        if (k > 0 && lowest == "–") lowest = c.y_label;  // y bins ascend
      }
      if (runs == 0) continue;
      rows << "<tr data-variant=\"" << esc(v) << "\" data-x=\"" << esc(x_label) << "\"><td>" << esc(v) << "</td><td class=\"num\">"
           << esc(x_label) << "</td><td class=\"num\">" << runs << "</td><td class=\"num\">" << ok << "</td><td class=\"num\">"
           << esc(lowest) << "</td></tr>\n";
    }
  std::ostringstream o;
  o << "<h2 id=\"variants\">Variants</h2>\n<div class=\"row\">\n<figure>" << svg::render_map(m)
    << "<figcaption>The variant each cell ran (the one most of its runs ran), and its successes of its runs.</figcaption></figure>\n"
    << "<table class=\"facts\" id=\"variant-table\"><thead><tr><th>variant</th><th>" << esc(t.x.key) << "</th><th>runs</th>"
    << "<th>successes</th><th>lowest " << esc(t.y.key) << " with a success</th></tr></thead>\n<tbody>\n"
    << rows.str() << "</tbody></table>\n</div>\n";
  return o.str();
}

}  // namespace hexclimb::analysis::report_detail
