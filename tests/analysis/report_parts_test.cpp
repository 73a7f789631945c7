// Each part of the report page (analysis/report/*.cpp) rendered on its own from a
// hand-built sweep (no database): a 3 × 2 grid over friction × step length, two runs
// per cell, the runs at friction 0.2 slipping in stage step.2, every run with a static
// bound μ* = 0.4.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include <gtest/gtest.h>

#include "analysis/report.hpp"
#include "tests/analysis/report_cells.hpp"
#include "analysis/report/internal.hpp"

using namespace hexclimb;
using namespace hexclimb::analysis;
using namespace hexclimb::analysis::report_detail;
namespace fs = std::filesystem;

namespace {

const char* kSweep = R"(name = "parts"
scenario = "no_such_dir/walk.toml"
seed = 1
replicates = 2
[grid]
"contact.friction" = [0.2, 0.5, 1.0]
"walk.step_length" = [0.1, 0.3]
)";

std::string run_key(int i) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%040x", 0xabc00 + i);
  return buf;
}

SweepData sweep_data() {
  SweepData d;
  d.db_path = "parts.sqlite";
  d.spec = runner::parse_sweep_text(kSweep, "fixture");
  d.sweep.id = 7;
  d.sweep.name = d.spec.name;
  d.sweep.scenario = d.spec.scenario;
  d.sweep.sweep_text = kSweep;
  d.sweep.git_commit = "0123456789abcdef";
  d.varied = d.spec.varied_keys();
  d.units = {{"contact.friction", "-"}, {"walk.step_length", "m"}};
  d.units_source = "the fixture";
  d.has_statics = true;
  int i = 0;
  for (double x : {0.2, 0.5, 1.0})
    for (double y : {0.1, 0.3})
      for (int k = 0; k < 2; ++k) {
        ReportRun r;
        r.key = run_key(i++);
        r.params = {runner::SqlValue(x), runner::SqlValue(y)};
        r.success = x != 0.2;
        r.outcome = r.success ? "success" : "slip";
        r.failure_stage = r.success ? "" : "step.2";
        r.failure_time_s = r.success ? NAN : 1.0 + k;
        r.static_bound = 0.4;
        r.static_reason = "binding: leg 3 friction";
        d.runs.push_back(r);
      }
  return d;
}

/// The feasibility table of the fixture, binned as feasibility() bins (x slowest).
FeasibilityTable table_of(const SweepData& d) {
  FeasibilityTable t;
  t.x = binning_for(d.spec, "contact.friction");
  t.y = binning_for(d.spec, "walk.step_length");
  for (int bx = 0; bx < t.x.bin_count(); ++bx)
    for (int by = 0; by < t.y.bin_count(); ++by) {
      FeasibilityCell c;
      c.x_bin = bx;
      c.y_bin = by;
      c.x_label = t.x.label(bx);
      c.y_label = t.y.label(by);
      for (const auto& r : d.runs)
        if (t.x.bin_of(r.params[0]) == bx && t.y.bin_of(r.params[1]) == by) {
          ++c.runs;
          c.successes += r.success ? 1 : 0;
        }
      c.success_rate = c.runs ? double(c.successes) / double(c.runs) : 0;
      c.ci95 = wilson_interval(c.successes, c.runs);
      t.cells.push_back(c);
    }
  return t;
}

ReportInput input() {
  ReportInput in;
  in.data = sweep_data();
  in.table = table_of(in.data);
  in.min_runs = 2;
  in.generated_at = "fixed";
  in.generator = "test";
  return in;
}

using test::cells_of;

std::vector<std::string> all_matches(const std::string& s, const std::string& re) {
  std::vector<std::string> out;
  const std::regex r(re);
  for (auto it = std::sregex_iterator(s.begin(), s.end(), r); it != std::sregex_iterator(); ++it) out.push_back((*it)[1]);
  return out;
}

}  // namespace

