#pragma once
// The statics of a stage programme: the least friction μ* of every sampled
// stance (core/statics/least_friction.hpp), the largest per stage, and the
// programme's static bound (the largest of all).  Purely kinematic: the
// programme, the robot and the drives' limits decide it; friction, noise,
// seeds and the dynamics do not.
//
// A sample's stance: the programmed body pose; joint angles by IK of where
// each foot can physically be (a stance foot on its support point, its press
// into the surface removed, as `hexclimb check` places it); standing feet:
// stance feet, and swing feet while programmed at a chord end (a swing's
// release and press phases, which carry load in the simulation), each if its
// centre lies within 1 cm of touching a surface.  The contact point is the
// surface point under the foot centre (not the inset target).
//
// What μ* means: the LP picks the best force distribution; the servo does not
// get to choose one, so μ* is a lower bound on the friction the robot needs.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/sim/model.hpp"
#include "core/statics/least_friction.hpp"
#include "core/statics/stance.hpp"

namespace hexclimb {

constexpr double kStaticsSampleS = 0.01;  ///< default sampling period of the statics [s]

struct StaticsSample {
  double t_s = 0;                ///< [s]
  int stage = 0;                 ///< index into Programme::stages
  Stance stance;
  int unreachable_leg = -1;      ///< 0..5: this leg's programmed foot is out of reach (no such stance)
};

/// The sampled stances of a programme: t = k · sample_s up to its end, plus the
/// middle of any stage no grid time falls in.  Empty with `no_stances` set
/// when the programme has none (no stage; the initial stance out of reach).
struct ProgrammeStances {
  std::vector<StaticsSample> samples;
  std::string no_stances;
};
ProgrammeStances programme_stances(const Model& m, double sample_s = kStaticsSampleS);

struct StageStatics {
  std::string name;
  double t0 = 0, t1 = 0;       ///< [s]
  int samples = 0;
  double min_friction = NAN;   ///< the largest μ* over the stage's stances (+inf: none enough; NaN: no sample)
  double time_s = NAN;         ///< when it first occurs [s]
  std::string standing;        ///< the feet standing then, e.g. "1 4 5"
  std::string binding;         ///< what binds then: "foot 3 cone, leg 3 beta torque", "none", or why μ* = ∞
};

struct ProgrammeStatics {
  double min_friction = NAN;   ///< the static bound: largest μ* over every stance (+inf: none enough; NaN: no stances)
  std::string reason;          ///< where and what binds (stage, time, binding), or why there are no stances
  std::vector<StageStatics> stages;  ///< one per stage of the programme, in order
  int lps = 0;                 ///< LPs Clp solved
  int certified = 0;           ///< feasibility questions the previous basis answered without Clp
};

struct ProgrammeStaticsOptions {
  double sample_s = kStaticsSampleS;  ///< [s]
  Eigen::Vector3d world_gravity = Eigen::Vector3d(0, 0, -kGravity);  ///< tests may tilt it [m/s²]
  StaticsOptions lp{};
};

/// Everything the statics of a programme depends on, as sampled.
struct StaticsInput {
  RobotModel robot;
  std::array<double, kJoints> u_max{};  ///< [N·m], derated drives included
  std::vector<std::string> stage_names;
  std::vector<std::array<double, 2>> stage_times;  ///< (t0, t1) [s]
  ProgrammeStances stances;
  ProgrammeStaticsOptions opts;
};
StaticsInput statics_input(const Model& m, const ProgrammeStaticsOptions& opts = {});

/// 128-bit digest (32 hex digits) of every bit of a StaticsInput: the key of a
/// cache of programme_statics, which is a pure function of it.
std::string statics_digest(const StaticsInput& in);

/// 128-bit key (32 hex digits) of everything statics_input(m, opts) is made from — the robot's
/// parameters, the drive limits, where the obstacles' surfaces are, every stage's name, times
/// and leg plans, the body path's poses at the sample times, the options — without solving
/// the IK or finding the surfaces under the feet: a cache of programme_statics keyed by it
/// costs a fraction of sampling the stances.  Equal keys give equal StaticsInputs.
std::string statics_key(const Model& m, const ProgrammeStaticsOptions& opts = {});

/// Per-stage bounds.  Each stance is solved only as far as it can raise its
/// stage's maximum (one LP at that maximum when it cannot), then the binding
/// constraints of each stage's worst stance are found by relaxation.  The stances of a
/// stage are visited coarse to fine (every 16th, every 4th, then the rest), so that the
/// maximum is found early; the result is that of visiting them in time order.
ProgrammeStatics programme_statics(const StaticsInput& in);
ProgrammeStatics programme_statics(const Model& m, const ProgrammeStaticsOptions& opts = {});

/// μ* of every sample by full bisection, with its reason when ∞ (for --csv).
struct SampleStatics {
  double min_friction;
  std::string reason;
};
std::vector<SampleStatics> sample_statics(const StaticsInput& in);

/// "1 2 4" (leg numbers of the standing feet).
std::string standing_feet(const Stance& s);

}  // namespace hexclimb
