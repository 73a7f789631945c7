// The statics of whole programmes: sampling, per-stage bounds, the run's JSON and its cache.
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "tests/sim/friction_failure.hpp"
#include "tests/sim/pole_rim.hpp"

#include "core/sim/programme_check.hpp"
#include "core/kinematics/leg.hpp"
#include "core/kinematics/robot_points.hpp"
#include "core/statics/programme_statics.hpp"
#include "core/statics/stance.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"

using namespace hexclimb;

namespace {
const char* kWalk = "configs/scenarios/walk.toml";
const char* kPole = "configs/scenarios/pole_climb.toml";
const std::vector<std::string> kShortPole = rim_climb({"pole.start=\"pole\"", "pole.until=\"cycles\"", "pole.cycles=1"});

bool same(const ProgrammeStatics& a, const ProgrammeStatics& b) {
  auto eq = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  if (!eq(a.min_friction, b.min_friction) || a.reason != b.reason || a.stages.size() != b.stages.size()) return false;
  for (std::size_t k = 0; k < a.stages.size(); ++k) {
    const StageStatics &x = a.stages[k], &y = b.stages[k];
    if (x.name != y.name || !eq(x.min_friction, y.min_friction) || !eq(x.time_s, y.time_s) || x.binding != y.binding ||
        x.standing != y.standing || x.samples != y.samples)
      return false;
  }
  return true;
}
}  // namespace

TEST(ProgrammeStatics, LevelWalkNeedsNoFrictionAndTiltedGravityNeedsTanTheta) {
  LoadedScenario sc = load_scenario(kWalk, {"walk.distance=0.5"});
  const ProgrammeStatics level = programme_statics(sc.model);
  EXPECT_EQ(level.min_friction, 0.0);
  ASSERT_EQ(level.stages.size(), sc.model.programme.stages.size());
  for (const StageStatics& s : level.stages) {
    EXPECT_GT(s.samples, 0) << s.name;
    EXPECT_EQ(s.min_friction, 0.0) << s.name;
    EXPECT_EQ(s.binding, "none");
  }
  // The settle stage (six feet on level ground) under gravity tilted 10° along x: tan 10°.
  ProgrammeStaticsOptions o;
  o.world_gravity = kGravity * Eigen::Vector3d(std::sin(10 * M_PI / 180), 0, -std::cos(10 * M_PI / 180));
  const ProgrammeStatics tilted = programme_statics(sc.model, o);
  ASSERT_EQ(tilted.stages.front().name, "settle");
  EXPECT_GE(tilted.stages.front().min_friction, std::tan(10 * M_PI / 180));
  EXPECT_LE(tilted.stages.front().min_friction, std::tan(10 * M_PI / 180) + 1e-3);
  EXPECT_NE(tilted.stages.front().binding.find("cone"), std::string::npos) << tilted.stages.front().binding;
  EXPECT_EQ(tilted.stages.front().standing, "1 2 3 4 5 6");
}

TEST(ProgrammeStatics, PressedPoleFootholdsStandOnTheSurfaceNotAtTheInset) {
  LoadedScenario sc = load_scenario(kPole, kShortPole);
  const ProgrammeStances st = programme_stances(sc.model);
  ASSERT_FALSE(st.samples.empty());
  const Obstacle* pole = nullptr;
  for (const Obstacle& o : sc.model.obstacles)
    if (o.name == "pole") pole = &o;
  ASSERT_NE(pole, nullptr);
  int on_pole = 0;
  for (const StaticsSample& s : st.samples)
    for (int leg = 0; leg < kLegs; ++leg)
      if (s.stance.standing[leg]) {
        EXPECT_NEAR(query(*pole, s.stance.world_p_contact[leg]).distance, 0.0, 1e-9);
        ++on_pole;
      }
  EXPECT_GT(on_pole, 1000);
}

