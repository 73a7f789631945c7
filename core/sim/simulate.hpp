#pragma once
// One run: the step pipeline and the outcome of SPEC §7.
#include <array>
#include <cstdint>
#include <cmath>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "core/sim/model.hpp"

namespace hexclimb {

class Multibody;

struct Event {
  double t;            ///< [s]
  std::string kind;    ///< slip, fall, collision, unreachable, numerical, joint_limit, push, timeout, implicit_unsettled
  std::string stage;
  int leg = 0;         ///< 1..6, 0 = none
  std::string link;    ///< "thigh", "shank", "knee", "body", "" = none
  std::string detail;
};

/// Everything a run produces (SPEC §7).  Preset to NaN where a value could be
/// left unwritten, so that a test notices.
struct SimResult {
  std::string status = "done";        ///< "done" or "aborted" (wall-clock guard)
  bool success = false;
  std::string failure_mode;           ///< "" on success
  std::string failure_stage;
  double failure_time_s = NAN;
  double sim_time_s = 0;
  double wall_time_s = 0;
  std::int64_t steps = 0;
  std::int64_t collision_checks = 0;  ///< full forbidden-contact checks run (core/physics/collision_watch.hpp)
  std::int64_t implicit_unsettled_steps = 0;  ///< sim.scheme = implicit: steps whose drive/foot regimes did not settle (core/physics/implicit_step.hpp)
  Eigen::Vector3d body_initial = Eigen::Vector3d::Constant(NAN);  ///< body centre at t = 0 (with its offsets) [m]
  Eigen::Vector3d body_final = Eigen::Vector3d::Constant(NAN);
  // Tracking of the body against the programme.
  double track_pos_rms_m = 0, track_pos_max_m = 0, track_angle_max_deg = 0;
  // Slip.
  double slip_total_m = 0;
  std::array<double, kLegs> slip_per_foot_m{};
  std::int64_t slip_events = 0;       ///< stick → slide transitions of standing feet (within contact intervals)
  double slip_peak_speed_mps = 0;
  double peak_utilization = 0;        ///< max |F_τ| / (k_f |N|) over standing feet
  // Drives.
  std::array<double, kJoints> torque_peak_nm{};   ///< max |M|
  std::array<double, kJoints> saturation_s{};
  std::array<double, kJoints> work_j{};           ///< ∫ |M φ̇| dt
  double max_abs_u_over_umax = 0;                 ///< max |U| / U_max (≤ 1 by construction)
  std::vector<std::string> stage_names;
  std::vector<std::array<double, 3>> stage_torque_peak_nm;  ///< per stage: α, β, γ class maxima
  std::vector<Event> events;
  double torque_norm_nm = 0;          ///< T_n
  std::array<double, kLegs> final_normal_n{};  ///< |N| per foot at the end [N]
  std::array<Eigen::Vector3d, kLegs> final_force_n{};  ///< contact force per foot at the end, world [N]
  struct FinalContact {
    std::string surface;            ///< "pole.side", "ground.top", …; "" = no contact
    Eigen::Vector3d normal_n = Eigen::Vector3d::Zero();      ///< N, world [N]
    Eigen::Vector3d friction_n = Eigen::Vector3d::Zero();    ///< F_τ, world [N]
  };
  std::array<FinalContact, kLegs> final_contacts{};  ///< per foot at the end
  std::vector<std::array<double, kLegs>> stage_stance_slip_m;
  /// The balance pole, per stage (zero where the law did not run; core/control/balance.hpp).
  struct StageBalance {
    double law_s = 0;           ///< time the law drove β3, β4 [s]
    double torque_peak_nm = 0;  ///< max |M| of β3 while the law drove it [N·m]
    double xi_peak_m = 0;       ///< max |ξ_c| (the controller's estimate) while two feet stood [m]
    double beta_peak_rad = 0;   ///< max |β3|, |β4| [rad]
  };
  std::vector<StageBalance> stage_balance;  ///< per stage: slide of each standing foot (within its contact interval) [m]
};

/// One sampled instant of a run, for viewers (SimOptions::frames).
struct Frame {
  double t = 0;                      ///< [s]
  int stage = 0;                     ///< index into the programme's stages
  Eigen::Vector3d body_p;            ///< true body centre, world [m]
  Eigen::Quaterniond body_q;         ///< true body → world
  Eigen::Vector3d body_p_prog;       ///< programmed body centre [m]
  Eigen::Quaterniond body_q_prog;    ///< programmed body → world
  std::array<double, kJoints> q{};   ///< true joint angles [rad]
  struct Foot {
    bool contact = false;
    bool sliding = false;
    double utilization = 0;          ///< |F_τ| / (k_f |N|) [-]
    Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< foot ball centre, world [m]
    Eigen::Vector3d f = Eigen::Vector3d::Zero();  ///< contact force on the foot, world [N]
    Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< the controller's target for the ball centre (latched, pressed), world [m]
  };
  std::array<Foot, kLegs> feet{};
};

struct SimOptions {
  std::uint64_t seed = 0;
  std::ostream* trace = nullptr;  ///< CSV time series, nullptr = none
  std::vector<Frame>* frames = nullptr;  ///< sampled frames for a viewer, nullptr = none
  double frame_hz = 60;           ///< sampling rate of `frames` [Hz]
  double wall_limit_s = 0;        ///< 0 = none
  /// From this time on the programme stands still: evaluated at this time with zero rates (the
  /// stage, its targets and its controller mode held; tests: a linearisation about a stance) [s].
  double freeze_programme_s = INFINITY;
  /// Called before each step with the time and the multibody (tests: set a perturbed state, read
  /// the state); false ends the run there (status "done", outcome as it stands).  Empty: none.
  std::function<bool(double t_s, Multibody& mb)> step_hook;
};

SimResult simulate(const Model& model, const SimOptions& opts);

}  // namespace hexclimb
