#pragma once
// `--view FILE.html`: one self-contained HTML page (three.js, the viewer script and the
// run's frames inlined; no network request) replaying a run in 3-D — body box, hip
// housings, thigh and shank collision capsules, feet, the scenario's obstacles, contact
// forces coloured by friction utilisation, slipping feet, the programmed body as a ghost.
// The page's self-test runs with `?selftest` (see analysis/view/viewer.js).
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "core/sim/simulate.hpp"

namespace hexclimb::analysis {

/// The rate of the frames a view chooses its kept frames from: every step of a run at sim.dt_s ≥ 1 ms.
inline constexpr double kDefaultViewHz = 1000;

/// A view keeps a frame only where interpolating between its neighbours would miss a pose of
/// the run: every step of the run, drawn from the page's data as the page interpolates it,
/// lies within these of the step's own pose (quantisation included).
struct ViewTolerance {
  double pose_m = 0.5e-3;   ///< body box corners, programmed body (ghost) corners, knees, feet [m]
  double force_share = 0.02;  ///< contact force, a share of the robot's weight (0.5 m arrow per weight)
  double utilization = 0.05;  ///< friction utilisation (the arrow's colour) [-]
  /// The force and the utilisation are compared with their means over this window about each step
  /// (a contact's step-to-step chatter is not followed; 0: with each step's own) [s].
  double force_window_s = 0.02;
};

/// What render_view_html kept.
struct ViewStats {
  std::size_t candidates = 0;  ///< frames of the run at `hz` it chose from
  std::size_t kept = 0;        ///< frames in the page
  std::size_t steps = 0;       ///< steps of the run checked
  double max_pose_error_m = 0; ///< largest distance of a drawn body corner, knee or foot from its step's [m]
  double max_force_error_n = 0;       ///< against the force averaged over force_window_s [N]
  double max_utilization_error = 0;   ///< likewise
  std::size_t state_mismatches = 0;  ///< steps whose stage or a foot's contact state the page shows otherwise
};

struct ViewInput {
  std::string title;                 ///< e.g. "pole_climb.toml, seed 0" or "run 3f2a… of sweep s"
  std::vector<std::string> facts;    ///< lines shown under the title (outcome, command, …)
  std::string warning;               ///< shown prominently when not empty (digest mismatch)
  const Model* model = nullptr;      ///< robot and obstacles
  const SimResult* result = nullptr; ///< events, stage names, body_initial, body_final
  const std::vector<Frame>* frames = nullptr;  ///< every step (run_scenario with a ViewRun); the page keeps some of those at `hz`
  double hz = kDefaultViewHz;        ///< the rate of the steps the page chooses its frames from
  /// Empty: the page is self-contained (three.js inlined, `sim --view`, `replay --view`).  Else the
  /// file name, beside the page, of the libraries it shares with the other views of a report folder
  /// (write it once with shared_view_script(); the folder stays the unit to copy).
  std::string shared_script;
  ViewTolerance tolerance;
  ViewStats* stats = nullptr;  ///< filled when not null
};

/// The frames of a page as the page decodes them (its data's "frames": per column a scale and the
/// integer differences from the previous frame, as base64 varints), for the tests and the keyframe choice.
struct ViewFrames {
  std::vector<double> t;          ///< [s]
  std::vector<double> bp, bq, pp, pq, q, fu, ff;  ///< 3, 4, 3, 4, 18, 6, 18 per frame
  /// The stage's and each foot's changes ("changes": at every step of the run, not only the kept
  /// frames): from stage_t[i] on the stage is stage_v[i]; a foot's state 0 air, 1 contact, 2 sliding.
  std::vector<double> stage_t;
  std::vector<int> stage_v;
  std::array<std::vector<double>, kLegs> contact_t;
  std::array<std::vector<int>, kLegs> contact_v;
  std::size_t size() const { return t.size(); }
};
/// Decodes the page's "frames" member.  @throws std::runtime_error on a malformed member
ViewFrames view_frames_from_json(const nlohmann::json& frames);

/// The pose the page draws at time t (viewer.js: state() and draw(): linear interpolation between
/// the kept frames around t, the body's and the ghost's quaternions normalised-linearly on the
/// shorter arc, the knees and feet by the leg kinematics of the interpolated joint angles).
struct ViewPose {
  Eigen::Vector3d body_p, prog_p;
  Eigen::Quaterniond body_q, prog_q;
  std::array<Eigen::Vector3d, kLegs> knee, foot;  ///< world [m]
  std::array<Eigen::Vector3d, kLegs> force;       ///< [N]
  std::array<double, kLegs> utilization{};
  std::array<int, kLegs> contact{};
  int stage = 0;
};
ViewPose view_pose_at(const ViewFrames& f, const RobotModel& robot, double t);
/// The same pose of one step of a run (its exact values).
ViewPose view_pose_of(const Frame& f, const RobotModel& robot);

/// The file name a report's views share their libraries under (its views/ folder).
inline constexpr const char* kSharedViewScript = "three.js";

/// three.js and its orbit controls, as one script for a report folder's views to share.
/// @throws InputError when three.js is not installed
std::string shared_view_script();

/// Directory of Debian's libjs-three (release 111): $HEXCLIMB_THREE_DIR, else /usr/share/javascript/three.
std::filesystem::path three_js_dir();

/// The page.  @throws InputError when three.js is not installed (scripts/install-deps.sh installs it)
std::string render_view_html(const ViewInput& in);

/// Writes the page atomically (FILE.tmp, then rename).  @throws InputError when FILE cannot be written
void write_view(const std::filesystem::path& file, const std::string& html);

/// Checks up front (before a long simulation) that FILE can be written: its directory exists
/// and is writable.  @throws InputError otherwise
void check_view_path(const std::filesystem::path& file);

}  // namespace hexclimb::analysis
