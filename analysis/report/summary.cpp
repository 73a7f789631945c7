// The sweep's facts (summary table, varied parameters), how to reproduce it (commands,
// sweep file, executions) and the notes on how to read the page.
#include <cmath>
#include <map>
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

namespace {

std::string kv_row(const std::string& k, const std::string& v_html) {
  return "<tr><th>" + esc(k) + "</th><td>" + v_html + "</td></tr>\n";
}

}  // namespace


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

std::string sweep_facts_table(const SweepData& d, const std::string& id_prefix) {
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

}  // namespace hexclimb::analysis::report_detail
