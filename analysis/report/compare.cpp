// The comparison page of two sweeps: the difference of success rates B − A per cell,
// with both sweeps' static bounds, their feasibility maps and facts.
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis {

using namespace report_detail;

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

}  // namespace hexclimb::analysis
