// The page's frame: the HTML skeleton and its CSS, the header line, and the order of the
// sections of the report page (render_report_html).
#include <sstream>

#include "analysis/adaptive_report.hpp"
#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

namespace {

const char* kCss = R"CSS(
*{box-sizing:border-box}
body{margin:0;font:14px/1.45 "DejaVu Sans","Liberation Sans",Arial,Helvetica,sans-serif;color:#111;background:#fff}
header.top{height:44px;padding:0 16px;overflow:hidden;white-space:nowrap;display:flex;align-items:center;gap:18px;
  background:#f3f3f3;border-bottom:1px solid #bbb}
header.top h1{font-size:17px;margin:0}
header.top .facts{color:#333;font-size:13px}
#map-block{margin:0;padding:8px 16px 0 16px}
#map-block svg{display:block}
main{padding:0 16px 32px 16px;max-width:1200px}
h2{font-size:18px;margin:28px 0 8px 0;border-bottom:1px solid #ccc;padding-bottom:2px}
h3{font-size:15px;margin:18px 0 6px 0}
p.caption,p.note{margin:4px 0 10px 0;max-width:900px;color:#222}
.row{display:flex;flex-wrap:wrap;gap:18px;align-items:flex-start}
figure{margin:0}
figcaption{font-size:13px;margin:2px 0 0 0}
svg text{font-family:"DejaVu Sans","Liberation Sans",Arial,Helvetica,sans-serif}
svg .tick{font-size:11px;fill:#222}
svg .axis-title{font-size:13px;fill:#000}
svg .legend-title{font-size:12px;font-weight:bold;fill:#000}
svg .cell-text{font-size:10px;fill:#000}
svg .cell-text.on-dark{fill:#fff}
svg rect.cell:hover{stroke:#000;stroke-width:2}
table.facts{border-collapse:collapse;font-size:13px}
table.facts td,table.facts th{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}
table.facts th{background:#f3f3f3}
table.facts td.num{text-align:right;font-variant-numeric:tabular-nums}
pre{background:#f6f6f6;border:1px solid #ddd;padding:8px;overflow:auto;font-size:12px;max-width:1000px}
code{font-size:12px}
.warn{color:#7a3d00}
@media print{header.top{background:none} svg rect.cell:hover{stroke:none}}
)CSS";

}  // namespace

std::string page_head(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
         "<meta name=\"generator\" content=\"hexclimb report\">\n<title>" +
         esc(title) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n";
}

}  // namespace hexclimb::analysis::report_detail

namespace hexclimb::analysis {

using namespace report_detail;

std::string render_report_html(const ReportInput& in) {
  const SweepData& d = in.data;
  const std::uint64_t n = d.runs.size(), k = count_success(d.runs);
  std::ostringstream o;
  o << page_head("hexclimb report — " + d.sweep.name);
  o << "<header class=\"top\"><h1>Feasibility report — sweep " << esc(d.sweep.name) << "</h1><span class=\"facts\">"
    << n << " runs, " << (n ? pct(double(k) / double(n)) : std::string("–")) << " success · "
    << esc(d.sweep.scenario) << " · " << esc(d.sweep.git_commit.substr(0, 12)) << "</span></header>\n";

  std::optional<std::vector<CellAgg>> agg;
  if (in.table) agg = aggregate(d, *in.table);
  const ViewLinks links = choose_view_links(d, in.table, in.view_limit);
  o << map_block(in, agg, links);
  o << "<main>\n";
  o << sampled_runs_section(in);

  o << stage_statics_section(in, links);
  o << "<h2 id=\"summary\">Summary</h2>\n" << sweep_facts_table(d);

  o << designs_section(d);  // sweeps with design = true only
  o << variants_section(in, agg);
  o << failures_section(in, agg);
  o << costs_section(in, agg);
  o << one_parameter_section(d);

  o << views_section(in, links);
  o << adaptive_section(d);  // adaptive sweeps only (analysis/adaptive_report.cpp)
  o << in.margins_html;
  o << reproduce_section(d);
  o << method_notes(d, in.table, in.min_runs);
  o << "<p class=\"note\">Generated " << esc(in.generated_at) << " by " << esc(in.generator) << ".</p>\n";
  o << "</main>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace hexclimb::analysis
