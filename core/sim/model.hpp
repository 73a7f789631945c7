#pragma once
// The immutable model of one run: robot, drives, contact, obstacles, the stage
// programme, outcome thresholds and perturbations.  Built once from the
// resolved parameters; `simulate()` reads it and never changes it.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/control/balance.hpp"
#include "core/control/drive.hpp"
#include "core/model/obstacles.hpp"
#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"
#include "core/physics/contact.hpp"
#include "core/physics/multibody.hpp"
#include "core/sim/params.hpp"

namespace hexclimb {

struct SimParams {
  double dt_s = 0.002;               ///< integration step [s]
  std::string scheme = "implicit";   ///< "implicit": drives and contacts linearly implicit (core/physics/implicit_step.hpp); "explicit": every force at the step's start
  std::int64_t max_steps = 5000000;  ///< step budget: exceeding it is a timeout
  double trace_hz = 100;             ///< --trace sampling rate [Hz]
  std::string collision_check = "conservative";  ///< "conservative" (broad phase, core/physics/collision_watch.hpp) | "every_step"
  bool dt_guard = true;              ///< refuse a dt_s above the stable step bound (core/sim/step_bound.hpp)
  bool relatch_footholds = true;     ///< stance feet stand where they are sensed at each stage start
  double relatch_max_gap_m = 0.01;   ///< ... if a known surface lies this close to the sensed foot ball [m]
  double release_shear_share = 0.8;  ///< a release unloads the shear over this first share, the squeeze over the last [-]
  double latch_ramp_s = 0.0;         ///< a just-landed foot's target moves to its latched foothold over this time [s]
  double target_rate_max_rads = 0;   ///< the programmed joint targets move at most this fast (0: unlimited) [rad/s]
  double alpha_hold_radius_m = 0;    ///< a foot target this near its hip's α axis keeps α's last target (0: the IK's 1 mm) [m]
  std::string stance_press = "inset";  ///< "inset": the manoeuvre's presses; "statics": core/statics/stance_press.hpp
  double stance_press_share = 0.7;   ///< ... the share of each U_max the designed presses may use [-]
  double stance_press_blend_s = 0.3; ///< ... a designed press changes across a stage boundary over this time [s]
  std::string stance_press_at = "ends";  ///< ... designed near each stage's ends and blended between, or at its middle
  double design_contact_stiffness = 3.0e4;  ///< ... the c_n the controller assumes (contact.stiffness is the physics') [N/m]
  double stance_press_min_n = 0;     ///< ... every standing foot's normal reserve in the designed distribution [N]
  double stance_press_mu_margin = 0.1;  ///< ... the friction above μ* the reserve may use [-]
  bool attitude_sensor = true;       ///< the body's attitude and rate are sensed; false: the controller takes the programmed ones

