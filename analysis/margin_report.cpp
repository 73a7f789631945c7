#include "analysis/margin_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "analysis/feasibility.hpp"
#include "analysis/svg.hpp"

namespace hexclimb::analysis {

namespace {

bool has_table(runner::Db& db, const char* name) {
  return db.scalar_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?1", {std::string(name)}) > 0;
}

std::string g4(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

struct Margin {
  std::string stage, status, failure_mode, failure_stage;
  double value = NAN, tolerance = NAN;
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

/// A run's margin: the smallest value over its stages with a margin ("margin" rows); NaN if none.
double run_margin(const std::vector<Margin>& ms, bool smaller_is_worse, std::string* weakest) {
  double best = NAN;
  for (const auto& m : ms)
    if (m.status == "margin" && std::isfinite(m.value) &&
        (!std::isfinite(best) || (smaller_is_worse ? m.value < best : m.value > best))) {
      best = m.value;
      if (weakest) *weakest = m.stage;
    }
  return best;
}

std::string cell_style(double t) {
  const svg::Rgb c = svg::viridis(t);
  return "background:" + svg::hex(c) + ";color:" + (svg::luminance(c) > 0.35 ? "#000" : "#fff");
}

}  // namespace

bool is_margin_sweep(runner::Db& db, std::int64_t sweep) {
  return has_table(db, "margin_sweeps") && db.scalar_int("SELECT count(*) FROM margin_sweeps WHERE sweep = ?1", {sweep}) > 0;
}

std::string margins_section(runner::Db& db, const SweepData& d, const std::string& x_key, const std::string& y_key) {
  if (!has_table(db, "margins")) return "";
  const auto sweeps = db.rows("SELECT sweep, kind, options FROM margin_sweeps WHERE parent_sweep = ?1 ORDER BY sweep",
                              {d.sweep.id});
  if (sweeps.empty()) return "";
  std::map<std::string, const ReportRun*> run_of;
  for (const auto& r : d.runs) run_of[r.key] = &r;
  std::ostringstream o;
  o << "<h2 id=\"margins\">Margins: how far each success is from failing</h2>\n<p class=\"note\">From "
       "<code>hexclimb margin</code>: the smallest perturbation that makes a successful run fail, by bisection "
       "(value ± tolerance brackets the threshold). friction and umax: the factor on k<sub>f</sub> or U<sub>max</sub> "
       "below which the run fails (smaller is more robust); push: the horizontal force on the body in m·g, worst "
       "direction (larger is more robust); noise: σ of the encoder-angle noise in rad (larger is more robust).</p>\n";
  for (const auto& sw : sweeps) {
    const std::int64_t ms = std::get<std::int64_t>(sw[0]);
    const std::string kind = std::get<std::string>(sw[1]);
    const bool factor = kind == "friction" || kind == "umax";  // a factor: the smaller, the more robust
    std::map<std::string, std::vector<Margin>> by_run;
    std::vector<std::string> order;
    std::string unit;
    for (const auto& r : db.rows("SELECT key, stage, status, value, tolerance, coalesce(failure_mode, ''), "
                                 "coalesce(failure_stage, ''), unit FROM margins WHERE margin_sweep = ?1 ORDER BY position",
                                 {ms})) {
      const std::string key = std::get<std::string>(r[0]);
      if (!by_run.count(key)) order.push_back(key);
      Margin m{std::get<std::string>(r[1]), std::get<std::string>(r[2]), std::get<std::string>(r[5]),
               std::get<std::string>(r[6])};
      if (std::holds_alternative<double>(r[3])) m.value = std::get<double>(r[3]);
      if (std::holds_alternative<double>(r[4])) m.tolerance = std::get<double>(r[4]);
      unit = std::get<std::string>(r[7]);
      by_run[key].push_back(m);
    }
    o << "<h3>" << svg::escape(kind) << " margin (margin sweep " << ms << ")</h3>\n<details><summary>options</summary><pre>"
      << svg::escape(std::get<std::string>(sw[2])) << "</pre></details>\n";

    // The map: median per cell of the feasibility map's axes.
    const auto xi = std::find(d.varied.begin(), d.varied.end(), x_key), yi = std::find(d.varied.begin(), d.varied.end(), y_key);
    if (!x_key.empty() && xi != d.varied.end() && yi != d.varied.end()) {
      const AxisBinning bx = binning_for(d.spec, x_key), by = binning_for(d.spec, y_key);
      std::map<std::pair<int, int>, std::vector<double>> cell;
      std::map<std::pair<int, int>, int> other;
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& key : order) {
        auto it = run_of.find(key);
        if (it == run_of.end()) continue;
        const ReportRun& r = *it->second;
        const std::pair<int, int> c{bx.bin_of(r.params[std::size_t(xi - d.varied.begin())]),
                                    by.bin_of(r.params[std::size_t(yi - d.varied.begin())])};
        const double v = run_margin(by_run[key], factor, nullptr);
        if (std::isfinite(v)) cell[c].push_back(v);
        else ++other[c];
      }
      for (const auto& [c, v] : cell) {
        lo = std::min(lo, median(v));
        hi = std::max(hi, median(v));
      }
      o << "<table class=\"margin-map\" data-kind=\"" << kind << "\"><caption>median " << svg::escape(kind) << " margin ["
        << svg::escape(unit) << "] per cell over its successful runs (n: runs with a margin; + others)</caption>\n<tr><th>"
        << svg::escape(y_key) << " \\ " << svg::escape(x_key) << "</th>";
      for (int i = 0; i < bx.bin_count(); ++i) o << "<th>" << svg::escape(bx.label(i)) << "</th>";
      o << "</tr>\n";
      for (int j = by.bin_count() - 1; j >= 0; --j) {
        o << "<tr><th>" << svg::escape(by.label(j)) << "</th>";
        for (int i = 0; i < bx.bin_count(); ++i) {
          auto it = cell.find({i, j});
          const int others = other.count({i, j}) ? other[{i, j}] : 0;
          if (it == cell.end()) {
            o << "<td class=\"empty\">" << (others ? "+" + std::to_string(others) : "") << "</td>";
            continue;
          }
          const double m = median(it->second);
          double t = hi > lo ? (m - lo) / (hi - lo) : 0.5;
          if (factor) t = 1 - t;  // the brighter, the more robust
          o << "<td style=\"" << cell_style(t) << "\" title=\"median of " << it->second.size() << " run(s)\">" << g4(m)
            << "<br><small>n " << it->second.size() << (others ? " +" + std::to_string(others) : "") << "</small></td>";
        }
        o << "</tr>\n";
      }
      o << "</table>\n";
    }

    // Per run: every stage's margin, the weakest marked.
    o << "<table class=\"margin-runs\" data-kind=\"" << kind << "\"><tr><th>run</th><th>stage</th><th>status</th><th>value ["
      << svg::escape(unit) << "]</th><th>±</th><th>failure at the bracket</th></tr>\n";
    for (const auto& key : order) {
      std::string weakest;
      run_margin(by_run[key], factor, &weakest);
      for (const auto& m : by_run[key]) {
        const bool w = by_run[key].size() > 1 && m.stage == weakest;
        o << "<tr" << (w ? " class=\"weakest\"" : "") << "><td><code>" << key.substr(0, 12) << "</code></td><td>"
          << svg::escape(m.stage.empty() ? "(whole run)" : m.stage) << (w ? " <b>weakest</b>" : "") << "</td><td>"
          << svg::escape(m.status) << "</td><td>" << (std::isfinite(m.value) ? g4(m.value) : "–") << "</td><td>"
          << (std::isfinite(m.tolerance) ? g4(m.tolerance) : "–") << "</td><td>"
          << svg::escape(m.failure_mode.empty() ? "" : m.failure_mode + " in " + m.failure_stage) << "</td></tr>\n";
      }
    }
    o << "</table>\n";
  }
  return o.str();
}

}  // namespace hexclimb::analysis