TEST(ReportFeasibilityMap, HasACellPerGridPointWithItsRate) {
  const ReportInput in = input();
  const auto& t = *in.table;
  const std::string svg = feasibility_map(in.data, t, aggregate(in.data, t), in.min_runs, "feasibility-map");
  const auto cells = cells_of(svg);
  ASSERT_EQ(cells.size(), 6u);
  for (const auto& c : cells) {
    EXPECT_EQ(c.at("n"), "2");
    const bool slips = c.at("x") == "0.2";
    EXPECT_EQ(c.at("k"), slips ? "0" : "2") << c.at("x") << ", " << c.at("y");
    EXPECT_DOUBLE_EQ(std::stod(c.at("rate")), slips ? 0.0 : 1.0);
  }
  // Each cell's text: its rate, then k/n (a <tspan> each).
  EXPECT_EQ(all_matches(svg, "<tspan[^>]*>([^<]*)</tspan>").size(), 12u);
  EXPECT_EQ(all_matches(svg, "<tspan[^>]*>(0/2)</tspan>").size(), 2u);
  EXPECT_EQ(all_matches(svg, "<tspan[^>]*>(100 %)</tspan>").size(), 4u);
}

TEST(ReportFeasibilityMap, TheMapBlockCaptionsTheMapWithItsQuery) {
  const ReportInput in = input();
  const std::optional<std::vector<CellAgg>> agg = aggregate(in.data, *in.table);
  const std::string html = map_block(in, agg, choose_view_links(in.data, in.table, 0));
  EXPECT_EQ(html.rfind("<section id=\"map-block\" data-page-left=\"16\" data-page-top=\"52\">", 0), 0u);
  EXPECT_NE(html.find("id=\"feasibility-map\""), std::string::npos);
  EXPECT_NE(html.find("hexclimb query --db parts.sqlite --feasibility contact.friction walk.step_length --sweep 7"),
            std::string::npos);
  EXPECT_EQ(html.substr(html.size() - 11), "</section>\n");
}

TEST(ReportStaticBound, TheOverlayDrawsTheBoundAtItsFriction) {
  const ReportInput in = input();
  const auto& t = *in.table;
  const auto b = static_bound_overlay(in.data, t);
  ASSERT_TRUE(b.has_value());
  EXPECT_FALSE(b->along_y);  // friction is the x axis: one mark per row
  ASSERT_EQ(b->marks.size(), 2u);
  for (const auto& m : b->marks) {
    EXPECT_EQ(m.kind, svg::BoundMark::Kind::Inside);
    EXPECT_NEAR(m.pos, (0.4 - 0.2) / (0.5 - 0.2), 1e-12);  // between the centres of 0.2 and 0.5
  }
  EXPECT_NE(b->title.find(kLowerBoundText), std::string::npos);
  // Drawn on every map over friction: the line and its marks.
  const std::string svg = feasibility_map(in.data, t, aggregate(in.data, t), in.min_runs, "feasibility-map");
  EXPECT_NE(svg.find("<g class=\"static-bound\" data-axis=\"x\">"), std::string::npos);
  EXPECT_NE(svg.find("class=\"bound-line\""), std::string::npos);
  EXPECT_EQ(all_matches(svg, "data-bound=\"([^\"]*)\""), (std::vector<std::string>{"0.4", "0.4"}));
}

TEST(ReportStaticBound, NoOverlayWithoutBoundsOrWithoutAFrictionAxis) {
  ReportInput in = input();
  in.data.has_statics = false;
  EXPECT_FALSE(static_bound_overlay(in.data, *in.table).has_value());
  in = input();
  for (auto& r : in.data.runs) r.static_bound = NAN;
  EXPECT_FALSE(static_bound_overlay(in.data, *in.table).has_value());
  // A bound that no friction meets is a filled triangle at the edge.
  in = input();
  for (auto& r : in.data.runs) r.static_bound = INFINITY;
  const auto b = static_bound_overlay(in.data, *in.table);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->marks[0].kind, svg::BoundMark::Kind::Infinite);
}