  template <class V>
  void fields(V& v) {
    v("sim.dt_s", dt_s, "s", 1e-5, 0.01, "integration step");
    v("sim.scheme", scheme,
      "discretisation: 'implicit' takes the drives' and the feet's damping at the step's end, the springs and the "
      "contact anchor at its start (core/physics/implicit_step.hpp); 'explicit' takes every force at the step's start "
      "(the reference)",
      {"explicit", "implicit"});
    v("sim.max_steps", max_steps, "-", 1, 1e12, "step budget; a run that exceeds it is a timeout");
    v("sim.trace_hz", trace_hz, "Hz", 1, 1e5, "sampling rate of --trace");
    v("sim.collision_check", collision_check,
      "forbidden-contact check: conservative broad phase (never misses a contact) or every step",
      {"conservative", "every_step"});
    v("sim.dt_guard", dt_guard, "refuse sim.dt_s above the stable step bound of the model (core/sim/step_bound.hpp)");
    v("control.relatch_footholds", relatch_footholds,
      "at each stage start, stance footholds move to where the feet are sensed (adaptive step cycles)");
    v("control.relatch_max_gap_m", relatch_max_gap_m, "m", 0, 1,
      "a foot is re-latched only if a known surface lies within this gap of its sensed position");
    v("control.release_shear_share", release_shear_share, "-", 0.5, 1.0,
      "a swing's release unloads the foot's shear over this first share of it and its squeeze over the last (1: together)");
    v("control.latch_ramp_s", latch_ramp_s, "s", 0, 10,
      "a foot latched on landing moves its target from where its swing ended to the latched foothold (plus its press), "
      "lambda-blended over this time from the stage start (0: at once; at most the stage)");
    v("control.target_rate_max_rads", target_rate_max_rads, "rad/s", 0, 1e4,
      "every programmed joint target moves at most this fast: alpha first, beta and gamma solved in the leg plane of the "
      "limited alpha, then limited too (core/control/target_rate.hpp; a foot path near its hip's alpha axis asks alpha "
      "for more than the drive can follow); 0: unlimited");
    v("control.alpha_hold_radius_m", alpha_hold_radius_m, "m", 0, 0.1,
      "a foot target within this horizontal distance of its hip's alpha axis keeps alpha's last target (beta and gamma "
      "solved in its leg plane; core/control/target_rate.hpp); 0: only within the inverse kinematics' own 1 mm");
    v("control.stance_press", stance_press,
      "stance presses: 'inset' (the manoeuvre's: a fixed inset into the surface) or 'statics' (per squeezing stage, the "
      "press that makes the drives produce the statics' least-friction force distribution; core/statics/stance_press.hpp)",
      {"inset", "statics"});
    v("control.stance_press_share", stance_press_share, "-", 0.05, 1.0,
      "stance_press = statics: the designed distribution keeps every drive torque within this share of its U_max");
    v("control.stance_press_blend_s", stance_press_blend_s, "s", 0, 10,
      "stance_press = statics: a foot standing through a stage boundary blends its press from the old to the new over this time");
    v("control.stance_press_at", stance_press_at,
      "stance_press = statics: design each stage's presses at its middle stance ('middle'), or at the stances a quarter of the "
      "stage in from either end, blended between them with the stage, and the landing feet's presses at its end ('ends')",
      {"middle", "ends"});
    v("control.contact_stiffness", design_contact_stiffness, "N/m", 1.0, 1e8,
      "stance_press = statics: the foot contact's c_n the controller designs with (a foot stands F/c_n inside its "
      "surface); its own nominal figure, so that a sweep over contact.stiffness tests the controller instead of telling it");
    v("control.stance_press_min_n", stance_press_min_n, "N", 0, 1000,
      "stance_press = statics: where the least-friction distribution leaves a standing foot under this normal force, the "
      "stance is designed at mu* + control.stance_press_mu_margin with every foot holding the largest common reserve up "
      "to this beyond its cone's need (f = R n + f', f' in the cone); 0: the least-friction distribution as it is");
    v("control.stance_press_mu_margin", stance_press_mu_margin, "-", 0, 10,
      "stance_press = statics, stance_press_min_n > 0: how much friction above the stance's mu* the reserve may use");
    v("control.attitude_sensor", attitude_sensor,
      "the body carries an attitude sensor (orientation and rate, with perturb.noise.attitude_*); false: the controller "
      "reads the programmed attitude and angular rate instead (SPEC §4)");
  }
};

/// Failure thresholds (SPEC §7).
struct OutcomeParams {
  double slip_m = 0.02;            ///< slip: a standing foot slides more than this within one contact interval [m]
  double fall_pos_m = 0.10;        ///< fall: body centre this far from its programmed position [m]
  double fall_angle_deg = 30;      ///< fall: body orientation this far off [deg]
  double no_contact_s = 0.2;       ///< fall: no foot standing (> stand_force_n) this long while stance is expected [s]
  double stand_force_n = 5;        ///< a foot stands on a surface when its normal force exceeds this [N]
  double max_penetration_m = 0.05; ///< numerical: a foot deeper than this [m]
  double max_speed_mps = 20;       ///< numerical: a body speed above this [m/s]
  double max_angular_speed_rads = 50;  ///< numerical: a body angular speed above this [rad/s]
  double max_joint_speed_rads = 100;   ///< numerical: a joint speed above this [rad/s]
  double max_contact_force_mg = 10;    ///< numerical: a foot's normal force above this × m g [-]
  double settle_speed_mps = 0.01;  ///< success needs the body slower than this at the end [m/s]
  double settle_window_s = 0.2;    ///< ... as its mean speed over this last part of the programme [s]

