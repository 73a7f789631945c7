#pragma once
// Stage programmes (SPEC §4–6): a manoeuvre is a sequence of stages.  Each stage
// gives the programmed body pose (position + orientation, with velocity) as a
// function of time and, for each leg, stance (foot fixed in the world) or
// swing (from A to B on a step cycle).  The executor (core/sim) turns that
// into φ0(t), φ̇0(t) through inverse kinematics.
//
// A Programme is built once per run and never changes (part of the model).
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/model/robot.hpp"
#include "core/motion/step_cycle.hpp"

namespace hexclimb {

struct BodyPose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();            ///< body centre, world [m]
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< body → world
  Eigen::Vector3d v = Eigen::Vector3d::Zero();            ///< [m/s]
  Eigen::Vector3d w = Eigen::Vector3d::Zero();            ///< angular velocity, world [rad/s]
};

/// Body motion over a stage: t (absolute) → pose with velocity.
using BodyPath = std::function<BodyPose(double t)>;

/// λ-blended move from one pose to another over [t0, t0 + duration):
/// position linear in λ, orientation slerp in λ (SPEC §4 blending).
BodyPath blended_move(const BodyPose& from, const BodyPose& to, double t0, double duration);
/// Yaw of a pose's long axis (body x projected on the horizontal plane) [rad].
double heading_yaw(const Eigen::Quaterniond& q);
/// Body at rest.
BodyPath hold_pose(const BodyPose& at);
/// A body path from a pose law (position and orientation only): velocities by
/// central differences (h = 1 µs), for laws whose derivative is tedious to write.
BodyPath differentiated_path(std::function<BodyPose(double)> pose);
/// A one-parameter pose law run over a stage: over [t0, t0 + T) its parameter goes from s0
/// to s1, λ-blended (SPEC §4), so the body is at rest at both ends; outside the stage the
/// pose at the nearer end, at rest.
BodyPath staged_law(std::function<BodyPose(double s)> law, double s0, double s1, double t0, double T);

enum class LegMode { Stance, Swing };

/// The controller mode of the straightened middle legs (legs 3, 4) in a stage
/// (core/control/balance.hpp, the beam's balance pole; SPEC §6.4):
/// Off — their β drives track the programme as every other joint;
/// TwoFeet — β3 is driven by the stabilising law (PD on the centre of mass's deviation from
///   the support line, minus the straight leg's gravity moment), β4 follows as one rigid pole;
/// Return — on four feet: β3 is pulled back towards the straight pose, β4 follows.
enum class BalanceMode { Off, TwoFeet, Return };

struct LegPlan {
  LegMode mode = LegMode::Stance;
  Eigen::Vector3d foothold = Eigen::Vector3d::Zero();  ///< stance: fixed world point (support point + press) [m]
  Eigen::Vector3d press = Eigen::Vector3d::Zero();     ///< stance: its press into the support [m]
  /// Stance: a press that changes within the stage — `press` up to press_t0, then λ-blended to
  /// press_end by press_t1 (absolute times), press_end after (core/statics/stance_press.hpp).
  std::optional<Eigen::Vector3d> press_end;
  double press_t0 = 0, press_t1 = 0;  ///< [s]
  /// The press the foot stands at when the stage ends.
  const Eigen::Vector3d& final_press() const { return press_end ? *press_end : press; }
  StepCycle swing{};                                   ///< swing: A → B
  bool straighten = false;  ///< swing target may be out of reach on purpose (SPEC §4)
  /// Swing only: it ends off every support on purpose (a leg tucked in the air): the controller
  /// latches no foothold when the next stage starts, and the next swing starts where this one ends.
  bool airborne = false;
  /// Swing only: the target is carried with the programmed body, at `body_target` in the body
  /// frame (relative to the body centre) for the whole stage, instead of the step cycle A → B
  /// (a straightened leg held sideways while the body moves; A and B are where that point is
  /// at the stage's ends).
  bool carried = false;
  Eigen::Vector3d body_target = Eigen::Vector3d::Zero();  ///< carried: body frame [m]
};

/// Where a carried target is, and how fast it moves, for the body at `body`.
PointMotion carried_point(const BodyPose& body, const Eigen::Vector3d& body_target);

