// The report generator on small hand-made result databases (runner schema, made
// with the runner's own store functions): cells and counts equal feasibility(),
// failure and cost maps, continuous samplers, comparison, and bad input.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include <cstdio>

#include "analysis/feasibility.hpp"
#include "analysis/report.hpp"
#include "tests/analysis/report_cells.hpp"
#include "experiments/runner/record.hpp"
#include "experiments/runner/store.hpp"

using namespace hexclimb;
using namespace hexclimb::analysis;
namespace fs = std::filesystem;

namespace {

struct FakeRun {
  FakeRun(double x_, double y_) : x(x_), y(y_) {}
  double x, y;
  std::string status = "done";  // done | error | aborted
  bool success = true;
  std::string mode, stage;
  double fail_t = 0;
  double slip_m = 0.01;
  double torque_norm[3] = {0.2, 0.4, 0.3};
  double bound = NAN;          // runs.static_min_friction (NaN: NULL)
  std::string reason;          // runs.static_reason ("" : NULL)
};

const char* kGridSweep = R"(name = "fx_grid"
scenario = "no_such_dir/walk.toml"
seed = 1
replicates = 3
[grid]
"contact.friction" = [0.2, 0.5, 1.0]
"walk.step_length" = [0.1, 0.3]
)";

const char* kSobolSweep = R"(name = "fx_sobol"
scenario = "no_such_dir/walk.toml"
seed = 1
[sample]
method = "sobol"
count = 8
[sample.ranges]
"contact.friction" = { lo = 0.1, hi = 1.0, bins = 3 }
"walk.step_length" = { lo = 0.1, hi = 0.4, bins = 2 }
)";

const char* kOneKeySweep = R"(name = "fx_one"
scenario = "no_such_dir/walk.toml"
seed = 1
[grid]
"contact.friction" = [0.2, 0.5]
)";

/// Adds a sweep and its runs to a database, as the runner would store them.
std::int64_t add_sweep(runner::Db& db, const std::string& text, const std::vector<FakeRun>& runs,
                       const std::string& name_override = "") {
  const auto spec = runner::parse_sweep_text(text, "fixture");
  runner::SweepRow row;
  row.name = name_override.empty() ? spec.name : name_override;
  row.sweep_path = "fixture.toml";
  row.base_dir = ::testing::TempDir();
  row.sweep_text = text;
  row.sweep_hash = "0";
  row.scenario = spec.scenario;
  row.scenario_hash = "0";
  row.code_version = "test";
  row.git_commit = "0123456789abcdef";
  row.source_hash = row.hexclimb_version = row.compiler = row.flags = row.host = "test";
  row.threads = 1;
  row.total_runs = std::int64_t(runs.size());
  row.created_at = "2026-01-01T00:00:00.000Z";
  const std::int64_t id = runner::insert_sweep(db, row);
  runner::mark_sweep_finished(db, id, "2026-01-01T00:01:30.000Z");
  const auto cols = runner::run_columns(db);
  for (const std::string c : {"p_contact_friction", "p_walk_step_length", "slip_total_m", "saturation_s_total"})
    if (std::find(cols.begin(), cols.end(), c) == cols.end()) db.exec("ALTER TABLE runs ADD COLUMN " + c + " REAL");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const FakeRun& r = runs[i];
    const std::string key = row.name + "-" + std::to_string(id) + "-" + std::to_string(i);
    runner::Stmt s = db.prepare(
        "INSERT INTO runs (key, sweep, run_index, point, replicate, scenario, seed, overrides, status, success, "
        "failure_mode, failure_stage, failure_time_s, wall_time_s, digest, finished_at, p_contact_friction, "
        "p_walk_step_length, slip_total_m, saturation_s_total, static_min_friction, static_reason) VALUES (?1, ?2, "
        "?3, ?3, 0, 'walk', 0, '', ?4, ?5, ?6, ?7, ?8, 0.5, 'd', 'now', ?9, ?10, ?11, 0.0, ?12, ?13)");
    s.bind(1, key).bind(2, id).bind(3, std::int64_t(i)).bind(4, r.status);
    s.bind(5, r.status == "done" ? runner::SqlValue(std::int64_t(r.success)) : runner::SqlValue{});
    s.bind(6, r.success ? runner::SqlValue{} : runner::SqlValue(r.mode));
    s.bind(7, r.success ? runner::SqlValue{} : runner::SqlValue(r.stage));
    s.bind(8, r.success ? runner::SqlValue{} : runner::SqlValue(r.fail_t));
    s.bind(9, r.x).bind(10, r.y).bind(11, r.slip_m);
    s.bind(12, std::isnan(r.bound) ? runner::SqlValue{} : runner::SqlValue(r.bound));
    s.bind(13, r.reason.empty() ? runner::SqlValue{} : runner::SqlValue(r.reason));
    s.run();
    runner::Stmt m = db.prepare("INSERT INTO sweep_runs (sweep, run_index, key) VALUES (?1, ?2, ?3)");
    m.bind(1, id).bind(2, std::int64_t(i)).bind(3, key).run();
    for (int j = 0; j < 18; ++j) {
      runner::Stmt t = db.prepare("INSERT INTO torque_peaks (key, joint, peak_nm, peak_norm, saturation_s) "
                                  "VALUES (?1, ?2, ?3, ?4, 0.0)");
      const double norm = r.torque_norm[j % 3] * (j / 3 == 2 ? 1.0 : 0.5);  // leg 3 holds the class peak
      t.bind(1, key).bind(2, std::int64_t(j)).bind(3, norm * 60).bind(4, norm).run();
    }
  }
  return id;
}