  template <class V>
  void fields(V& v) {
    v("outcome.slip_m", slip_m, "m", 1e-5, 10, "slip: slide of a standing foot within one contact interval (touch-down to release)");
    v("outcome.fall_pos_m", fall_pos_m, "m", 1e-4, 10, "fall: body position error");
    v("outcome.fall_angle_deg", fall_angle_deg, "deg", 0.1, 180, "fall: body orientation error");
    v("outcome.no_contact_s", no_contact_s, "s", 1e-3, 100, "fall: time with no foot standing (normal force above outcome.stand_force_n)");
    v("outcome.stand_force_n", stand_force_n, "N", 0, 1e4, "normal force above which a foot stands on a surface");
    v("outcome.max_penetration_m", max_penetration_m, "m", 1e-4, 1, "numerical: foot penetration bound");
    v("outcome.max_speed_mps", max_speed_mps, "m/s", 0.1, 1e4, "numerical: body speed bound");
    v("outcome.max_angular_speed_rads", max_angular_speed_rads, "rad/s", 0.1, 1e5, "numerical: body angular speed bound");
    v("outcome.max_joint_speed_rads", max_joint_speed_rads, "rad/s", 0.1, 1e5, "numerical: joint speed bound");
    v("outcome.max_contact_force_mg", max_contact_force_mg, "-", 0.1, 1e4,
      "numerical: a foot's normal force above this many times the robot's weight");
    v("outcome.settle_speed_mps", settle_speed_mps, "m/s", 1e-5, 10, "success: mean body speed at the end");
    v("outcome.settle_window_s", settle_window_s, "s", 1e-3, 10, "success: window of that mean speed, ending with the programme");
  }
};

/// Perturbations; every random one is drawn from the run's seeded generator.
struct PerturbParams {
  double push_force_n = 0;           ///< push on the body [N]
  Vec3Value push_dir{1, 0, 0};       ///< world direction; [0, 0, 0] = random horizontal
  double push_start_s = 1.0;         ///< [s]
  double push_start_jitter_s = 0;    ///< uniform random delay added to the start [s]
  double push_duration_s = 0;        ///< [s]
  std::string push_stage;            ///< non-empty: the push starts at the middle of the first stage of this name (not at push_start_s)
  double noise_angle_rad = 0;        ///< Gaussian σ on measured φ [rad]
  double noise_rate_rads = 0;        ///< Gaussian σ on measured φ̇ [rad/s]
  double noise_attitude_rad = 0;     ///< Gaussian σ per component of the attitude reading's error rotation [rad]
  double noise_attitude_rate_rads = 0;  ///< Gaussian σ per component of the angular-rate reading [rad/s]
  double noise_attitude_tau_s = 0;   ///< correlation time of the attitude error (first-order Gauss–Markov); 0: white [s]
  double init_pos_sigma_m = 0;       ///< Gaussian σ of the initial body position offset (x, y) [m]
  double init_yaw_sigma_rad = 0;     ///< Gaussian σ of the initial body yaw offset [rad]
  double init_offset_y_m = 0;        ///< deterministic offset of the initial body position along its lateral axis (body y) [m]
  std::int64_t drive_joint = -1;     ///< derated drive: joint index 0..17, −1 none
  double drive_factor = 1.0;         ///< its U_max multiplier (0 = failed drive)
  double drive_all_factor = 1.0;     ///< U_max multiplier of every drive (derating; `hexclimb margin --kind umax`)
  Vec3Value drive_class_factor{1, 1, 1};  ///< U_max multiplier per joint class (α, β, γ)

