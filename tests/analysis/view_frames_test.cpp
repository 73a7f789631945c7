// The frames of a 3-D view (analysis/view.cpp): a view keeps a frame only where interpolating
// between its neighbours would miss a pose of the run, in compact data.  The contract: the whole
// pole climb's page is at most 3 MB (and so would a 200 s run's be), and every pose the page can
// show at the run's 100 Hz trace (decoded from the page's own data and interpolated as the page
// does: view_pose_at) has its body and its feet within 1 mm of the trace's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analysis/view.hpp"
#include "analysis/view_replay.hpp"
#include "core/kinematics/leg.hpp"
#include "experiments/run.hpp"

using namespace hexclimb;
namespace fs = std::filesystem;

namespace {

/// The run's data of a page: its <script id="run-data"> parsed.
nlohmann::json page_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"run-data\">";
  const auto a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const auto b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

/// A --trace CSV: its columns by name.
std::map<std::string, std::vector<double>> read_trace(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> names;
  {
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) names.push_back(c);
  }
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(f, line)) {
    std::stringstream s(line);
    std::string c;
    for (std::size_t k = 0; k < names.size() && std::getline(s, c, ','); ++k) {
      char* end = nullptr;
      const double x = std::strtod(c.c_str(), &end);
      if (end != c.c_str()) cols[names[k]].push_back(x);
    }
  }
  return cols;
}

struct Worst {
  double body_m = 0, feet_m = 0, knees_m = 0;
  double at_body_t = 0, at_feet_t = 0;
  std::size_t rows = 0;
};

/// The page's poses at the trace's times against the trace: body box corners, feet (the trace's
/// foot columns) and knees (leg kinematics of the trace's joint angles).
Worst against_trace(const analysis::ViewFrames& vf, const RobotModel& robot,
                    std::map<std::string, std::vector<double>>& tr) {
  Worst w;
  const std::vector<double>& t = tr.at("t");
  w.rows = t.size();
  const Eigen::Vector3d h(robot.p.a / 2, robot.p.b / 2, robot.p.c / 2);
  for (std::size_t r = 0; r < t.size(); ++r) {
    const analysis::ViewPose p = analysis::view_pose_at(vf, robot, t[r]);
    const Eigen::Vector3d bp(tr["x"][r], tr["y"][r], tr["z"][r]);
    const Eigen::Quaterniond bq = Eigen::Quaterniond(tr["qw"][r], tr["qx"][r], tr["qy"][r], tr["qz"][r]).normalized();
    const Eigen::Matrix3d R = bq.toRotationMatrix(), Rv = p.body_q.toRotationMatrix();
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner(c & 1 ? h.x() : -h.x(), c & 2 ? h.y() : -h.y(), c & 4 ? h.z() : -h.z());
      const double e = (p.body_p + Rv * corner - bp - R * corner).norm();
      if (e > w.body_m) w.body_m = e, w.at_body_t = t[r];
    }
    for (int l = 0; l < kLegs; ++l) {
      const std::string n = std::to_string(l + 1);
      const Eigen::Vector3d foot(tr["foot" + n + "_x"][r], tr["foot" + n + "_y"][r], tr["foot" + n + "_z"][r]);
      const double e = (p.foot[l] - foot).norm();
      if (e > w.feet_m) w.feet_m = e, w.at_feet_t = t[r];
      const Eigen::Vector3d q(tr["q" + std::to_string(3 * l)][r], tr["q" + std::to_string(3 * l + 1)][r],
                              tr["q" + std::to_string(3 * l + 2)][r]);
      const Eigen::Vector3d knee = bp + R * (robot.body_p_attach[l] + leg_knee({robot.p.l1, robot.p.l2, robot.side[l]}, q));
      w.knees_m = std::max(w.knees_m, (p.knee[l] - knee).norm());
    }
  }
  return w;
}

struct PoleClimb {
  fs::path dir, trace;
  RunWithFrames run;
  PoleClimb() {
    dir = fs::temp_directory_path() / ("hexclimb-view-frames-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    trace = dir / "trace.csv";
    RunRequest req;
    req.scenario_path = HEXCLIMB_SOURCE_DIR "/configs/scenarios/pole_climb.toml";
    req.trace_path = trace.string();
    run = run_with_frames(req);
  }
  ~PoleClimb() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};
/// The default pole climb once, with its frames and its 100 Hz trace (about 4 s).
PoleClimb& pole_climb() {
  static PoleClimb pc;
  return pc;
}

std::string render(const PoleClimb& pc, analysis::ViewStats& st, const std::string& shared = "",
                   double pose_tol_m = analysis::ViewTolerance{}.pose_m) {
  analysis::ViewInput in;
  in.title = "pole climb";
  in.model = &pc.run.view.scenario.model;
  in.result = &pc.run.view.result;
  in.frames = &pc.run.view.frames;
  in.shared_script = shared;
  in.tolerance.pose_m = pose_tol_m;
  in.stats = &st;
  return analysis::render_view_html(in);
}

}  // namespace