std::string fresh_db(const std::string& name) {
  const std::string path = ::testing::TempDir() + "report_" + name + ".sqlite";
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix);
  return path;
}

/// 3 × 2 grid, 3 runs per cell except (1.0, 0.3) with 1 run; friction 0.2 slips, (0.5, 0.3) falls once;
/// plus one aborted run that must never count.
std::vector<FakeRun> grid_runs() {
  std::vector<FakeRun> v;
  for (double x : {0.2, 0.5, 1.0})
    for (double y : {0.1, 0.3}) {
      const int n = (x == 1.0 && y == 0.3) ? 1 : 3;
      for (int k = 0; k < n; ++k) {
        FakeRun r{x, y};
        if (x == 0.2) {
          r.success = false;
          r.mode = "slip";
          r.stage = k == 0 ? "step.2" : "step.1";
          r.fail_t = k == 0 ? 1.2 : 0.6;
        } else if (x == 0.5 && y == 0.3 && k == 0) {
          r.success = false;
          r.mode = "fall";
          r.stage = "step.3";
          r.fail_t = 1.8;
        }
        r.torque_norm[1] = 0.3 + x * y;
        v.push_back(r);
      }
    }
  FakeRun aborted{0.5, 0.1};
  aborted.status = "aborted";
  aborted.success = false;
  v.push_back(aborted);
  FakeRun error{1.0, 0.1};
  error.status = "error";
  error.success = false;
  v.push_back(error);
  return v;
}

std::string svg_by_id(const std::string& html, const std::string& id) {
  const auto p = html.find("<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" + id + "\"");
  if (p == std::string::npos) return "";
  return html.substr(p, html.find("</svg>", p) - p);
}

using test::cells_of;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

ReportInput input_for(runner::Db& db, std::int64_t sweep, const std::string& x, const std::string& y) {
  ReportInput in;
  in.data = load_sweep_data(db, *runner::sweep_by_id(db, sweep));
  if (!x.empty()) in.table = feasibility(db, sweep, x, y);
  in.generated_at = "fixed";
  in.generator = "test";
  return in;
}

}  // namespace

TEST(Report, FeasibilityMapCellsEqualTheFeasibilityTable) {
  const std::string path = fresh_db("grid");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kGridSweep, grid_runs());
  const ReportInput in = input_for(db, id, "contact.friction", "walk.step_length");
  const std::string html = render_report_html(in);
  EXPECT_EQ(count(html, "id=\"feasibility-map\""), 1u);
  const auto cells = cells_of(svg_by_id(html, "feasibility-map"));
  const FeasibilityTable t = feasibility(db, id, "contact.friction", "walk.step_length");
  ASSERT_EQ(cells.size(), 6u);
  ASSERT_EQ(t.cells.size(), 6u);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(cells[i].at("x"), t.cells[i].x_label);
    EXPECT_EQ(cells[i].at("y"), t.cells[i].y_label);
    EXPECT_EQ(cells[i].at("n"), std::to_string(t.cells[i].runs));
    EXPECT_EQ(cells[i].at("k"), std::to_string(t.cells[i].successes));
    EXPECT_EQ(std::stod(cells[i].at("rate")), t.cells[i].success_rate);
    EXPECT_EQ(std::stod(cells[i].at("ci-lo")), t.cells[i].ci95.lo);
  }
  // The aborted run never counts; the error run counts as a failure: (1.0, 0.1) has 3 done + 1 error.
  EXPECT_EQ(cells[0].at("n"), "3");
  EXPECT_EQ(std::stod(cells[0].at("rate")), 0.0);
  EXPECT_EQ(cells[2].at("n"), "3");
  EXPECT_EQ(cells[4].at("n"), "4");
  EXPECT_EQ(cells[4].at("k"), "3");
  // Too few runs: (1.0, 0.3) holds one run < 3.
  EXPECT_EQ(cells[5].at("few"), "1");
  EXPECT_EQ(cells[0].at("few"), "0");
  EXPECT_EQ(count(svg_by_id(html, "feasibility-map"), "few-runs"), 1u);
  // The 50 % line separates friction 0.2 from the rest.
  EXPECT_NE(svg_by_id(html, "feasibility-map").find("contour-line"), std::string::npos);
  EXPECT_EQ(html.find("id=\"runs-scatter\""), std::string::npos);  // grids need no scatter
  // Summary block.
  EXPECT_NE(html.find("<span id=\"summary-runs\">17</span>"), std::string::npos);
  EXPECT_NE(html.find("data-k=\"9\" data-n=\"17\""), std::string::npos);
  EXPECT_NE(html.find("0123456789abcdef"), std::string::npos);
  EXPECT_NE(html.find("replicates = 3"), std::string::npos);  // the sweep file text
  EXPECT_NE(html.find("90.0 s from creation to finish"), std::string::npos);
  // Axis titles carry units (the scenario is missing here, so from the known-unit table).
  EXPECT_NE(html.find("contact.friction [–]"), std::string::npos);
  EXPECT_NE(html.find("walk.step_length [m]"), std::string::npos);
}

