#include "analysis/adaptive_report.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "analysis/report.hpp"
#include "analysis/svg.hpp"
#include "experiments/runner/columns.hpp"

namespace hexclimb::analysis {

namespace {
std::string g4(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}
}  // namespace

bool is_adaptive_sweep(const runner::SweepRow& sweep) {
  try {
    return runner::parse_sweep_text(sweep.sweep_text, sweep.sweep_path).sampler == runner::SamplerKind::Adaptive;
  } catch (const InputError&) {
    return false;
  }
}

AdaptiveResult load_adaptive(runner::Db& db, const runner::SweepRow& sweep) {
  AdaptiveResult r;
  r.sweep = sweep;
  r.spec = runner::parse_sweep_text(sweep.sweep_text, "sweep '" + sweep.name + "' in " + db.path());
  if (r.spec.sampler != runner::SamplerKind::Adaptive)
    throw InputError(db.path() + ": sweep '" + sweep.name + "' (id " + std::to_string(sweep.id) +
                     ") is not adaptive (its file has no sampler = \"adaptive\")");
  const auto& spec = r.spec;
  std::string sel = "SELECT r.run_index, r.point, r.replicate, r.adaptive_round, r.status, r.success";
  for (const auto& rg : spec.ranges) sel += ", r." + runner::param_column(rg.key);
  sel += " FROM runs r JOIN sweep_runs m ON m.key = r.key WHERE m.sweep = ? ORDER BY r.run_index";
  const std::size_t by = runner::boundary_axis_index(spec);
  for (const auto& row : db.rows(sel, {sweep.id})) {
    auto i64 = [&](std::size_t c) { return std::holds_alternative<std::int64_t>(row[c]) ? std::get<std::int64_t>(row[c]) : 0; };
    runner::DesignRun d;
    d.run_index = std::uint64_t(i64(0));
    d.point = std::uint64_t(i64(1));
    d.replicate = std::uint64_t(i64(2));
    d.round = i64(3);
    std::vector<double> v;
    for (std::size_t k = 0; k < spec.ranges.size(); ++k) {
      const auto& c = row[6 + k];
      v.push_back(std::holds_alternative<double>(c) ? std::get<double>(c)
                  : std::holds_alternative<std::int64_t>(c) ? double(std::get<std::int64_t>(c)) : NAN);
    }
    // Slice: the nearest slice value on each other axis (mixed radix, first slowest).
    std::size_t slice = 0;
    for (std::size_t k = 0; k < spec.ranges.size(); ++k) {
      if (k == by) continue;
      const auto& rg = spec.ranges[k];
      int best = 0;
      for (int i = 1; i < rg.slices; ++i)
        if (std::abs(runner::slice_value(rg, i) - v[k]) < std::abs(runner::slice_value(rg, best) - v[k])) best = i;
      slice = slice * std::size_t(rg.slices) + std::size_t(best);
    }
    d.slice = slice;
    d.t = runner::boundary_position(spec.ranges[by], v[by]);
    const std::string status = std::holds_alternative<std::string>(row[4]) ? std::get<std::string>(row[4]) : "";
    r.outcomes.push_back(status == "done" ? (i64(5) != 0 ? 1 : 0) : -1);
    r.rounds = std::max(r.rounds, d.round + 1);
    r.runs.push_back(d);
    r.values.push_back(std::move(v));
  }
  r.estimate = runner::estimate_boundary(spec, r.runs, r.outcomes);
  return r;
}

Table boundary_table(const AdaptiveResult& r) {
  Table t;
  const std::size_t by = runner::boundary_axis_index(r.spec);
  for (std::size_t k = 0; k < r.spec.ranges.size(); ++k)
    if (k != by) t.columns.push_back(r.spec.ranges[k].key);
  const std::string b = r.spec.adaptive.boundary_axis;
  for (const char* c : {"runs", "successes", "estimate_50", "band95_lo", "band95_hi", "half_width", "boundary_point",
                        "boundary_point_runs", "wilson_half_width", "at_edge", "at_target"})
    t.columns.push_back(c);
  for (const auto& s : r.estimate.slices) {
    std::vector<runner::SqlValue> row;
    for (double v : s.slice_values) row.push_back(v);
    row.insert(row.end(), {std::int64_t(s.runs), std::int64_t(s.successes), s.estimate, s.band_lo, s.band_hi,
                           s.half_width, s.boundary_point, std::int64_t(s.boundary_point_runs), s.wilson_half_width,
                           std::int64_t(s.at_edge), std::int64_t(s.done)});
    t.rows.push_back(std::move(row));
  }
  return t;
}

namespace {

std::string axis_label(const SweepData& d, const std::string& key) {
  auto it = d.units.find(key);
  return it == d.units.end() || it->second.empty() || it->second == "-" ? key : key + " [" + it->second + "]";
}

}  // namespace

std::string adaptive_section(const SweepData& d) {
  if (d.spec.sampler != runner::SamplerKind::Adaptive) return "";
  runner::Db db = runner::open_store_read_only(d.db_path);
  const AdaptiveResult r = load_adaptive(db, d.sweep);
  const auto& spec = r.spec;
  const auto& a = spec.adaptive;
  const std::size_t by = runner::boundary_axis_index(spec);
  std::vector<std::size_t> others;
  for (std::size_t k = 0; k < spec.ranges.size(); ++k)
    if (k != by) others.push_back(k);
  const runner::SampledRange& ry = spec.ranges[by];
  // Panels: one per slice of the second other axis (three axes), else one.
  const int panels = others.size() >= 2 ? spec.ranges[others[1]].slices : 1;
  const int inner = others.size() >= 2 ? 1 : 1;
  (void)inner;
  const double pw = panels == 1 ? 560 : std::max(220.0, 760.0 / panels), ph = 340, ml = 64, mt = 28, mb = 48, mr = 16;
  const double W = ml + panels * (pw + mr), H = mt + ph + mb;
  std::ostringstream o;
  o << "<h2 id=\"adaptive\">Adaptive boundary</h2>\n";
  int done = 0;
  for (const auto& s : r.estimate.slices) done += s.done;
  o << "<p>" << r.runs.size() << " runs spent of a budget of " << a.budget << " in " << r.rounds
    << " rounds (initial design: " << a.initial << ", " << a.initial_count << " points; batch " << a.batch
    << "). Achieved: widest 95 % band &plusmn;" << g4(r.estimate.worst_half_width) << " " << svg::escape(a.boundary_axis);
  if (a.resolution > 0) o << " (target &plusmn;" << g4(a.resolution) << ")";
  o << ", worst Wilson half-width at a boundary point &plusmn;" << g4(r.estimate.worst_wilson);
  if (a.wilson_half_width > 0) o << " (target &plusmn;" << g4(a.wilson_half_width) << ")";
  o << "; " << done << " of " << r.estimate.slices.size() << " slices at target"
    << (r.estimate.target_met ? "." : " &mdash; the budget ran out first (or the sweep is not finished).") << "</p>\n";
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"adaptive-boundary\" width=\"" << svg::num(W) << "\" height=\""
    << svg::num(H) << "\" viewBox=\"0 0 " << svg::num(W) << " " << svg::num(H) << "\" role=\"img\">\n"
    << "<title>estimated 50 % boundary of " << svg::escape(a.boundary_axis) << " with its 95 % band over the runs</title>\n";
  auto ypos = [&](double v) { return mt + ph * (1 - std::clamp(runner::boundary_position(ry, v), 0.0, 1.0)); };
  const std::size_t nslice_x = others.empty() ? 1 : std::size_t(spec.ranges[others[0]].slices);
  for (int p = 0; p < panels; ++p) {
    const double x0 = ml + p * (pw + mr);
    auto xpos = [&](double v) {
      if (others.empty()) return x0 + pw / 2;
      const auto& rx = spec.ranges[others[0]];
      return x0 + 12 + (pw - 24) * std::clamp(runner::boundary_position(rx, v), 0.0, 1.0);
    };
    o << "<rect x=\"" << svg::num(x0) << "\" y=\"" << svg::num(mt) << "\" width=\"" << svg::num(pw) << "\" height=\""
      << svg::num(ph) << "\" fill=\"#fafafa\" stroke=\"#999\"/>\n";
    if (panels > 1)
      o << "<text x=\"" << svg::num(x0 + pw / 2) << "\" y=\"" << svg::num(mt - 8) << "\" text-anchor=\"middle\" font-size=\"11\">"
        << svg::escape(spec.ranges[others[1]].key) << " = " << g4(runner::slice_value(spec.ranges[others[1]], p)) << "</text>\n";
    // The band and the estimate, through the slices of this panel in x order.
    std::vector<const runner::SliceBoundary*> ss;
    for (const auto& s : r.estimate.slices)
      if (others.size() < 2 || int(s.slice % std::size_t(panels)) == p) ss.push_back(&s);
    std::string band_up, band_down, est;
    for (std::size_t i = 0; i < ss.size(); ++i) {
      const double x = others.empty() ? x0 + pw / 2 : xpos(ss[i]->slice_values[0]);
      band_up += svg::num(x) + "," + svg::num(ypos(ss[i]->band_hi)) + " ";
      est += svg::num(x) + "," + svg::num(ypos(ss[i]->estimate)) + " ";
    }
    for (std::size_t i = ss.size(); i-- > 0;) {
      const double x = others.empty() ? x0 + pw / 2 : xpos(ss[i]->slice_values[0]);
      band_down += svg::num(x) + "," + svg::num(ypos(ss[i]->band_lo)) + " ";
    }
    if (ss.size() == 1) {  // one slice: a bar
      const double x = others.empty() ? x0 + pw / 2 : xpos(ss[0]->slice_values[0]);
      o << "<rect class=\"band\" x=\"" << svg::num(x - 30) << "\" y=\"" << svg::num(ypos(ss[0]->band_hi)) << "\" width=\"60\" height=\""
        << svg::num(std::max(1.0, ypos(ss[0]->band_lo) - ypos(ss[0]->band_hi))) << "\" fill=\"#56b4e9\" fill-opacity=\"0.35\"/>\n"
        << "<line class=\"estimate\" x1=\"" << svg::num(x - 34) << "\" x2=\"" << svg::num(x + 34) << "\" y1=\""
        << svg::num(ypos(ss[0]->estimate)) << "\" y2=\"" << svg::num(ypos(ss[0]->estimate)) << "\" stroke=\"#000\" stroke-width=\"2\"/>\n";
    } else if (!ss.empty()) {
      o << "<polygon class=\"band\" points=\"" << band_up << band_down << "\" fill=\"#56b4e9\" fill-opacity=\"0.35\" stroke=\"none\"/>\n"
        << "<polyline class=\"estimate\" points=\"" << est << "\" fill=\"none\" stroke=\"#000\" stroke-width=\"2\"/>\n";
    }
    // The runs, coloured by outcome (replicates spread a little sideways).
    for (std::size_t i = 0; i < r.runs.size(); ++i) {
      if (others.size() >= 2 && int(r.runs[i].slice % std::size_t(panels)) != p) continue;
      const std::string outcome = r.outcomes[i] == 1 ? "success" : r.outcomes[i] == 0 ? "failure" : "error";
      double x = others.empty() ? x0 + pw / 2 : xpos(r.values[i][others[0]]);
      x += 3.0 * double(std::min<std::uint64_t>(r.runs[i].replicate, 6)) * (r.runs[i].replicate % 2 ? 1 : -1);
      const svg::Rgb c = svg::outcome_colour(r.outcomes[i] == 1 ? "success" : r.outcomes[i] == 0 ? "fall" : "error");
      o << "<circle cx=\"" << svg::num(x) << "\" cy=\"" << svg::num(ypos(r.values[i][by])) << "\" r=\"3\" fill=\"" << svg::hex(c)
        << "\" stroke=\"#000\" stroke-width=\"0.4\"><title>run " << r.runs[i].run_index << ", round " << r.runs[i].round
        << ": " << outcome << "</title></circle>\n";
    }
    // Axes: ticks at the slices (x) and at 5 values (y).
    for (std::size_t i = 0; i < nslice_x && !others.empty(); ++i) {
      const double v = runner::slice_value(spec.ranges[others[0]], int(i));
      o << "<text x=\"" << svg::num(xpos(v)) << "\" y=\"" << svg::num(mt + ph + 14) << "\" text-anchor=\"middle\" font-size=\"10\">"
        << g4(v) << "</text>\n";
    }
    if (!others.empty())
      o << "<text x=\"" << svg::num(x0 + pw / 2) << "\" y=\"" << svg::num(mt + ph + 32) << "\" text-anchor=\"middle\" font-size=\"12\">"
        << svg::escape(axis_label(d, spec.ranges[others[0]].key)) << "</text>\n";
  }
  for (int i = 0; i <= 4; ++i) {
    const double v = runner::boundary_value(ry, i / 4.0);
    o << "<text x=\"" << svg::num(ml - 6) << "\" y=\"" << svg::num(ypos(v) + 3) << "\" text-anchor=\"end\" font-size=\"10\">"
      << g4(v) << "</text>\n";
  }
  o << "<text transform=\"translate(14," << svg::num(mt + ph / 2) << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">"
    << svg::escape(axis_label(d, a.boundary_axis)) << "</text>\n</svg>\n";
  o << "<p>Black line: the estimated 50 % point per slice; blue band: its 95 % profile-likelihood interval "
       "(noise-free outcomes: the bracket between the last failure and the first success). Between slices the "
       "boundary is drawn straight. Points: the runs (green success, other colours failure); hover for run and round.</p>\n";
  const Table t = boundary_table(r);
  o << "<table class=\"adaptive\"><tr>";
  for (const auto& c : t.columns) o << "<th>" << svg::escape(c) << "</th>";
  o << "</tr>\n";
  for (const auto& row : t.rows) {
    o << "<tr>";
    for (const auto& v : row)
      o << "<td class=\"num\">"
        << (std::holds_alternative<double>(v) ? g4(std::get<double>(v)) : svg::escape(runner::sql_text(v))) << "</td>";
    o << "</tr>\n";
  }
  o << "</table>\n";
  return o.str();
}

}  // namespace hexclimb::analysis