TEST(ProgrammeStatics, ASwingsReleaseAndPressPhasesCountAsStanding) {
  LoadedScenario sc = load_scenario(kPole, kShortPole);  // pole.press_fraction = 0.2
  const Programme& prog = sc.model.programme;
  const ProgrammeStances st = programme_stances(sc.model, 0.005);
  int checked = 0;
  for (const StaticsSample& s : st.samples) {
    const Stage& stage = prog.stages[s.stage];
    int swinging = 0;
    for (const LegPlan& lp : stage.legs) swinging += lp.mode == LegMode::Swing;
    if (swinging != 2) continue;
    const double u = (s.t_s - stage.t0) / (stage.t1 - stage.t0);
    int standing = 0;
    for (bool b : s.stance.standing) standing += b;
    if (u > 0.02 && u < 0.18) {  // release
      EXPECT_EQ(standing, 6) << stage.name << " t " << s.t_s;
      ++checked;
    } else if (u > 0.82 && u < 0.98) {  // press
      EXPECT_EQ(standing, 6) << stage.name << " t " << s.t_s;
      ++checked;
    } else if (u > 0.3 && u < 0.7) {  // in the air
      EXPECT_EQ(standing, 4) << stage.name << " t " << s.t_s;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(ProgrammeStatics, PoleClimbHasAFiniteBoundBindingConesAndDrives) {
  // One climbing cycle from the pole.  Its bound binds the cones of the feet on the pole and the
  // beta drives that squeeze them (0.406 at 3.91 s); the dynamics bracket it: 0.05 below the bound
  // a foot on the pole slides (measured at 1.98 s, in the cycle before the bound's stance: the
  // dynamics need more than the statics' lower bound), at the documented k_f 1.0 it climbs.
  LoadedScenario sc = load_scenario(kPole, kShortPole);
  const ProgrammeStatics s = programme_statics(sc.model);
  ASSERT_TRUE(std::isfinite(s.min_friction)) << s.reason;
  EXPECT_NE(s.reason.find("cone"), std::string::npos) << s.reason;
  EXPECT_NE(s.reason.find("beta torque"), std::string::npos) << s.reason;
  int torque_bound = 0;
  for (const StageStatics& st : s.stages) torque_bound += st.binding.find("torque") != std::string::npos;
  EXPECT_GT(torque_bound, 0);
  const RunJson below = run_scenario({kPole, with(kShortPole, {"contact.friction=" + std::to_string(s.min_friction - 0.05)}), 0, "", 0});
  EXPECT_FALSE(below["success"].get<bool>());
  EXPECT_EQ(below["failure_mode"], "slip");
  EXPECT_EQ(test::slip_surface(below), "pole") << below["events"].dump();
  const double fail_t = below["failure_time_s"].get<double>();
  const auto worst = std::max_element(s.stages.begin(), s.stages.end(),
                                      [](const StageStatics& a, const StageStatics& b) { return a.min_friction < b.min_friction; });
  EXPECT_LE(fail_t, worst->time_s + 1.0) << "it fails by the bound's stage, not after it";
  const RunJson at1 = run_scenario({kPole, with(kShortPole, {"contact.friction=1.0"}), 0, "", 0});
  EXPECT_TRUE(at1["success"].get<bool>()) << at1["failure_mode"] << " in " << at1["failure_stage"];
  EXPECT_LT(s.min_friction, 1.0);
}

TEST(ProgrammeStatics, IsAPureFunctionOfItsDigestedInput) {
  // With the manoeuvre's own presses: designed ones (control.stance_press = "statics") make the
  // programme itself depend on the gains and the contact stiffness (checked at the end).
  std::vector<std::string> insets = kShortPole;
  insets.push_back("control.stance_press=\"inset\"");
  LoadedScenario a = load_scenario(kPole, insets);
  std::vector<std::string> other = insets;
  other.insert(other.end(), {"contact.friction=0.3", "contact.stiffness=1.2e5", "perturb.noise.angle_rad=0.001",
                             "drive.beta.kp=900", "perturb.init.pos_sigma_m=0.003"});
  LoadedScenario b = load_scenario(kPole, other);
  const StaticsInput ia = statics_input(a.model), ib = statics_input(b.model);
  EXPECT_EQ(statics_digest(ia), statics_digest(ib)) << "friction, contact, gains and noise do not enter";
  EXPECT_EQ(statics_key(a.model), statics_key(b.model)) << "nor into the cache's key";
  EXPECT_TRUE(same(programme_statics(ia), programme_statics(ia)));
  EXPECT_TRUE(same(programme_statics(ia), programme_statics(ib)));
  // What enters: the drive limits, a derated drive, the robot, the programme.
  for (const char* change : {"drive.beta.u_max=60", "perturb.drive.joint=7", "robot.shank_mass=0.7", "pole.x_star=0.032"}) {
    std::vector<std::string> o = insets;
    o.push_back(change);
    if (std::string(change).rfind("perturb.drive.joint", 0) == 0) o.push_back("perturb.drive.factor=0.5");
    const LoadedScenario c = load_scenario(kPole, o);
    EXPECT_NE(statics_digest(statics_input(c.model)), statics_digest(ia)) << change;
    EXPECT_NE(statics_key(c.model), statics_key(a.model)) << change;
  }
  // The key also changes with the surfaces the feet stand on and with the sampling.
  std::vector<std::string> wider = insets;
  wider.push_back("pole.radius=0.11");
  EXPECT_NE(statics_key(load_scenario(kPole, wider).model), statics_key(a.model));
  ProgrammeStaticsOptions fine;
  fine.sample_s = 0.005;
  EXPECT_NE(statics_key(a.model, fine), statics_key(a.model));
  std::vector<std::string> designed = kShortPole, designed_other = kShortPole;
  designed.push_back("control.stance_press=\"statics\"");
  designed_other.insert(designed_other.end(), {"control.stance_press=\"statics\"", "drive.beta.kp=900"});
  EXPECT_NE(statics_key(load_scenario(kPole, designed).model), statics_key(load_scenario(kPole, designed_other).model));
}

TEST(ProgrammeStatics, AFailedDriveOfASwingingLegIsInfiniteAndNamed) {
  std::vector<std::string> o = kShortPole;
  o.insert(o.end(), {"perturb.drive.joint=7", "perturb.drive.factor=0"});  // leg 3 beta
  const ProgrammeStatics s = programme_statics(load_scenario(kPole, o).model);
  EXPECT_TRUE(std::isinf(s.min_friction));
  EXPECT_NE(s.reason.find("leg 3 beta"), std::string::npos) << s.reason;
}

TEST(ProgrammeStatics, AnUnreachableInitialStanceHasNoStances) {
  LoadedScenario sc = load_scenario(kWalk, {"walk.body_height=0.7"});
  const ProgrammeStatics s = programme_statics(sc.model);
  EXPECT_TRUE(std::isnan(s.min_friction));
  EXPECT_NE(s.reason.find("no stances: initial stance"), std::string::npos) << s.reason;
  const RunJson j = statics_json(s);
  EXPECT_TRUE(j["min_friction"].is_null());
  EXPECT_TRUE(j["per_stage"].is_array());
}

TEST(ProgrammeStatics, SampleStaticsNeverExceedTheirStagesBound) {
  LoadedScenario sc = load_scenario(kPole, kShortPole);
  const StaticsInput in = statics_input(sc.model);
  const ProgrammeStatics s = programme_statics(in);
  const std::vector<SampleStatics> per = sample_statics(in);
  ASSERT_EQ(per.size(), in.stances.samples.size());
  // Each stage's bound is the largest μ* of its samples, at the first sample reaching it, as
  // visiting them in time order finds it (programme_statics visits them coarse to fine).
  std::vector<double> stage_max(s.stages.size(), -1.0), stage_at(s.stages.size(), NAN);
  for (std::size_t k = 0; k < per.size(); ++k) {
    const int st = in.stances.samples[k].stage;
    if (per[k].min_friction > stage_max[st]) {
      stage_max[st] = per[k].min_friction;
      stage_at[st] = in.stances.samples[k].t_s;
    }
  }
  for (std::size_t k = 0; k < s.stages.size(); ++k) {
    EXPECT_EQ(stage_max[k], s.stages[k].min_friction) << k;
    EXPECT_EQ(stage_at[k], s.stages[k].time_s) << k;
  }
}

TEST(ProgrammeStatics, CheckShowsTheLargestMuStarPerStageName) {
  const auto rows = check_scenario(kPole, kShortPole, 0.01);
  const ProgrammeStatics s = programme_statics(load_scenario(kPole, kShortPole).model);
  for (const auto& r : rows) {
    double worst = 0;
    for (const StageStatics& st : s.stages)
      if (st.name == r.stage) worst = std::max(worst, st.min_friction);
    EXPECT_EQ(r.min_friction, worst) << r.stage;
  }
}

TEST(RunStatics, JsonCarriesTheBoundAndIsBitIdenticalWithOrWithoutTheCache) {
  statics_cache_clear();
  std::vector<std::string> o = kShortPole;
  o.push_back("contact.friction=0.9");
  const RunJson first = run_scenario({kPole, o, 0, "", 0});
  ASSERT_TRUE(first.contains("statics"));
  const RunJson& st = first["statics"];
  const ProgrammeStatics direct = programme_statics(load_scenario(kPole, o).model);
  EXPECT_EQ(st.dump(), statics_json(direct).dump());
  EXPECT_EQ(st["per_stage"].size(), direct.stages.size());
  EXPECT_EQ(statics_cache_stats().misses, 1);
  // Another friction, the same programme: served from the cache, the same bytes.
  o.back() = "contact.friction=0.5";
  const RunJson second = run_scenario({kPole, o, 0, "", 0});
  EXPECT_EQ(statics_cache_stats().hits, 1);
  EXPECT_EQ(second["statics"].dump(), st.dump());
  // The rest of the result is the run's own.
  EXPECT_TRUE(first["events"].is_array());
  EXPECT_EQ(physical_part(run_scenario({kPole, o, 0, "", 0})).dump(), physical_part(second).dump());
}

TEST(RunStatics, ConcurrentCachedComputationsEqualSerialOnes) {
  statics_cache_clear();
  std::vector<std::vector<std::string>> variants;
  for (const char* x : {"pole.x_star=0.03", "pole.x_star=0.031", "pole.x_star=0.029", "pole.x_star=0.03"}) {
    variants.push_back(kShortPole);
    variants.back().push_back(x);
  }
  std::vector<ProgrammeStatics> serial;
  for (const auto& v : variants) serial.push_back(programme_statics(load_scenario(kPole, v).model));
  std::vector<std::shared_ptr<const ProgrammeStatics>> par(variants.size());
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < variants.size(); ++k)
    threads.emplace_back([&, k] { par[k] = programme_statics_cached(load_scenario(kPole, variants[k]).model); });
  for (auto& t : threads) t.join();
  for (std::size_t k = 0; k < variants.size(); ++k) EXPECT_TRUE(same(*par[k], serial[k])) << k;
}

// control.stance_press = "statics" (core/statics/stance_press.hpp): at each designed stage's middle,
// the drives' static torques at the programmed pose — χ1 (φ0 − φ), φ0 the IK of the target
// (stand + press), φ that of the foot where the LP's force puts it (stand − f/c_n) — are the
// LP's torques g − Jᵀ f, within the shared U_max.  The inset presses make other torques.
TEST(StancePress, DesignedPressesMakeTheDrivesProduceTheStaticsForces) {
  std::vector<std::string> insets = kShortPole;
  insets.push_back("control.stance_press=\"inset\"");
  const LoadedScenario inset = load_scenario(kPole, insets);
  std::vector<std::string> sets = kShortPole;
  sets.push_back("control.stance_press=\"statics\"");
  sets.push_back("control.stance_press_at=\"middle\"");
  const LoadedScenario designed = load_scenario(kPole, sets);
  const Model& m = designed.model;
  EXPECT_GT(m.programme.press_blend_s, 0.0);
  const ProgrammeStances stances = programme_stances(m, 0.05);
  std::array<double, kJoints> u_max = drive_limits(m.drives);
  for (double& u : u_max) u *= m.sim.stance_press_share;
  StaticsSolver solver;
  int checked = 0, inset_off = 0;
  std::vector<const StaticsSample*> middle(m.programme.stages.size(), nullptr);  // the sample nearest each stage's middle
  for (const StaticsSample& smp : stances.samples) {
    const Stage& st = m.programme.stages[std::size_t(smp.stage)];
    const StaticsSample*& best = middle[std::size_t(smp.stage)];
    if (smp.unreachable_leg < 0 && (!best || std::fabs(smp.t_s - (st.t0 + st.t1) / 2) < std::fabs(best->t_s - (st.t0 + st.t1) / 2)))
      best = &smp;
  }
  for (const StaticsSample* at : middle) {
    if (!at) continue;
    const StaticsSample& smp = *at;
    const Stage& st = m.programme.stages[std::size_t(smp.stage)];
    const StaticsProblem p = stance_problem(m.robot, u_max, smp.stance);
    const LeastFriction lf = solver.least_friction(p);
    if (!std::isfinite(lf.mu)) continue;
    const BodyPose body{smp.stance.world_p_body, smp.stance.world_q_body};
    for (std::size_t c = 0; c < p.contacts.size(); ++c) {
      const int leg = p.contacts[c].leg;
      const LegPlan& lp = st.legs[std::size_t(leg)];
      if (lp.mode != LegMode::Stance) continue;
      const Eigen::Vector3d stand = lp.foothold - lp.press, f = lf.forces[c];
      const LegGeometry g = leg_geometry(m.robot, leg);
      auto ik = [&](const Eigen::Vector3d& w) {
        return leg_ik(g, body.q.conjugate() * (w - body.p) - m.robot.body_p_attach[leg], 0.0).q;
      };
      const Eigen::Vector3d phi = ik(stand - f / m.sim.design_contact_stiffness);
      const Eigen::Vector3d inset_phi0 = ik(stand + inset.model.programme.stages[std::size_t(smp.stage)].legs[std::size_t(leg)].press);
      const Eigen::Vector3d phi0 = ik(lp.foothold);
      for (int k = 0; k < 3; ++k) {
        const StaticsJoint& j = p.joints[std::size_t(3 * leg + k)];
        const double want = j.g_nm - j.world_a.dot(f);
        const double made = m.drives.cls[std::size_t(k)].kp * (phi0[k] - phi[k]);
        EXPECT_NEAR(made, want, 1e-6 * u_max[std::size_t(3 * leg + k)]) << st.name << " leg " << leg + 1 << " joint " << k;
        EXPECT_LE(std::fabs(want), u_max[std::size_t(3 * leg + k)] * (1 + 1e-9));
        const double inset_made = m.drives.cls[std::size_t(k)].kp * (inset_phi0[k] - phi[k]);
        inset_off += std::fabs(inset_made - want) > 0.03 * u_max[std::size_t(3 * leg + k)] + 0.5;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 30);
  EXPECT_GT(inset_off, checked / 4);  // the inset presses make other torques: the design changed them
}

// control.stance_press_at = "ends": each squeezing stage is designed at two stances, and its
// stance targets blend between them.  At both design times the nominal programme's target
// (Programme::eval) makes the drives produce that stance's LP torques exactly; a foot landing
// in the stage is designed at its last stance (press_B).  From the ground, where the body turns
// by 30 deg per transition stage.
TEST(StancePress, DesignedAtBothEndsTheTargetsMakeEachEndsStaticsForces) {
  // The least-friction design (control.stance_press_min_n's reserve off: the reserve's own LP is
  // Statics.TheLargestReserveOnEveryFoot..., its effect OntoTop.OverFrictions0_5To3...).
  const std::vector<std::string> sets = rim_climb({"pole.until=\"cycles\"", "pole.cycles=1", "control.stance_press=\"statics\"",
                                                   "control.stance_press_at=\"ends\"", "control.stance_press_min_n=0"});
  const LoadedScenario designed = load_scenario(kPole, sets);
  const Model& m = designed.model;
  const ProgrammeStances stances = programme_stances(m, 0.05);
  std::array<double, kJoints> u_max = drive_limits(m.drives);
  for (double& u : u_max) u *= m.sim.stance_press_share;
  int ends = 0, checked = 0, landings = 0, moved = 0;
  // The drives' static torque at a stance for a foot standing at `stand` with target `target`, against the LP's.
  auto expect_made = [&](const StaticsSample& smp, int leg, const Eigen::Vector3d& stand, const Eigen::Vector3d& target,
                         const std::string& what) {
    const StaticsProblem p = stance_problem(m.robot, u_max, smp.stance);
    StaticsSolver solver;
    const LeastFriction lf = solver.least_friction(p);
    ASSERT_TRUE(std::isfinite(lf.mu)) << what;
    for (std::size_t c = 0; c < p.contacts.size(); ++c) {
      if (p.contacts[c].leg != leg) continue;
      const Eigen::Vector3d f = lf.forces[c];
      const LegGeometry g = leg_geometry(m.robot, leg);
      auto ik = [&](const Eigen::Vector3d& w) {
        return leg_ik(g, smp.stance.world_q_body.conjugate() * (w - smp.stance.world_p_body) - m.robot.body_p_attach[leg],
                      smp.stance.q[std::size_t(leg)][0])
            .q;
      };
      // The joint angles at which the drives make the LP's torques χ1 (φ0 − φ) = g − Jᵀ f exactly,
      // and the foot there: the target must be that point.  (Compared as points: within 1 mm of
      // its α axis, as a pole foot nearly is, the IK takes α from its hint.)
      Eigen::Vector3d phi0 = ik(stand - f / m.sim.design_contact_stiffness);
      for (int k = 0; k < 3; ++k) {
        const StaticsJoint& j = p.joints[std::size_t(3 * leg + k)];
        const double want = j.g_nm - j.world_a.dot(f);
        EXPECT_LE(std::fabs(want), u_max[std::size_t(3 * leg + k)] * (1 + 1e-9)) << what << " joint " << k;
        phi0[k] += want / m.drives.cls[std::size_t(k)].kp;
        ++checked;
      }
      const Eigen::Vector3d at = smp.stance.world_p_body +
                                 smp.stance.world_q_body * (m.robot.body_p_attach[leg] + leg_fk(g, phi0));
      // Within 0.1 mm: where the LP's optimum is not unique, a re-solve may pick a distribution a
      // few tenths of a newton away (measured: 0.02 N, 15 µm of target); a target from the wrong
      // design stance or press is millimetres off.
      EXPECT_NEAR((target - at).norm(), 0, 1e-4) << what << " at " << smp.t_s << " s";
      return;
    }
    ADD_FAILURE() << what << ": not standing in its design stance";
  };
  auto sample_at = [&](double t) -> const StaticsSample* {
    for (const StaticsSample& smp : stances.samples)
      if (std::fabs(smp.t_s - t) < 1e-9) return &smp;
    return nullptr;
  };
  for (std::size_t k = 0; k < m.programme.stages.size(); ++k) {
    const Stage& st = m.programme.stages[k];
    for (int leg = 0; leg < kLegs; ++leg) {
      const LegPlan& lp = st.legs[std::size_t(leg)];
      const std::string what = st.name + " (stage " + std::to_string(k) + ") leg " + std::to_string(leg + 1);
      if (lp.mode == LegMode::Stance && lp.press_end) {
        ++ends;
        const Eigen::Vector3d stand = lp.foothold - lp.press;
        moved += (*lp.press_end - lp.press).norm() > 1e-3;
        EXPECT_GE(lp.press_t0, st.t0 + m.programme.press_blend_s - 1e-12) << what;
        EXPECT_LT(lp.press_t0, lp.press_t1) << what;
        EXPECT_LE(lp.press_t1, st.t1) << what;
        const StaticsSample* b = sample_at(lp.press_t1);
        ASSERT_NE(b, nullptr) << what;
        EXPECT_NEAR((m.programme.eval(lp.press_t1).legs[std::size_t(leg)].world_p - (stand + *lp.press_end)).norm(), 0, 1e-12) << what;
        expect_made(*b, leg, stand, m.programme.eval(lp.press_t1).legs[std::size_t(leg)].world_p, what + " end");
        if (const StaticsSample* a = sample_at(lp.press_t0)) {
          EXPECT_NEAR((m.programme.eval(lp.press_t0).legs[std::size_t(leg)].world_p - lp.foothold).norm(), 0, 1e-12) << what;
          expect_made(*a, leg, stand, m.programme.eval(lp.press_t0).legs[std::size_t(leg)].world_p, what + " start");
        }
      }
      if (lp.mode == LegMode::Swing && lp.swing.press_B.norm() > 0 && !lp.carried) {
        const StaticsSample* last = nullptr;
        for (const StaticsSample& smp : stances.samples)
          if (smp.stage == int(k) && smp.unreachable_leg < 0 && (!last || smp.t_s > last->t_s)) last = &smp;
        if (!last || !last->stance.standing[std::size_t(leg)]) continue;
        bool squeezing = false;
        for (int j = 0; j < kLegs; ++j) squeezing |= last->stance.standing[std::size_t(j)] && std::fabs(last->stance.world_n[std::size_t(j)].z()) < 0.9;
        if (!squeezing) continue;
        ++landings;
        const Eigen::Vector3d stand = last->stance.world_p_contact[std::size_t(leg)] +
                                      m.robot.p.foot_radius * last->stance.world_n[std::size_t(leg)];
        EXPECT_LT((stand - lp.swing.B).norm(), 0.01) << what;  // the support stopped it (nearly) at B
        expect_made(*last, leg, stand, lp.swing.B + lp.swing.press_B, what + " landing");
      }
    }
  }
  EXPECT_GT(ends, 20);
  EXPECT_GT(moved, ends / 4);  // the body moves within these stages: the two designs differ by millimetres
  EXPECT_GT(landings, 4);
  EXPECT_GT(checked, 100);
}

namespace {
/// Every stance foothold and press of two programmes bit for bit (the design's output).
void expect_same_design(const Programme& a, const Programme& b, const std::string& what) {
  ASSERT_EQ(a.stages.size(), b.stages.size()) << what;
  int differ = 0;
  for (std::size_t k = 0; k < a.stages.size(); ++k)
    for (int leg = 0; leg < kLegs; ++leg) {
      const LegPlan &x = a.stages[k].legs[std::size_t(leg)], &y = b.stages[k].legs[std::size_t(leg)];
      differ += x.foothold != y.foothold || x.press != y.press || x.press_end.has_value() != y.press_end.has_value() ||
                (x.press_end && *x.press_end != *y.press_end) || x.swing.press_B != y.swing.press_B;
    }
  EXPECT_EQ(differ, 0) << what;
}
/// The programme's sampled stances (statics_digest with one drive-limit set for both).
std::string stances_digest(const Model& m) {
  StaticsInput in = statics_input(m);
  in.u_max = drive_limits(m.drives);
  return statics_digest(in);
}
}  // namespace

// SPEC §4: a derated or failed drive (perturb.drive.*) is a perturbation the controller has no
// sensor for.  The presses are designed for the drives as built; only the motors' clamp (the
// drive law's U_max) and the run's statics (what the robot can hold) see the derating.
TEST(StancePress, DesignsForTheDrivesAsBuiltNotForAHiddenFault) {
  const std::vector<std::string> sets = rim_climb({"pole.start=\"pole\"", "pole.until=\"cycles\"", "pole.cycles=1",
                                                   "control.stance_press=\"statics\""});
  const LoadedScenario nominal = load_scenario(kPole, sets);
  for (const std::vector<std::string>& fault : std::vector<std::vector<std::string>>{
           {"perturb.drive.all_factor=0.8"}, {"perturb.drive.joint=7", "perturb.drive.factor=0"},
           {"perturb.drive.class_factor=[1.0, 0.5, 1.0]"}}) {
    const LoadedScenario faulty = load_scenario(kPole, with(sets, fault));
    expect_same_design(nominal.model.programme, faulty.model.programme, fault.front());
    EXPECT_EQ(stances_digest(nominal.model), stances_digest(faulty.model)) << fault.front();
    EXPECT_NE(statics_key(nominal.model), statics_key(faulty.model)) << fault.front() << ": the run's statics see the motors";
  }
  // The clamp does see it: the climb's beta drives peak near 61 N m of their 80, so at 0.6 (48 N m)
  // the same programme saturates, measured against the derated U_max.
  const RunJson a = run_scenario({kPole, sets, 1, "", 0});
  const RunJson b = run_scenario({kPole, with(sets, {"perturb.drive.all_factor=0.6"}), 1, "", 0});
  const double sat_a = a["saturation_s"]["total"].get<double>(), sat_b = b["saturation_s"]["total"].get<double>();
  EXPECT_GT(a["torque_peak_nm"]["beta"].get<double>(), 0.6 * 80);
  EXPECT_EQ(sat_a, 0.0);
  EXPECT_GT(sat_b, 0.0);
  EXPECT_EQ(b["max_u_over_umax"].get<double>(), 1.0);
}

// control.contact_stiffness is the controller's c_n (the designed presses stand F/c_n inside the
// surface); contact.stiffness is the physics'.  Sweeping the physics leaves the design alone.
TEST(StancePress, DesignsWithItsOwnNominalContactStiffness) {
  const std::vector<std::string> sets = rim_climb({"pole.start=\"pole\"", "pole.until=\"cycles\"", "pole.cycles=1",
                                                   "control.stance_press=\"statics\""});
  const LoadedScenario nominal = load_scenario(kPole, sets);
  EXPECT_EQ(nominal.model.sim.design_contact_stiffness, nominal.model.contact.stiffness);  // configs/robot.toml: both 1e5
  const LoadedScenario stiffer = load_scenario(kPole, with(sets, {"contact.stiffness=3e5", "sim.dt_guard=false"}));  // loaded, not run
  expect_same_design(nominal.model.programme, stiffer.model.programme, "contact.stiffness=3e5");
  const LoadedScenario told = load_scenario(kPole, with(sets, {"control.contact_stiffness=3e5"}));
  int moved = 0;
  for (std::size_t k = 0; k < told.model.programme.stages.size(); ++k)
    for (int leg = 0; leg < kLegs; ++leg)
      moved += (told.model.programme.stages[k].legs[std::size_t(leg)].press -
                nominal.model.programme.stages[k].legs[std::size_t(leg)].press).norm() > 1e-4;
  EXPECT_GT(moved, 10) << "the controller's own figure moves the presses (F/c_n: 0.4 mm per 60 N less at 3e5)";
}

// A stance press that changes within a stage runs backwards in the time-reversed stage.
TEST(StancePress, AChangingPressRunsBackwardsInTheReversedStage) {
  Stage s;
  s.name = "x";
  s.t0 = 1.0;
  s.t1 = 3.0;
  s.body = hold_pose(BodyPose{});
  for (int leg = 0; leg < kLegs; ++leg) {
    LegPlan& lp = s.legs[std::size_t(leg)];
    lp.press = Eigen::Vector3d(0.001 * leg, 0, -0.002);
    lp.foothold = Eigen::Vector3d(0.1 * leg, 0.2, 0) + lp.press;
  }
  s.legs[2].press_end = Eigen::Vector3d(0.004, -0.003, 0.001);
  s.legs[2].press_t0 = 1.5;
  s.legs[2].press_t1 = 2.2;
  Programme fwd, back;
  fwd.stages = {s};
  back.stages = time_reversed(fwd.stages, 10.0);
  // Exactly outside the press's change; inside it within the λ profile's asymmetry (λ = 1 at 0.98 of it).
  const double change = (*s.legs[2].press_end - s.legs[2].press).norm();
  for (double t : {1.0, 1.4, 1.5, 1.6, 1.9, 2.1, 2.2, 2.5, 3.0}) {
    const Eigen::Vector3d a = fwd.eval(t).legs[2].world_p, b = back.eval(10.0 + (3.0 - t)).legs[2].world_p;
    EXPECT_NEAR((a - b).norm(), 0, (t < 1.5 || t > 2.2) ? 1e-12 : 0.03 * change) << t;
  }
  EXPECT_GT((fwd.eval(1.0).legs[2].world_p - fwd.eval(3.0).legs[2].world_p).norm(), 0.004);
}

TEST(ProgrammeStatics, ATorqueShareIsTheSameAsScaledDrivesAndNeedsAtLeastTheFullDrivesFriction) {
  // What presses designed at control.stance_press_share = 0.7 leave to the distribution: every U_max
  // at 70 %.  The same as setting the scaled limits by hand, and never less friction than the full drives.
  const ProgrammeStatics full = statics_scenario(kPole, kShortPole, 0.05);
  const ProgrammeStatics share = statics_scenario(kPole, kShortPole, 0.05, "", 0.7);
  std::vector<std::string> by_hand = kShortPole;
  for (const char* s : {"drive.alpha.u_max=35", "drive.beta.u_max=56", "drive.gamma.u_max=35"}) by_hand.push_back(s);
  const ProgrammeStatics hand = statics_scenario(kPole, by_hand, 0.05);
  ASSERT_EQ(share.stages.size(), full.stages.size());
  EXPECT_TRUE(same(share, hand));
  bool more = false;
  for (std::size_t k = 0; k < full.stages.size(); ++k) {
    if (std::isnan(full.stages[k].min_friction)) continue;
    EXPECT_GE(share.stages[k].min_friction, full.stages[k].min_friction - 1e-9) << full.stages[k].name;
    more |= share.stages[k].min_friction > full.stages[k].min_friction + 1e-3;
  }
  EXPECT_TRUE(more);  // the rim climb's squeeze is torque-limited somewhere
  try {
    statics_scenario(kPole, kShortPole, 0.05, "", 1.5);
    FAIL() << "a share of 1.5 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--torque-share must lie in (0, 1], got 1.5"), std::string::npos) << e.what();
  }
}