TEST(Report, FailureAndCostMapsReadTheRunsOfEachCell) {
  const std::string path = fresh_db("grid2");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kGridSweep, grid_runs());
  const std::string html = render_report_html(input_for(db, id, "contact.friction", "walk.step_length"));
  const auto modes = cells_of(svg_by_id(html, "failure-mode-map"));
  ASSERT_EQ(modes.size(), 6u);
  EXPECT_EQ(modes[0].at("mode"), "slip");
  EXPECT_EQ(modes[1].at("mode"), "slip");
  EXPECT_EQ(modes[2].at("mode"), "");
  EXPECT_EQ(modes[3].at("mode"), "fall");
  EXPECT_EQ(modes[4].at("mode"), "error");
  const auto stages = cells_of(svg_by_id(html, "failure-stage-map"));
  EXPECT_EQ(stages[0].at("stage"), "step.1");  // two of three first failures in step.1
  EXPECT_EQ(stages[3].at("stage"), "step.3");
  // Stage chart lists stages by earliest failure time: step.1 (0.6 s) before step.2 (1.2 s) before step.3.
  const std::string chart = svg_by_id(html, "failure-stage-chart");
  ASSERT_FALSE(chart.empty());
  EXPECT_LT(chart.find(">step.1<"), chart.find(">step.2<"));
  EXPECT_LT(chart.find(">step.2<"), chart.find(">step.3<"));
  // β torque: max over the successful runs of the cell of max over its joints = 0.3 + x·y.
  const auto beta = cells_of(svg_by_id(html, "torque-beta-map"));
  ASSERT_EQ(beta.size(), 6u);
  EXPECT_EQ(beta[0].at("max"), "");  // friction 0.2: no successful run
  EXPECT_DOUBLE_EQ(std::stod(beta[2].at("max")), 0.3 + 0.5 * 0.1);
  EXPECT_EQ(beta[3].at("n-success"), "2");
  EXPECT_FALSE(svg_by_id(html, "torque-alpha-map").empty());
  EXPECT_FALSE(svg_by_id(html, "torque-gamma-map").empty());
  EXPECT_FALSE(svg_by_id(html, "slip-map").empty());
  EXPECT_FALSE(svg_by_id(html, "saturation-map").empty());
  // One-parameter views with Wilson intervals for each varied key.
  const std::string one = svg_by_id(html, "one-param-contact_friction");
  ASSERT_FALSE(one.empty());
  EXPECT_NE(one.find("data-value=\"0.2\" data-n=\"6\" data-k=\"0\""), std::string::npos);
  EXPECT_FALSE(svg_by_id(html, "one-param-walk_step_length").empty());
}

TEST(Report, IsAPureFunctionOfItsInput) {
  const std::string path = fresh_db("pure");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kGridSweep, grid_runs());
  const auto in = input_for(db, id, "contact.friction", "walk.step_length");
  EXPECT_EQ(render_report_html(in), render_report_html(in));
}

TEST(Report, ContinuousSamplerIsBinnedByTheDeclaredRanges) {
  const std::string path = fresh_db("sobol");
  runner::Db db = runner::open_store_for_writing(path);
  // Bins: friction [0.1, 0.4) [0.4, 0.7) [0.7, 1.0); step length [0.1, 0.25) [0.25, 0.4).
  std::vector<FakeRun> runs{{0.15, 0.12}, {0.35, 0.2}, {0.5, 0.3}, {0.95, 0.39}, {0.72, 0.26}};
  runs[0].success = false;
  runs[0].mode = "slip";
  runs[0].stage = "step.1";
  const auto id = add_sweep(db, kSobolSweep, runs);
  const std::string html = render_report_html(input_for(db, id, "contact.friction", "walk.step_length"));
  const auto cells = cells_of(svg_by_id(html, "feasibility-map"));
  ASSERT_EQ(cells.size(), 6u);
  EXPECT_EQ(cells[0].at("x"), "[0.1, 0.4)");
  EXPECT_EQ(cells[0].at("y"), "[0.1, 0.25)");
  EXPECT_EQ(cells[0].at("n"), "2");
  EXPECT_EQ(cells[0].at("k"), "1");
  EXPECT_EQ(cells[3].at("n"), "1");  // [0.4, 0.7) × [0.25, 0.4)
  EXPECT_EQ(cells[5].at("n"), "2");
  EXPECT_EQ(cells[1].at("n"), "0");
  EXPECT_EQ(cells[1].at("rate"), "");
  // And every run as a point at its sampled values, failures apart from successes.
  const std::string sc = svg_by_id(html, "runs-scatter");
  EXPECT_EQ(count(sc, "<g class=\"run\""), 5u);
  EXPECT_EQ(count(sc, "data-outcome=\"slip\""), 1u);
}

TEST(Report, SingleVariedKeyGivesNoMapButTheOneParameterView) {
  const std::string path = fresh_db("one");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kOneKeySweep, {{0.2, 0.25}, {0.5, 0.25}});
  const std::string html = render_report_html(input_for(db, id, "", ""));
  EXPECT_EQ(html.find("id=\"feasibility-map\""), std::string::npos);
  EXPECT_NE(html.find("id=\"no-map\""), std::string::npos);
  EXPECT_FALSE(svg_by_id(html, "one-param-contact_friction").empty());
}