TEST(ReportStageStatics, TheChartAndTableListEveryStageOfTheRun) {
  ReportInput in = input();
  in.stage_statics_key = in.data.runs[0].key;
  in.stage_statics = {{0, "settle", 0.25, 0.1, "leg 1 friction"},
                      {1, "step.1", 0.35, 0.6, "leg 3 friction"},
                      {2, "step.2", INFINITY, 1.1, "leg 4 torque"}};
  const std::string html = stage_statics_section(in, choose_view_links(in.data, in.table, 0));
  EXPECT_NE(html.find("id=\"stage-statics-chart\""), std::string::npos);
  EXPECT_NE(html.find("data-key=\"" + in.data.runs[0].key + "\""), std::string::npos);
  EXPECT_EQ(all_matches(html, "data-stage=\"([^\"]*)\""), (std::vector<std::string>{"settle", "step.1", "step.2"}));
  EXPECT_NE(html.find("data-min-friction=\"inf\""), std::string::npos);
  EXPECT_NE(html.find("this run: contact.friction = 0.2"), std::string::npos);  // the run's friction, a reference line
  EXPECT_NE(html.find("<td>step.2</td><td class=\"num\">∞</td>"), std::string::npos);
  in.stage_statics.clear();
  EXPECT_NE(stage_statics_section(in, choose_view_links(in.data, in.table, 0)).find("id=\"no-stage-statics\""),
            std::string::npos);
}