struct Stage {
  std::string name;   ///< used in failure_stage and events
  double t0 = 0, t1 = 0;  ///< [s]
  BodyPath body;
  std::array<LegPlan, kLegs> legs;
  bool expect_stance = true;  ///< at least one leg is meant to carry the robot
  /// Legs that must not touch any support in this stage (a straightened middle leg on the
  /// beam): a contact of such a foot is a `collision`.
  std::array<bool, kLegs> non_supporting{};
  BalanceMode balance = BalanceMode::Off;  ///< the middle legs' controller mode
};

struct ProgrammedLeg {
  Eigen::Vector3d world_p;  ///< [m]
  Eigen::Vector3d world_v;  ///< [m/s]
  LegMode mode;
  bool straighten;
};

struct ProgrammedState {
  int stage;  ///< index into Programme::stages
  BodyPose body;
  std::array<ProgrammedLeg, kLegs> legs;
};

/// What the controller latched at the current stage's start (core/control/foothold_latch.hpp):
/// per leg, where the foot is taken to stand on its support (a stance stands there plus its
/// press; a swing lifts off from there), and for a swing, the programmed point its release
/// starts from (the leg's last target, so that the release unloads the leg's whole servo
/// deflection, not only the programmed press).
struct FootLatch {
  std::array<std::optional<Eigen::Vector3d>, kLegs> stand{};         ///< [m]
  std::array<std::optional<Eigen::Vector3d>, kLegs> release_from{};  ///< [m]
  /// Outward normal of the support it leaves (zero: none).  (Eigen vectors are not
  /// zeroed by value-initialisation: filled explicitly.)
  std::array<Eigen::Vector3d, kLegs> release_normal = [] {
    std::array<Eigen::Vector3d, kLegs> z;
    for (auto& v : z) v.setZero();
    return z;
  }();
  double shear_share = 1.0;  ///< see StepCycle::shear_share
  /// A foot latched on landing: its programmed position at the end of its swing.  Its stance
  /// target moves from there to stand + press, λ-blended over ramp_s from the stage start, so
  /// that the load the latch gives it (the odometry's mean servo deflection) comes in without
  /// a jump in the joint targets [m].
  std::array<std::optional<Eigen::Vector3d>, kLegs> landed_from{};
  double ramp_s = 0.0;  ///< [s]; 0: the target is the latched foothold from the stage start
  /// Set by the controller during the stage: where a searching swing (StepCycle::search_m)
  /// met its support; its target stays there for the rest of the stage [m].
  std::array<std::optional<Eigen::Vector3d>, kLegs> touched{};
  /// The odometry's correction found at this stage's start (a searching swing met a support
  /// of the map away from where odometry put it): ramped in with λ over the stage, every
  /// stance foot stands at stand + press + shift·λ(t); the next latch carries it into its
  /// stands [m].
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
};

struct Programme {
  std::vector<Stage> stages;
  BodyPose initial_body;
  std::array<Eigen::Vector3d, kLegs> initial_feet;  ///< programmed footholds at t = 0, world [m]
  /// Where the physical feet start (joint angles at t = 0 come from their IK).
  /// Equal to initial_feet unless a stance is meant to build up its squeeze
  /// from the servo error (feet start on the surface, footholds are inside it).
  std::array<Eigen::Vector3d, kLegs> start_feet;

  /// A foot standing through a stage boundary whose press changes there moves its target
  /// from the old press to the new, λ-blended over this time from the stage start (0: at
  /// once; core/statics/stance_press.hpp sets it) [s].
  double press_blend_s = 0.0;

  double end_time() const { return stages.empty() ? 0 : stages.back().t1; }
  /// Stage index at t (the last stage for t past the end).
  int stage_at(double t) const;
  /// The programme at t.  Without `latch` (the nominal programme, as `check` and the statics
  /// read it) a touch-down search ends at its chord end B.  `latch` (optional): what the controller latched at the
  /// stage start; a leg with a `stand` value stands there (plus its press) instead
  /// of at its programmed point, and a swing lifts off from there, its release
  /// starting at `release_from` when given.
  ProgrammedState eval(double t, const FootLatch* latch = nullptr) const;
};

/// Builds a programme stage by stage, keeping track of the body pose and of
/// each foot's current programmed foothold.
class ProgrammeBuilder {
 public:
  ProgrammeBuilder(const BodyPose& body, const std::array<Eigen::Vector3d, kLegs>& feet);
  /// `start_feet`: physical foot positions at t = 0 on the support (see
  /// Programme::start_feet); the footholds are start_feet + press.
  ProgrammeBuilder(const BodyPose& body, const std::array<Eigen::Vector3d, kLegs>& start_feet,
                   const std::array<Eigen::Vector3d, kLegs>& press);