TEST(Report, CompareShowsTheDifferenceOfRatesPerCell) {
  const std::string path = fresh_db("compare");
  runner::Db db = runner::open_store_for_writing(path);
  const auto ia = add_sweep(db, kGridSweep, grid_runs(), "A");
  auto better = grid_runs();
  for (auto& r : better)
    if (r.x == 0.2 && r.y == 0.1) r.success = true;  // B fixes one cell
  const auto ib = add_sweep(db, kGridSweep, better, "B");
  CompareInput in;
  in.a = load_sweep_data(db, *runner::sweep_by_id(db, ia));
  in.b = load_sweep_data(db, *runner::sweep_by_id(db, ib));
  in.ta = feasibility(db, ia, "contact.friction", "walk.step_length");
  in.tb = feasibility(db, ib, "contact.friction", "walk.step_length");
  const std::string html = render_compare_html(in);
  const auto cells = cells_of(svg_by_id(html, "difference-map"));
  ASSERT_EQ(cells.size(), 6u);
  EXPECT_EQ(std::stod(cells[0].at("diff")), 1.0);
  EXPECT_EQ(cells[0].at("clear"), "0");  // 0/3 vs 3/3: Wilson [0, 56.1 %] and [43.9 %, 100 %] still overlap
  EXPECT_EQ(std::stod(cells[1].at("diff")), 0.0);
  EXPECT_EQ(std::stod(cells[2].at("diff")), 0.0);
  EXPECT_NE(svg_by_id(html, "feasibility-map-a").find("data-n=\"3\""), std::string::npos);
  // Sweeps with different cells are refused, naming both.
  std::string other = kGridSweep;
  other.replace(other.find("[0.2, 0.5, 1.0]"), 15, "[0.2, 0.5]");
  std::vector<FakeRun> few;
  for (const auto& r : grid_runs())
    if (r.x != 1.0) few.push_back(r);
  const auto ic = add_sweep(db, other, few, "C");
  in.b = load_sweep_data(db, *runner::sweep_by_id(db, ic));
  in.tb = feasibility(db, ic, "contact.friction", "walk.step_length");
  try {
    render_compare_html(in);
    FAIL() << "different cells accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'A' and sweep 'C' have different cells"), std::string::npos) << e.what();
  }
}