TEST(ReportFailures, TheFailureSectionListsTheFailingStageAndMode) {
  const ReportInput in = input();
  const std::optional<std::vector<CellAgg>> agg = aggregate(in.data, *in.table);
  const std::string html = failures_section(in, agg);
  EXPECT_EQ(html.rfind("<h2 id=\"why\">Why it fails</h2>", 0), 0u);
  for (const char* id : {"failure-mode-map", "failure-breakdown-map", "failure-stage-map", "failure-stage-chart"})
    EXPECT_NE(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  // The dominant mode and the stage of the cells at friction 0.2, none elsewhere.
  for (const auto& c : cells_of(dominant_mode_map(in.data, *in.table, *agg, in.min_runs)))
    EXPECT_EQ(c.at("mode"), c.at("x") == "0.2" ? "slip" : "");
  for (const auto& c : cells_of(stage_map(in.data, *in.table, *agg, in.min_runs)))
    EXPECT_EQ(c.at("stage"), c.at("x") == "0.2" ? "step.2" : "");
  const std::string chart = stage_chart(in.data);
  EXPECT_NE(chart.find(">step.2<"), std::string::npos);
  EXPECT_NE(chart.find("slip"), std::string::npos);
}

TEST(ReportCosts, ACostMapShowsTheMaximumOverTheSuccessfulRuns) {
  ReportInput in = input();
  in.data.has_slip = true;
  for (std::size_t i = 0; i < in.data.runs.size(); ++i) in.data.runs[i].slip_total_m = 0.01 * double(i % 2 + 1);
  const std::optional<std::vector<CellAgg>> agg = aggregate(in.data, *in.table);
  const std::string html = costs_section(in, agg);
  EXPECT_NE(html.find("id=\"slip-map\""), std::string::npos);
  EXPECT_NE(html.find("The database holds no torque peaks"), std::string::npos);
  for (const auto& c : cells_of(html)) {
    if (c.at("x") == "0.2") EXPECT_EQ(c.at("n-success"), "0");  // only failures: no cost
    else EXPECT_DOUBLE_EQ(std::stod(c.at("max")), 0.02);
  }
}

TEST(ReportOneParameter, AChartPerVariedKeyWithItsBins) {
  const ReportInput in = input();
  const std::string html = one_parameter_section(in.data);
  EXPECT_NE(html.find("id=\"one-param-contact_friction\""), std::string::npos);
  EXPECT_NE(html.find("id=\"one-param-walk_step_length\""), std::string::npos);
  const std::string chart = one_parameter_chart(in.data, "contact.friction");
  EXPECT_EQ(all_matches(chart, "data-value=\"([^\"]*)\""), (std::vector<std::string>{"0.2", "0.5", "1.0"}));
}

TEST(ReportViewLinks, TheLinksPointAtTheViewFilesWrittenAndTheRowsOfTheMap) {
  ReportInput in = input();
  const ViewLinks links = choose_view_links(in.data, in.table, 3);
  ASSERT_EQ(links.render.size(), 3u);
  EXPECT_EQ(links.cells.size(), 6u);
  // Each cell links its earliest failure (at friction 0.2) and its first success.
  for (const auto& c : links.cells) {
    ASSERT_EQ(c.runs, 2u);
    if (c.successes == 0) {
      ASSERT_GE(c.failure, 0);
      EXPECT_EQ(in.data.runs[std::size_t(c.failure)].failure_time_s, 1.0);
      EXPECT_EQ(c.success, -1);
    } else {
      EXPECT_EQ(c.failure, -1);
      EXPECT_GE(c.success, 0);
    }
  }
  // The pre-rendered views, as write_report records them, beside the page.
  const fs::path dir = fs::path(::testing::TempDir()) / "report_parts_views";
  fs::remove_all(dir);
  fs::create_directories(dir / "views");
  for (int i : links.render) {
    const std::string key = in.data.runs[std::size_t(i)].key;
    std::ofstream(dir / "views" / (key + ".html")) << "<!DOCTYPE html>\n";
    in.views[key] = RenderedView{"views/" + key + ".html", true, "", 16};
  }
  in.views_dir = (dir / "views").string();
  const std::string html = views_section(in, links);
  const auto hrefs = all_matches(html, "<a class=\"view-link\" href=\"([^\"]*)\"");
  EXPECT_EQ(std::set<std::string>(hrefs.begin(), hrefs.end()).size(), 3u);
  for (const auto& h : hrefs) EXPECT_TRUE(fs::exists(dir / h)) << h;
  // The others give the command that writes their view into the same folder.
  const auto commands = all_matches(html, "<code class=\"view-command\" data-key=\"([0-9a-f]+)\">");
  EXPECT_FALSE(commands.empty());
  for (const auto& k : commands) {
    EXPECT_EQ(in.views.count(k), 0u);
    EXPECT_NE(html.find("--view " + (dir / "views" / (k + ".html")).string()), std::string::npos) << k;
  }
  // Every map cell's link has its row in the views table.
  const std::string page = render_report_html(in);
  const auto anchors = all_matches(page, "href=\"#(views-cell-[0-9]+-[0-9]+)\"");
  EXPECT_EQ(anchors.size(), 6u);
  for (const auto& a : anchors) EXPECT_NE(page.find("<tr id=\"" + a + "\""), std::string::npos) << a;
}

TEST(ReportPage, TheFrameHoldsTheSectionsInOrder) {
  const std::string head = page_head("sweep <a & b>");
  EXPECT_EQ(head.rfind("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n", 0), 0u);
  EXPECT_NE(head.find("<title>sweep &lt;a &amp; b&gt;</title>"), std::string::npos);
  // The CSS places the map where the page's data-page-* attributes say (the browser test reads them).
  EXPECT_NE(head.find("header.top{height:" + std::to_string(kHeaderHeightPx) + "px;padding:0 " +
                      std::to_string(kPagePadPx) + "px;"),
            std::string::npos);
  EXPECT_EQ(head.substr(head.size() - 24), "</style>\n</head>\n<body>\n");
  const ReportInput in = input();
  const std::string page = render_report_html(in);
  EXPECT_EQ(page.rfind(page_head("hexclimb report — parts"), 0), 0u);
  std::size_t at = 0;
  for (const char* part : {"<header class=\"top\">", "<section id=\"map-block\"", "<main>", "id=\"statics\"",
                           "id=\"summary\"", "id=\"why\"", "id=\"costs\"", "id=\"one-parameter\"", "id=\"views\"",
                           "id=\"reproduce\"", "id=\"notes\"", "Generated fixed by test.", "</main>\n</body>\n</html>\n"}) {
    const std::size_t p = page.find(part, at);
    ASSERT_NE(p, std::string::npos) << part << " missing or out of order";
    at = p;
  }
  EXPECT_EQ(page.substr(page.size() - 24), "</main>\n</body>\n</html>\n");
}

// The variants section (pole_ledge maps): absent where no run names a variant; else a map with the
// variant most of each cell's runs ran, and per variant and x value its runs, successes and the lowest
// y with a success.
TEST(ReportVariants, AMapOfVariantsShowsEachCellsVariantAndItsLowestSucceedingY) {
  ReportInput in = input();
  EXPECT_EQ(variants_section(in, aggregate(in.data, *in.table)), "");
  for (ReportRun& r : in.data.runs) r.variant = as_real(r.params[0]) < 0.6 ? "tilt" : "side";
  in.data.has_variants = true;
  const std::optional<std::vector<CellAgg>> agg = aggregate(in.data, *in.table);
  const std::string html = variants_section(in, agg);
  EXPECT_EQ(html.rfind("<h2 id=\"variants\">Variants</h2>", 0), 0u);
  const auto cells = cells_of(html.substr(0, html.find("</svg>") + 6));
  ASSERT_EQ(cells.size(), 6u);
  for (const auto& c : cells) EXPECT_EQ(c.at("variant"), std::stod(c.at("x")) < 0.6 ? "tilt" : "side") << c.at("x");
  // friction 0.2 (tilt) never succeeds, 0.5 (tilt) and 1.0 (side) from step length 0.1.
  EXPECT_NE(html.find("<tr data-variant=\"tilt\" data-x=\"0.2\"><td>tilt</td><td class=\"num\">0.2</td><td class=\"num\">4</td>"
                      "<td class=\"num\">0</td><td class=\"num\">–</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr data-variant=\"tilt\" data-x=\"0.5\"><td>tilt</td><td class=\"num\">0.5</td><td class=\"num\">4</td>"
                      "<td class=\"num\">4</td><td class=\"num\">0.1</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("data-variant=\"side\" data-x=\"1.0\""), std::string::npos) << html;
}

// The feasibility map outlines each variant's region (the cells it ran in) on the cell edges, in the
// variant's colour, and lists each in its legend; a map without variants has none.
TEST(ReportVariants, TheFeasibilityMapOutlinesEachVariantsRegionAndNamesItInTheLegend) {
  ReportInput in = input();
  const std::string plain = feasibility_map(in.data, *in.table, aggregate(in.data, *in.table), in.min_runs, "feasibility-map");
  EXPECT_EQ(plain.find("class=\"region\""), std::string::npos);
  EXPECT_EQ(plain.find("data-entry=\"region\""), std::string::npos);
  for (ReportRun& r : in.data.runs) r.variant = as_real(r.params[0]) < 0.6 ? "tilt" : "side";
  in.data.has_variants = true;
  const std::string svg = feasibility_map(in.data, *in.table, aggregate(in.data, *in.table), in.min_runs, "feasibility-map");
  // tilt ran in the 2 x 2 cells at x 0.2 and 0.5: 8 edges; side in the 1 x 2 at 1.0: 6 edges.
  for (const auto& [name, edges] : std::vector<std::pair<std::string, std::size_t>>{{"variant tilt", 8}, {"variant side", 6}}) {
    const std::size_t g = svg.find("<g class=\"region\" data-region=\"" + name + "\"");
    ASSERT_NE(g, std::string::npos) << name;
    const std::size_t d0 = svg.find("class=\"region-line\" d=\"", g);
    ASSERT_NE(d0, std::string::npos) << name;
    const std::string d = svg.substr(d0, svg.find('"', d0 + 24) - d0);
    EXPECT_EQ(std::size_t(std::count(d.begin(), d.end(), 'M')), edges) << name << ": " << d;
  }
  EXPECT_NE(svg.find("stroke=\"" + svg::hex(variant_colour("tilt")) + "\" stroke-width=\"2.5\""), std::string::npos);
  EXPECT_EQ(all_matches(svg, "data-entry=\"(region)\"").size(), 2u);
  EXPECT_NE(svg.find(">variant tilt</text>"), std::string::npos);
}