  struct Swing {
    int leg;                  ///< 0..5
    Eigen::Vector3d target;   ///< B (chord end), world [m]
    Eigen::Vector3d e_n;      ///< step plane orientation
    double height_m;          ///< apex above the chord [m]
    bool straighten = false;
    Eigen::Vector3d press = Eigen::Vector3d::Zero();  ///< the foot then stands at B + press [m]
    double chord_window = 0;    ///< see StepCycle::chord_window
    double press_fraction = 0;  ///< see StepCycle::press_fraction
    double release_lift_m = 0;  ///< see StepCycle::release_lift_m
    /// `target` is in the body frame, relative to the body centre, and carried with the
    /// body through the stage (LegPlan::carried); `straighten` should be set with it.
    bool carried = false;
    bool airborne = false;  ///< see LegPlan::airborne
  };

  /// A stage in which the body moves to `body_to` (λ-blended) while `swings` legs step.
  void stage(const std::string& name, double duration, const BodyPose& body_to, const std::vector<Swing>& swings);
  /// A stage with an explicit body path; `body_end` must equal path(t1).
  void stage_path(const std::string& name, double duration, BodyPath path, const BodyPose& body_end,
                  const std::vector<Swing>& swings);

  /// Appends stages built elsewhere (e.g. time_reversed ones): they must start at now()
  /// and from the builder's current footholds (a broken contract is a std::logic_error);
  /// the body then stands where the last one ends, each leg where its last swing lands.
  void append(std::vector<Stage> stages);
  /// append(), for stages built from footholds up to `max_gap_m` away from the builder's (an
  /// element built elsewhere, e.g. with presses shaped for another body pose): each leg keeps
  /// standing at its current foothold until its first swing, which lifts off from there.
  /// A larger gap is a std::logic_error.
  void append_from_here(std::vector<Stage> stages, double max_gap_m);

  double now() const { return t_; }
  const BodyPose& body() const { return body_; }
  /// The stages so far (a stage element's stages are the ones it appended).
  const std::vector<Stage>& stages() const { return prog_.stages; }
  /// The last stage appended, for a stage element to set its controller marks
  /// (Stage::non_supporting, Stage::balance).  @pre at least one stage.
  Stage& last_stage();
  /// Current stance foothold (chord end + press) and chord end of a leg.
  Eigen::Vector3d foot(int leg) const { return chord_[leg] + press_[leg]; }
  const Eigen::Vector3d& chord_end(int leg) const { return chord_[leg]; }
  Programme build() &&;

 private:
  Programme prog_;
  double t_ = 0;
  BodyPose body_;
  std::array<Eigen::Vector3d, kLegs> chord_;  ///< last chord end per leg (on the support) [m]
  std::array<Eigen::Vector3d, kLegs> press_;  ///< its press [m]
};

/// The stages in reverse time, the first starting at t0: in reverse order, each body path
/// run backwards (velocities negated), each swing from its touch-down point back to its
/// lift-off point (its presses and release/press shares swapped with them), each stance
/// where it was.  A reversed element ends in the stance it started from.
std::vector<Stage> time_reversed(const std::vector<Stage>& stages, double t0);

/// The stages moved rigidly by `T` (world → world): body poses, footholds, swing chords
/// and presses, step-plane orientations.  Used to place an element built in its own frame
/// (e.g. a descent built in front of the pole on the ground) somewhere else (beyond the
/// pole, onto a ledge top).
std::vector<Stage> transformed(const std::vector<Stage>& stages, const Eigen::Isometry3d& T);

/// Gait schedules as data (SPEC §5): which legs (0-based) swing together, in order.
struct GaitSchedule {
  std::string name;
  std::vector<std::vector<int>> groups;
};
GaitSchedule tripod_gait();           ///< (1,4,5), (2,3,6)
GaitSchedule gallop_gait();           ///< (5,6), (3,4), (1,2)
GaitSchedule modified_gallop_gait();  ///< (5,6), (3,4), (1,2), (3,4): middle legs twice as often
GaitSchedule diagonal_gait();         ///< (1,6), (2,5)

}  // namespace hexclimb
