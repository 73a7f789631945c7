// The per-stage charts of the static bound: μ* of each stage of one run (table
// stage_statics) as a bar chart against the run's friction, and its table.
#include <cmath>
#include <limits>
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

namespace {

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

}  // namespace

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

}  // namespace hexclimb::analysis::report_detail

namespace hexclimb::analysis {

using namespace report_detail;

std::vector<StageStaticsRow> load_stage_statics(runner::Db& db, const std::string& key) {
  std::vector<StageStaticsRow> out;
  if (db.rows("SELECT 1 FROM sqlite_master WHERE type IN ('table', 'view') AND name = 'stage_statics'").empty()) return out;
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

}  // namespace hexclimb::analysis