  template <class V>
  void fields(V& v) {
    v("perturb.push.force_n", push_force_n, "N", 0, 1e5, "push on the body");
    v("perturb.push.dir", push_dir, "-", -1, 1, "push direction (world); [0,0,0] = random horizontal");
    v("perturb.push.start_s", push_start_s, "s", 0, 1e5, "push start");
    v("perturb.push.start_jitter_s", push_start_jitter_s, "s", 0, 1e5, "random delay added to the push start");
    v("perturb.push.duration_s", push_duration_s, "s", 0, 1e5, "push duration");
    v("perturb.push.stage", push_stage,
      "start the push at the middle of the first programme stage of this name instead of at perturb.push.start_s "
      "(its impulse is force_n x duration_s); empty: at start_s");
    v("perturb.noise.angle_rad", noise_angle_rad, "rad", 0, 1, "sensor noise on joint angles (Gaussian sigma)");
    v("perturb.noise.rate_rads", noise_rate_rads, "rad/s", 0, 100, "sensor noise on joint rates (Gaussian sigma)");
    v("perturb.noise.attitude_rad", noise_attitude_rad, "rad", 0, 1,
      "attitude sensor noise: Gaussian sigma per component of the error rotation");
    v("perturb.noise.attitude_rate_rads", noise_attitude_rate_rads, "rad/s", 0, 100,
      "attitude sensor noise on the body's angular rate (Gaussian sigma per component)");
    v("perturb.noise.attitude_tau_s", noise_attitude_tau_s, "s", 0, 1e4,
      "correlation time of the attitude error: a first-order Gauss-Markov process of sigma attitude_rad (an attitude "
      "filter's slowly changing tilt error); 0: white, a fresh error every step (core/control/sensors.hpp)");
    v("perturb.init.pos_sigma_m", init_pos_sigma_m, "m", 0, 1, "initial body position offset (Gaussian sigma, x and y)");
    v("perturb.init.yaw_sigma_rad", init_yaw_sigma_rad, "rad", 0, 1, "initial body yaw offset (Gaussian sigma)");
    v("perturb.init.offset_y_m", init_offset_y_m, "m", -1, 1,
      "deterministic offset of the initial body position along its lateral axis (body y, left positive)");
    v("perturb.drive.joint", drive_joint, "-", -1, 17, "derated drive: joint index 3(leg-1)+k, -1 none");
    v("perturb.drive.factor", drive_factor, "-", 0, 1, "U_max multiplier of the derated drive (0 = failed)");
    v("perturb.drive.all_factor", drive_all_factor, "-", 0, 1, "U_max multiplier of every drive (derating)");
    v("perturb.drive.class_factor", drive_class_factor, "-", 0, 1,
      "U_max multiplier of the alpha, beta and gamma drives [alpha, beta, gamma] (derating of one class)");
  }
};

/// U_max of joint `j` (index 3·(leg−1) + k) with the perturbations: the derated drive
/// (perturb.drive.joint, .factor), then every drive (.all_factor), then its class
/// (.class_factor[k]).  Factors of 1 leave U_max bit for bit unchanged [N·m].
inline double perturbed_u_max(double u_max, const PerturbParams& p, int j) {
  double u = u_max;
  if (j == p.drive_joint) u *= p.drive_factor;
  u *= p.drive_all_factor;
  u *= p.drive_class_factor[std::size_t(j % 3)];
  return u;
}

struct DriveSet {
  std::array<DriveParams, 3> cls;  ///< α, β, γ
  template <class V>
  void fields(V& v) {
    cls[0].fields(v, "alpha");
    cls[1].fields(v, "beta");
    cls[2].fields(v, "gamma");
  }
};

/// What the goal check sees at the end of the programme.
struct GoalView {
  BaseState body;
  std::array<FootContact, kLegs> feet;
  const std::vector<Obstacle>* obstacles;
};

/// What a ledge manoeuvre stores of its geometry and choice (sim --json "ledge", the runs
/// columns ledge_delta_a and ledge_variant).
struct LedgeFacts {
  double delta_a = 0;   ///< (h_pole − h_ledge) / a [-]
  std::string variant;  ///< the variant that ran: "side", "tilt" or "level"
};

/// A programme that cannot be built for this obstacle (SPEC §7): the run's outcome is
/// `unreachable` at `stage`, time 0, with the rule or the binding constraint in `detail` (a ledge
/// variant whose geometric rule does not apply: stage "variant").  The model's programme is then
/// only a stand at its start, for the tools that read it.
struct Unbuildable {
  std::string stage, detail;
};

struct Model {
  std::string manoeuvre;
  RobotModel robot;
  DriveSet drives;
  ContactParams contact;
  std::vector<Obstacle> obstacles;
  SimParams sim;
  OutcomeParams outcome;
  PerturbParams perturb;
  Programme programme;
  /// Empty string: goal reached (success); otherwise why not (→ timeout).
  std::function<std::string(const GoalView&)> goal;
  std::optional<LedgeFacts> ledge;  ///< set by ledge manoeuvres
  std::optional<Unbuildable> unbuildable;  ///< set: the run is unreachable at time 0 (see Unbuildable)
  BalanceParams balance;            ///< the middle legs' balance law (stages with Stage::balance; the beam)
};

}  // namespace hexclimb
