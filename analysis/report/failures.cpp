// "Why it fails": the dominant failure mode, the outcome breakdown and the first-failure
// stage per cell, and the chart of the stages of the first failures by mode.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

namespace {

/// Short name of a mode for cell text.
std::string short_mode(const std::string& m) { return m.size() > 6 ? m.substr(0, 5) + "." : m; }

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

}  // namespace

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

std::string failures_section(const ReportInput& in, const std::optional<std::vector<CellAgg>>& agg) {
  const SweepData& d = in.data;
  std::ostringstream o;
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
  return o.str();
}

}  // namespace hexclimb::analysis::report_detail
