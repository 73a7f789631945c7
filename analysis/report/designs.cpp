// "Designs": for a sweep with design = true (docs/design-sweeps.md), one row per designed geometry:
// its design's status and static bound μ* (at the torque share it was designed at) beside the
// simulated threshold, the lowest friction at which a run of that geometry succeeds.  A geometry
// without a clean design is marked as such: its runs are unreachable at stage design, an outcome
// of the geometry, not a failure of the dynamics.
#include <cmath>
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

std::string designs_section(const SweepData& d) {
  if (d.designs.empty()) return "";
  std::ostringstream o;
  const std::string fk = d.designs.front().friction_key;
  o << "<h2 id=\"designs\">Designs</h2>\n<p class=\"note\">Each geometry of this sweep (design = true) was designed "
       "before its runs (<code>hexclimb design</code>: the dry run clean, the least static bound at the presses' torque "
       "share). The static bound &mu;* is a lower bound on the friction the designed programme needs"
    << (fk.empty() ? "" : "; the simulated threshold is the lowest " + esc(fk) + " at which a run of the geometry succeeds")
    << ". A geometry with no clean design is an outcome: its runs are <em>unreachable</em> at stage <em>design</em>, not "
       "failures of the dynamics.</p>\n<table class=\"designs\"><tr><th>geometry</th><th>design</th><th>status</th>"
       "<th>static bound &mu;*</th><th>simulated threshold</th><th>runs</th><th>successes</th></tr>\n";
  for (const GeometryDesign& g : d.designs) {
    const bool none = g.status != "clean";
    o << "<tr" << (none ? " class=\"no-design\"" : "") << "><td>" << esc(g.geometry) << "</td><td><code>" << esc(g.digest)
      << "</code></td><td>"
      << (none ? "no design (unreachable at stage design)" + (g.binding.empty() ? "" : ": " + esc(g.binding)) : "clean")
      << "</td><td>"
      << (none ? "–" : std::isfinite(g.mu_star) ? g4(g.mu_star) + " at share " + g4(g.torque_share) : "no friction is enough")
      << "</td><td>" << (none || fk.empty() ? "–" : std::isnan(g.threshold) ? "no success" : g4(g.threshold)) << "</td><td>"
      << g.runs << "</td><td>" << g.successes << "</td></tr>\n";
  }
  o << "</table>\n";
  return o.str();
}

}  // namespace hexclimb::analysis::report_detail