namespace {
std::string error_of(const ReportOptions& opt) {
  try {
    write_report(opt);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ReportErrors, ADatabaseThatIsNotHexclimbsIsRefused) {
  const std::string path = fresh_db("foreign");
  {
    runner::Db db(path, runner::Db::Mode::ReadWrite);
    db.exec("CREATE TABLE t (a INTEGER)");
  }
  const std::string out = ::testing::TempDir() + "report_foreign_out";
  fs::remove_all(out);
  EXPECT_NE(error_of({path, "", "", "", out, 3}).find("not a hexclimb result database"), std::string::npos);
  const std::string text = ::testing::TempDir() + "report_not_sqlite.sqlite";
  std::ofstream(text) << "this is not a database, it is a text file of some length to be sure\n";
  EXPECT_NE(error_of({text, "", "", "", out, 3}).find(text), std::string::npos);
  EXPECT_NE(error_of({::testing::TempDir() + "missing.sqlite", "", "", "", out, 3}).find("no such database"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/index.html"));
}

TEST(ReportErrors, EmptySweepUnknownSweepAndUnvariedKeyAreClearErrors) {
  const std::string path = fresh_db("errors");
  {
    runner::Db db = runner::open_store_for_writing(path);
  }
  const std::string out = ::testing::TempDir() + "report_errors_out";
  fs::remove_all(out);
  EXPECT_NE(error_of({path, "", "", "", out, 3}).find("holds no sweep"), std::string::npos);
  {
    runner::Db db = runner::open_store_for_writing(path);
    add_sweep(db, kGridSweep, {});
  }
  const std::string empty = error_of({path, "", "", "", out, 3});
  EXPECT_NE(empty.find("sweep 'fx_grid' (id 1) has no finished run"), std::string::npos) << empty;
  {
    runner::Db db = runner::open_store_for_writing(path);
    add_sweep(db, kGridSweep, grid_runs(), "full");
  }
  const std::string unknown = error_of({path, "nope", "", "", out, 3});
  EXPECT_NE(unknown.find("no sweep named or numbered 'nope' (sweeps: fx_grid (id 1), full (id 2))"), std::string::npos)
      << unknown;
  const std::string unvaried = error_of({path, "full", "sim.dt_s", "contact.friction", out, 3});
  EXPECT_NE(unvaried.find("key 'sim.dt_s' is not varied by sweep 'fx_grid'"), std::string::npos) << unvaried;
  EXPECT_NE(unvaried.find("varied: contact.friction, walk.step_length"), std::string::npos) << unvaried;
  EXPECT_NE(error_of({path, "full", "contact.friction", "", out, 3}).find("both --x and --y"), std::string::npos);
  EXPECT_NE(error_of({path, "full", "contact.friction", "contact.friction", out, 3}).find("the same key"),
            std::string::npos);
  EXPECT_NE(error_of({path, "full", "", "", out, 0}).find("--min-runs"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/index.html"));
  // And the good call writes the page.
  EXPECT_EQ(error_of({path, "2", "", "", out, 3}), "");
  EXPECT_TRUE(fs::exists(out + "/index.html"));
}

TEST(ReportAxes, DefaultsToHeightRatioAndFrictionElseTheFirstTwoKeys) {
  EXPECT_EQ(default_axes({"a.x", "b.y", "c.z"}), std::make_pair(std::string("a.x"), std::string("b.y")));
  EXPECT_EQ(default_axes({"drive.kp", "contact.friction", "pole.height_ratio"}),
            std::make_pair(std::string("pole.height_ratio"), std::string("contact.friction")));
  EXPECT_EQ(default_axes({"contact.friction", "walk.body_height", "pole.height"}),
            std::make_pair(std::string("pole.height"), std::string("contact.friction")));
  EXPECT_EQ(default_axes({"walk.step_length", "walk.body_height", "contact.friction"}),
            std::make_pair(std::string("walk.step_length"), std::string("walk.body_height")));
  EXPECT_FALSE(default_axes({"contact.friction"}));
  EXPECT_EQ(axis_title("walk.step_length", "m"), "walk.step_length [m]");
  EXPECT_EQ(axis_title("drive.beta.kp", "N*m/rad"), "drive.beta.kp [N·m/rad]");
  EXPECT_EQ(axis_title("contact.friction", "-"), "contact.friction [–]");
  EXPECT_EQ(axis_title("x.unknown", ""), "x.unknown");
  EXPECT_EQ(known_unit("drive.gamma.u_max"), "N*m");
  EXPECT_EQ(known_unit("obstacles.pole.friction_side"), "-");
  EXPECT_EQ(known_unit("walk.stage_time"), "s");
}

TEST(ReportUnits, ComeFromTheScenarioParameterSetWhenItLoads) {
  const std::string path = fresh_db("units");
  runner::Db db = runner::open_store_for_writing(path);
  std::string text = kGridSweep;
  text.replace(text.find("no_such_dir/walk.toml"), 21, HEXCLIMB_SOURCE_DIR "/configs/scenarios/walk.toml");
  const auto id = add_sweep(db, text, grid_runs());
  const SweepData d = load_sweep_data(db, *runner::sweep_by_id(db, id));
  EXPECT_EQ(d.units.at("walk.step_length"), "m");
  EXPECT_EQ(d.units.at("contact.friction"), "-");
  EXPECT_NE(d.units_source.find("parameter set of the scenario"), std::string::npos) << d.units_source;
}

namespace {
std::vector<double> circle_xs(const std::string& svg) {
  std::vector<double> xs;
  const std::regex c("<circle cx=\"([0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), c); it != std::sregex_iterator(); ++it)
    xs.push_back(std::stod((*it)[1]));
  return xs;
}
runner::SweepParamRow param_row(const std::string& key, std::int64_t pos, const std::string& unit,
                                const std::string& scale) {
  runner::SweepParamRow r;
  r.key = key;
  r.position = pos;
  r.kind = "grid";
  r.unit = unit;
  r.lo = 0.0;
  r.hi = 2.0;
  r.scale = scale;
  r.doc = "doc of " + key;
  return r;
}
}  // namespace

TEST(ReportUnits, ComeFromSweepParamsWhenTheDatabaseHasThem) {
  const std::string path = fresh_db("params");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kGridSweep, grid_runs());  // scenario file missing
  // "mm" and "log" are what the table says, not what the known-unit table or the sweep file would give.
  runner::insert_sweep_params(db, id, {param_row("contact.friction", 0, "-", "log"),
                                       param_row("walk.step_length", 1, "mm", "linear")});
  const ReportInput in = input_for(db, id, "contact.friction", "walk.step_length");
  EXPECT_EQ(in.data.units.at("walk.step_length"), "mm");
  EXPECT_NE(in.data.units_source.find("stored with the sweep (table sweep_params"), std::string::npos)
      << in.data.units_source;
  EXPECT_EQ(in.data.scales.at("contact.friction"), runner::AxisScale::Log);
  const std::string html = render_report_html(in);
  EXPECT_NE(html.find("walk.step_length [mm]"), std::string::npos);
  EXPECT_EQ(html.find("walk.step_length [m]"), std::string::npos);
  // The varied-parameter table shows units, scales, allowed ranges and docs.
  EXPECT_NE(html.find("<tr data-key=\"walk.step_length\" data-scale=\"linear\" data-unit=\"mm\">"), std::string::npos);
  EXPECT_NE(html.find("doc of contact.friction"), std::string::npos);
  EXPECT_NE(html.find("[0, 2]"), std::string::npos);
  // A log axis: its one-parameter view is to scale in log (0.2 → 0.5 → 1.0), the other stays categorical.
  const std::string one = svg_by_id(html, "one-param-contact_friction");
  EXPECT_NE(one.find("data-x-scale=\"log\""), std::string::npos);
  const auto xs = circle_xs(one);
  ASSERT_EQ(xs.size(), 3u);
  EXPECT_NEAR((xs[1] - xs[0]) / (xs[2] - xs[1]), std::log(2.5) / std::log(2.0), 0.01);
  EXPECT_NE(svg_by_id(html, "one-param-walk_step_length").find("data-x-scale=\"categorical\""), std::string::npos);
  // The map stays one column per grid value, and the page says so.
  EXPECT_EQ(cells_of(svg_by_id(html, "feasibility-map")).size(), 6u);
  EXPECT_NE(html.find("id=\"axis-spacing-note\""), std::string::npos);
  EXPECT_NE(html.find("its grid values are not equally spaced in log, but the maps draw one column (row) per value"),
            std::string::npos);
}

TEST(ReportUnits, ADatabaseOfSchemaVersionOneFallsBackAndSaysSo) {
  const std::string path = fresh_db("v1");
  {
    runner::Db db = runner::open_store_for_writing(path);
    add_sweep(db, kGridSweep, grid_runs());
    db.exec("DROP TABLE sweep_params");
    db.exec("PRAGMA user_version = 1");
  }
  runner::Db db = runner::open_store_read_only(path);
  const SweepData d = load_sweep_data(db, *runner::sweep_by_id(db, 1));
  EXPECT_TRUE(d.params.empty());
  EXPECT_EQ(d.units.at("walk.step_length"), "m");  // known-unit table: the scenario file is missing
  EXPECT_NE(d.units_source.find("this database (schema version 1) predates table sweep_params"), std::string::npos)
      << d.units_source;
  EXPECT_NE(d.units_source.find("table of known keys"), std::string::npos) << d.units_source;
}

TEST(ReportAxes, ALogGridAxisOfTheSweepFileIsDrawnOnALogAxis) {
  // No sweep_params rows (as in a version-1 database): the scale comes from the stored sweep text.
  const char* text = R"(name = "fx_log"
scenario = "no_such_dir/walk.toml"
seed = 1
[grid]
"contact.friction" = { start = 0.2, stop = 1.0, count = 3, scale = "log" }
"walk.step_length" = [0.1, 0.3]
)";
  const std::string path = fresh_db("loggrid");
  runner::Db db = runner::open_store_for_writing(path);
  std::vector<FakeRun> runs;
  const auto axis = runner::parse_sweep_text(text, "t").grid[0].values;  // the expanded values, bit for bit
  for (const auto& v : axis)
    for (double y : {0.1, 0.3}) runs.push_back({std::get<double>(v), y});
  const auto id = add_sweep(db, text, runs);
  const std::string html = render_report_html(input_for(db, id, "contact.friction", "walk.step_length"));
  const std::string one = svg_by_id(html, "one-param-contact_friction");
  EXPECT_NE(one.find("data-x-scale=\"log\""), std::string::npos);
  EXPECT_NE(one.find("contact.friction [–] (log scale)"), std::string::npos);
  const auto xs = circle_xs(one);
  ASSERT_EQ(xs.size(), 3u);
  EXPECT_NEAR(xs[1] - xs[0], xs[2] - xs[1], 0.02);
  EXPECT_NE(html.find("one column (row) per grid value, equally spaced — to scale in log"), std::string::npos);
  EXPECT_EQ(html.find("not equally spaced"), std::string::npos);
}

TEST(Report, TheLastBinOfASampledRangeIsLabelledClosed) {
  const std::string path = fresh_db("sobol_last");
  runner::Db db = runner::open_store_for_writing(path);
  std::vector<FakeRun> runs{{1.0, 0.4}, {0.1, 0.1}};  // both range ends
  const auto id = add_sweep(db, kSobolSweep, runs);
  const std::string html = render_report_html(input_for(db, id, "contact.friction", "walk.step_length"));
  const auto cells = cells_of(svg_by_id(html, "feasibility-map"));
  ASSERT_EQ(cells.size(), 6u);
  EXPECT_EQ(cells[5].at("x"), "[0.7, 1]");
  EXPECT_EQ(cells[5].at("y"), "[0.25, 0.4]");
  EXPECT_EQ(cells[5].at("n"), "1");
  EXPECT_EQ(cells[0].at("n"), "1");
}

TEST(ReportAxes, UnequallySpacedGridValuesAreDrawnToScaleInTheOneParameterView) {
  const std::string path = fresh_db("uneven");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kGridSweep, grid_runs());  // friction 0.2, 0.5, 1.0: steps 0.3 and 0.5
  const std::string html = render_report_html(input_for(db, id, "contact.friction", "walk.step_length"));
  const std::string one = svg_by_id(html, "one-param-contact_friction");
  EXPECT_NE(one.find("data-x-scale=\"linear\""), std::string::npos);
  const auto xs = circle_xs(one);
  ASSERT_EQ(xs.size(), 3u);
  EXPECT_NEAR((xs[2] - xs[1]) / (xs[1] - xs[0]), 0.5 / 0.3, 0.01);
  // Two values are always evenly spaced: categorical, as before.
  EXPECT_NE(svg_by_id(html, "one-param-walk_step_length").find("data-x-scale=\"categorical\""), std::string::npos);
  EXPECT_NE(html.find("Axis <code>contact.friction</code>: its grid values are not equally spaced, but"),
            std::string::npos);
}

// ------------------------------------------------------------------ the static bound and the views

namespace {
std::map<std::string, std::string> attrs_of(const std::string& tag) {
  std::map<std::string, std::string> a;
  const std::regex attr(" data-([a-z-]+)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(tag.begin(), tag.end(), attr); it != std::sregex_iterator(); ++it)
    a[(*it)[1]] = (*it)[2];
  return a;
}
/// data-* attributes of every static-bound marker of an SVG, in document order.
std::vector<std::map<std::string, std::string>> bound_marks(const std::string& svg) {
  std::vector<std::map<std::string, std::string>> out;
  const std::regex g("<g class=\"bound-mark\"[^>]*>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), g); it != std::sregex_iterator(); ++it)
    out.push_back(attrs_of(it->str()));
  return out;
}
/// The grid fixture with a static bound per run: 0.1 + 0.1·(replicate) + y, one run of step
/// length 0.3 with no friction enough, one with no stances (no bound).
std::vector<FakeRun> bounded_grid_runs() {
  std::vector<FakeRun> v = grid_runs();
  int k = 0;
  for (auto& r : v) {
    r.bound = 0.1 + 0.1 * (k++ % 3) + r.y;
    r.reason = "step.1 at 0.50 s: foot 1 cone";
  }
  v[1].bound = NAN;  // (0.2, 0.1): no stances, no bound
  v[1].reason = "no stances: initial stance: foot of leg 1 is out of reach";
  v[10].bound = NAN;  // (0.5, 0.3): no friction is enough
  v[10].reason = "step.2 at 0.90 s: leg 3 beta torque";
  return v;
}
}  // namespace

TEST(ReportStatics, AxisPositionIsTheContoursCellCentreCoordinate) {
  AxisBinning g;
  g.key = "contact.friction";
  g.exact = true;
  g.values = {0.2, 0.5, 1.0};
  EXPECT_DOUBLE_EQ(*axis_position(g, 0.5).pos, 1.0);
  EXPECT_DOUBLE_EQ(*axis_position(g, 0.35).pos, 0.5);
  EXPECT_DOUBLE_EQ(*axis_position(g, 0.75).pos, 1.5);
  EXPECT_DOUBLE_EQ(*axis_position(g, 0.1).pos, -1.0 / 3.0);  // half a cell below, with the first spacing
  EXPECT_TRUE(axis_position(g, 0.0).below);
  EXPECT_DOUBLE_EQ(*axis_position(g, 1.2).pos, 2.4);
  EXPECT_TRUE(axis_position(g, 1.3).above);
  AxisBinning down = g;  // a decreasing grid: positions follow the values' order
  down.values = {1.0, 0.5, 0.2};
  EXPECT_DOUBLE_EQ(*axis_position(down, 0.35).pos, 1.5);
  EXPECT_TRUE(axis_position(down, 0.0).above);
  AxisBinning words = g;  // not numeric: no position at all
  words.values = {std::string("a"), std::string("b")};
  const AxisPosition w = axis_position(words, 0.5);
  EXPECT_FALSE(w.pos || w.below || w.above);
  AxisBinning r;
  r.exact = false;
  r.lo = 0.1;
  r.hi = 1.0;
  r.bins = 3;
  EXPECT_DOUBLE_EQ(*axis_position(r, 0.1).pos, -0.5);
  EXPECT_DOUBLE_EQ(*axis_position(r, 0.4).pos, 0.5);
  EXPECT_DOUBLE_EQ(*axis_position(r, 1.0).pos, 2.5);
  EXPECT_TRUE(axis_position(r, 0.05).below);
  r.scale = runner::AxisScale::Log;
  r.lo = 0.01;
  r.hi = 10;
  EXPECT_NEAR(*axis_position(r, 0.1).pos, 0.5, 1e-12);  // log: one decade per bin
  EXPECT_TRUE(axis_position(r, 0.0).below);
}

TEST(ReportStatics, EveryMapOverFrictionDrawsTheLargestBoundPerRow) {
  const std::string path = fresh_db("bound");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kGridSweep, bounded_grid_runs());
  const std::string html = render_report_html(input_for(db, id, "contact.friction", "walk.step_length"));
  // Friction is on x: one mark per step length (row), the largest bound among the row's
  // counted runs (the error run's bound counts too, the aborted run's never).
  for (const char* map : {"feasibility-map", "failure-mode-map", "failure-breakdown-map", "failure-stage-map",
                          "torque-beta-map", "slip-map"}) {
    const std::string svg = svg_by_id(html, map);
    ASSERT_FALSE(svg.empty()) << map;
    EXPECT_NE(svg.find("<g class=\"static-bound\" data-axis=\"x\">"), std::string::npos) << map;
    EXPECT_NE(svg.find("a LOWER bound on the"), std::string::npos) << map;  // its legend entry
    const auto marks = bound_marks(svg);
    ASSERT_EQ(marks.size(), 2u) << map;
    EXPECT_EQ(marks[0].at("bin"), "0");
    EXPECT_DOUBLE_EQ(std::stod(marks[0].at("bound")), 0.1 + 0.2 + 0.1);  // step 0.1: max over replicates
    EXPECT_EQ(marks[0].at("kind"), "inside");
    EXPECT_DOUBLE_EQ(std::stod(marks[0].at("pos")), *axis_position(binning_for(
                                                         runner::parse_sweep_text(kGridSweep, "t"), "contact.friction"),
                                                     0.4).pos);
    EXPECT_EQ(marks[1].at("bin"), "1");
    EXPECT_EQ(marks[1].at("bound"), "inf");  // step 0.3: one run needs more than any friction
    EXPECT_EQ(marks[1].at("kind"), "infinite");
  }
  EXPECT_NE(html.find("no friction is enough"), std::string::npos);
  EXPECT_NE(html.find("leg 3 beta torque"), std::string::npos);  // the infinite mark's reason
}

TEST(ReportStatics, NoBoundWithoutFrictionOnAnAxisOrWithoutBounds) {
  const std::string path = fresh_db("nobound");
  runner::Db db = runner::open_store_for_writing(path);
  const auto plain = add_sweep(db, kGridSweep, grid_runs());  // no run has a bound
  EXPECT_EQ(render_report_html(input_for(db, plain, "contact.friction", "walk.step_length")).find("static-bound"),
            std::string::npos);
}

TEST(ReportStatics, ThePerStageChartShowsTheStagesOfItsRun) {
  const std::string path = fresh_db("stages");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kGridSweep, bounded_grid_runs());
  ReportInput in = input_for(db, id, "contact.friction", "walk.step_length");
  const std::string key = in.data.runs[4].key;
  // stage_statics is a view: the rows are the programme's (statics_stages), the run names its programme (run_parts).
  db.exec("INSERT INTO statics_stages VALUES ('p', 0, 'settle', 0.0, 0.0, 'none'), "
          "('p', 1, 'step.1', 0.25, 0.5, 'foot 1 cone'), ('p', 2, 'step.2', NULL, 0.9, 'leg 3 beta torque')");
  db.exec("INSERT OR REPLACE INTO run_parts (key, statics) VALUES ('" + key + "', 'p')");
  in.stage_statics_key = key;
  in.stage_statics = load_stage_statics(db, key);
  ASSERT_EQ(in.stage_statics.size(), 3u);
  EXPECT_TRUE(std::isinf(in.stage_statics[2].min_friction));
  const std::string html = render_report_html(in);
  const std::string chart = svg_by_id(html, "stage-statics-chart");
  ASSERT_FALSE(chart.empty());
  std::vector<std::map<std::string, std::string>> bars;
  const std::regex g("<g class=\"bar\"[^>]*>");
  for (auto it = std::sregex_iterator(chart.begin(), chart.end(), g); it != std::sregex_iterator(); ++it)
    bars.push_back(attrs_of(it->str()));
  ASSERT_EQ(bars.size(), 3u);
  EXPECT_EQ(bars[1].at("stage"), "step.1");
  EXPECT_EQ(bars[1].at("min-friction"), "0.25");
  EXPECT_EQ(bars[1].at("binding"), "foot 1 cone");
  EXPECT_EQ(bars[2].at("min-friction"), "inf");
  EXPECT_NE(chart.find(">step.2</text>"), std::string::npos);  // stage names on the axis
  EXPECT_NE(chart.find("binding: leg 3 beta torque"), std::string::npos);  // in the tooltip
  EXPECT_NE(html.find("id=\"stage-statics\" data-key=\"" + key + "\""), std::string::npos);
  EXPECT_NE(html.find("<td>leg 3 beta torque</td>"), std::string::npos);  // and in the table
}

TEST(ReportViews, EachCellLinksItsEarliestFailureAndFirstSuccess) {
  const std::string path = fresh_db("links");
  runner::Db db = runner::open_store_for_writing(path);
  const auto id = add_sweep(db, kGridSweep, grid_runs());
  ReportInput in = input_for(db, id, "contact.friction", "walk.step_length");
  const ViewLinks l = choose_view_links(in.data, in.table, 4);
  ASSERT_EQ(l.cells.size(), 6u);
  auto key = [&](int i) { return i < 0 ? std::string("none") : in.data.runs[std::size_t(i)].key; };
  // (0.2, 0.1): slips at 1.2, 0.6, 0.6 s: the first of the two earliest; no success.
  EXPECT_EQ(key(l.cells[0].failure), in.data.runs[1].key);
  EXPECT_EQ(l.cells[0].success, -1);
  // (0.5, 0.3): one fall, then successes.
  EXPECT_EQ(key(l.cells[3].failure), in.data.runs[9].key);
  EXPECT_EQ(key(l.cells[3].success), in.data.runs[10].key);
  // (1.0, 0.1): the error run (no failure time) is its only failure.
  EXPECT_EQ(in.data.runs[size_t(l.cells[4].failure)].outcome, "error");
  // The boundary run lies next to the 50 % contour between friction 0.2 and 0.5.
  ASSERT_GE(l.boundary, 0);
  EXPECT_NE(l.boundary_why.find("50 % contour"), std::string::npos);
  const double x = std::get<double>(in.data.runs[std::size_t(l.boundary)].params[0]);
  EXPECT_TRUE(x == 0.2 || x == 0.5);
  // Bounded: the boundary run first, then the cells nearest 50 %.
  ASSERT_EQ(l.render.size(), 4u);
  EXPECT_EQ(l.render[0], l.boundary);
  EXPECT_EQ(choose_view_links(in.data, in.table, 0).render.size(), 0u);
  EXPECT_EQ(choose_view_links(in.data, in.table, 100).render.size(), l.linked);
  // The page links the pre-rendered ones and gives the command for the others.
  in.view_limit = 4;
  for (int i : l.render) in.views[in.data.runs[std::size_t(i)].key] = {"views/" + key(i) + ".html", true, "", 1};
  const std::string html = render_report_html(in);
  // Every link to a view is the view itself or, for a failing run, the view at its failure's time.
  EXPECT_EQ(count(html, "class=\"view-link\"") + count(html, "class=\"view-moment\""), count(html, "href=\"views/"));
  EXPECT_GE(count(html, "class=\"view-link\""), 4u);
  EXPECT_GE(count(html, "class=\"view-moment\""), 1u);
  for (int i : l.render) {
    const ReportRun& r = in.data.runs[std::size_t(i)];
    if (r.success || !(r.failure_time_s > 0)) continue;
    char t[32];
    std::snprintf(t, sizeof t, "%.3f", r.failure_time_s);
    EXPECT_NE(html.find("href=\"views/" + key(i) + ".html#t=" + t + "\">at " + t + " s</a>"), std::string::npos) << r.key;
  }
  EXPECT_NE(html.find("hexclimb replay --db " + path + " --run "), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#views-cell-0-0\">"), std::string::npos);  // the map's cells link their rows
  EXPECT_NE(html.find("id=\"views-cell-0-0\""), std::string::npos);
  EXPECT_EQ(render_report_html(in), html);  // still pure
}

TEST(ReportViews, ANegativeViewCountIsABadInput) {
  ReportOptions opt;
  opt.db_path = fresh_db("views_neg");
  opt.views = -1;
  try {
    write_report(opt);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--views"), std::string::npos);
  }
}
