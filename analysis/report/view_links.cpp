// The views' links: which runs the report links to 3-D views (choose_view_links, from
// the data alone), the map cells' anchors, and the section that links the pre-rendered
// views or gives the `replay --view` command of the others.
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "analysis/report/internal.hpp"
#include "analysis/view_replay.hpp"

namespace hexclimb::analysis::report_detail {

namespace {

std::string views_row_id(const ViewLinks::Cell& c, std::size_t index) {
  return c.x_bin >= 0 ? "views-cell-" + std::to_string(c.x_bin) + "-" + std::to_string(c.y_bin)
                      : "views-cell-" + std::to_string(index);
}

}  // namespace

/// A link to a run's pre-rendered view, or the command that writes it.
std::string view_ref(const ReportInput& in, const ReportRun& r) {
  std::ostringstream o;
  auto it = in.views.find(r.key);
  const RenderedView* v = it == in.views.end() ? nullptr : &it->second;
  o << "<code>" << esc(r.key.substr(0, 12)) << "</code> " << esc(outcome_of(r)) << " ";
  if (v && !v->file.empty()) {
    o << "<a class=\"view-link\" href=\"" << esc(v->file) << "\" data-key=\"" << esc(r.key) << "\">3-D view</a>";
    // A failing run's view opened at the moment it fails (viewer.js reads #t=).
    if (!r.success && r.failure_time_s > 0) {
      char t[32];
      std::snprintf(t, sizeof t, "%.3f", r.failure_time_s);
      o << " <a class=\"view-moment\" href=\"" << esc(v->file) << "#t=" << t << "\">at " << t << " s</a>";
    }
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

}  // namespace hexclimb::analysis::report_detail

namespace hexclimb::analysis {

using namespace report_detail;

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
  // A run that ended at time 0 (its programme could not be built: `unreachable`) has no motion to show.
  for (int i : all) {
    if (out.render.size() >= std::size_t(std::max(out.limit, 0))) break;
    const ReportRun& r = d.runs[std::size_t(i)];
    if (r.outcome == "unreachable" && r.failure_time_s <= 0) continue;
    out.render.push_back(i);
  }
  return out;
}

}  // namespace hexclimb::analysis