TEST(ViewFrames, TheWholePoleClimbIsAt3MBAndEveryPoseWithin1mmOfItsTrace) {
  PoleClimb& pc = pole_climb();
  ASSERT_TRUE(pc.run.view.result.success);
  const double T = pc.run.view.result.sim_time_s;
  ASSERT_GT(T, 150);  // the whole climb: a 200 s-class run
  analysis::ViewStats st;
  const std::string html = render(pc, st);
  // The page's frame data, and the page as a 200 s run of the same kind would make it.
  const auto at = html.find("\"frames\":{");
  const auto end = html.find("</script>", at);
  ASSERT_NE(at, std::string::npos);
  const double data = double(end - at), bytes = double(html.size());
  const double bytes_200 = bytes + data * (200 / T - 1);
  std::printf("pole climb %.1f s: page %.3f MB (frames %.3f MB; %.3f MB at 200 s), %zu of %zu frames kept, "
              "every step within %.3f mm\n",
              T, bytes / 1e6, data / 1e6, bytes_200 / 1e6, st.kept, st.candidates, st.max_pose_error_m * 1e3);
  EXPECT_LE(bytes, 3e6);
  EXPECT_LE(bytes_200, 3e6);
  EXPECT_LT(st.kept, st.candidates / 2);  // fewer frames where little moves
  EXPECT_LE(st.max_pose_error_m, analysis::ViewTolerance{}.pose_m + 1e-12);
  EXPECT_EQ(st.state_mismatches, 0u);  // the stage and the feet's contact states are exact at every step
  // The force arrows follow each foot's force averaged over 20 ms within 2 % of the weight, their colour
  // its utilisation within 0.05.
  const double weight = pc.run.view.scenario.model.robot.total_mass * kGravity;
  EXPECT_LE(st.max_force_error_n, 0.02 * weight + 1e-9);
  EXPECT_LE(st.max_utilization_error, 0.05 + 1e-9);

  // The page's data decoded, at every row of the trace.
  const analysis::ViewFrames vf = analysis::view_frames_from_json(page_data(html).at("frames"));
  ASSERT_EQ(vf.size(), st.kept);
  auto tr = read_trace(pc.trace);
  const Worst w = against_trace(vf, pc.run.view.scenario.model.robot, tr);
  std::printf("against the 100 Hz trace (%zu rows): body corners %.3f mm (at %.3f s), feet %.3f mm (at %.3f s), "
              "knees %.3f mm\n",
              w.rows, w.body_m * 1e3, w.at_body_t, w.feet_m * 1e3, w.at_feet_t, w.knees_m * 1e3);
  EXPECT_GT(w.rows, std::size_t(99 * T));
  EXPECT_LE(w.body_m, 1e-3);
  EXPECT_LE(w.feet_m, 1e-3);
  EXPECT_LE(w.knees_m, 1e-3);
  // The ends are the run's own.
  EXPECT_EQ(vf.t.front(), 0.0);
  EXPECT_NEAR(vf.t.back(), pc.run.view.frames.back().t, 1e-6);
}

TEST(ViewFrames, AReportsViewSharesThreeJsAndKeepsTheSameFrames) {
  PoleClimb& pc = pole_climb();
  analysis::ViewStats a, b;
  const std::string alone = render(pc, a), shared = render(pc, b, analysis::kSharedViewScript);
  EXPECT_EQ(a.kept, b.kept);
  std::printf("pole climb view in a report folder: %.3f MB (self-contained %.3f MB)\n", shared.size() / 1e6,
              alone.size() / 1e6);
  EXPECT_LE(shared.size(), 2.2e6);
}

// The check can fail: a view that keeps frames 5 mm apart in pose misses the trace by more than 1 mm.
TEST(ViewFrames, ACoarserViewFailsTheTraceCheck) {
  PoleClimb& pc = pole_climb();
  analysis::ViewStats fine, coarse;
  render(pc, fine);
  const std::string html = render(pc, coarse, "", 5e-3);
  EXPECT_LT(coarse.kept, fine.kept);
  auto tr = read_trace(pc.trace);
  const Worst w =
      against_trace(analysis::view_frames_from_json(page_data(html).at("frames")), pc.run.view.scenario.model.robot, tr);
  EXPECT_GT(std::max(w.body_m, w.feet_m), 1e-3);
}
