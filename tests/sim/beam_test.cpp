// beam (SPEC §6.4): the scenario's placement and input errors, the balance pole in the
// dynamics (the default, the law off, an initial offset, a lateral push), the middle legs'
// stops, and the statics of its two- and four-foot stances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/control/balance.hpp"
#include "core/sim/params.hpp"
#include "core/statics/least_friction.hpp"
#include "core/statics/programme_statics.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"

using namespace hexclimb;

namespace {
const char* kBeam = "configs/scenarios/beam.toml";

std::string input_error(const std::vector<std::string>& overrides) {
  try {
    load_scenario(kBeam, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
std::string outcome(const RunJson& r) {
  return r["failure_mode"].dump() + " " + r["failure_stage"].dump() + " " + r["failure_time_s"].dump();
}
/// The largest value of a balance metric over the stages where the law ran.
double balance_peak(const RunJson& r, const std::string& key) {
  double v = 0;
  if (r.contains("stage_balance"))
    for (const auto& [stage, e] : r["stage_balance"].items()) v = std::max(v, e[key].get<double>());
  return v;
}
double balance_total(const RunJson& r, const std::string& key) {
  double v = 0;
  if (r.contains("stage_balance"))
    for (const auto& [stage, e] : r["stage_balance"].items()) v += e[key].get<double>();
  return v;
}
bool in_crossing(const RunJson& r) { return r["failure_stage"].is_string() && r["failure_stage"].get<std::string>().rfind("cross.", 0) == 0; }
}  // namespace

TEST(Beam, PlacementFollowsTheSpecAndInputErrorsNameTheKeyAndLimit) {
  const LoadedScenario sc = load_scenario(kBeam, {});
  const Obstacle *l1 = nullptr, *beam = nullptr, *l2 = nullptr;
  for (const Obstacle& o : sc.model.obstacles) {
    if (o.name == "ledge1") l1 = &o;
    if (o.name == "beam") beam = &o;
    if (o.name == "ledge2") l2 = &o;
  }
  ASSERT_TRUE(l1 && beam && l2);
  // Beam top at the ledges' height; it joins the first ledge's edge to the second's near wall.
  EXPECT_NEAR(beam->centre.z() + beam->size.z() / 2, l1->size.z(), 1e-12);
  EXPECT_NEAR(beam->centre.x() - beam->size.x() / 2, l1->centre.x() + l1->size.x() / 2, 1e-12);
  EXPECT_NEAR(l2->centre.x() - l2->size.x() / 2, beam->centre.x() + beam->size.x() / 2, 1e-12);
  EXPECT_DOUBLE_EQ(beam->centre.y(), 0);
  // Too narrow a beam for the feet: x_b a_b/2 + foot radius + margin > a_b/2.
  std::string e = input_error({"beam.width=0.1"});
  EXPECT_TRUE(contains(e, "beam.width") && contains(e, "too narrow") && contains(e, "0.125")) << e;
  EXPECT_EQ(input_error({"beam.width=0.125"}), "");
  e = input_error({"ledge.width=0.8"});
  EXPECT_TRUE(contains(e, "ledge.width") && contains(e, "0.93")) << e;
  e = input_error({"ledge.depth=1.0"});
  EXPECT_TRUE(contains(e, "ledge.depth")) << e;
  e = input_error({"perturb.push.stage=\"nowhere\""});
  EXPECT_TRUE(contains(e, "perturb.push.stage") && contains(e, "cross.1.a")) << e;
}

TEST(Beam, TheDefaultCrossesAtFrictionOneWithTheMiddleLegsInsideTheirStops) {
  RunJson r = run_scenario({kBeam, {"contact.friction=1.0"}, 0, "", 0});
  ASSERT_TRUE(r["success"].get<bool>()) << outcome(r);
  // The law drove the middle legs for the two- and four-foot phases, within U_max and the stops.
  EXPECT_GT(balance_total(r, "law_s"), 10.0);
  EXPECT_GT(balance_peak(r, "torque_peak_nm"), 1.0);
  EXPECT_LT(balance_peak(r, "torque_peak_nm"), 80.0);  // the beta drive's U_max
  EXPECT_LT(balance_peak(r, "beta_peak_rad"), 1.8);
  for (const auto& ev : r["events"])
    if (ev["kind"] == "joint_limit") { EXPECT_TRUE(ev["leg"] != 3 && ev["leg"] != 4) << ev.dump(); }
}

TEST(Beam, AnOffsetStartCrossesWithTheLawAndWithoutItTheCrossingFailsOffsetOrNot) {
  // perturb.init.offset_y_m = 3 mm, carried by the odometry into every foothold: with the law the
  // robot crosses.  Without it no run crosses (tests/sim/beam_balance_test.cpp), so the law-off run shows
  // nothing about the offset; what it does show: it fails in the crossing exactly as the run
  // without the offset does (same stage, same step), so the law, not the offset, decides.
  RunJson off = run_scenario({kBeam, {"balance.enabled=false", "perturb.init.offset_y_m=0.003"}, 0, "", 0});
  RunJson off_plain = run_scenario({kBeam, {"balance.enabled=false"}, 0, "", 0});
  EXPECT_FALSE(off["success"].get<bool>());
  EXPECT_TRUE(in_crossing(off)) << outcome(off);
  EXPECT_TRUE(off["failure_mode"] == "collision" || off["failure_mode"] == "fall") << outcome(off);
  EXPECT_EQ(off["failure_stage"], off_plain["failure_stage"]);
  EXPECT_EQ(off["failure_time_s"], off_plain["failure_time_s"]);
  EXPECT_NE(off["body_initial"].dump(), off_plain["body_initial"].dump());  // the offset was applied
  RunJson on = run_scenario({kBeam, {"perturb.init.offset_y_m=0.003"}, 0, "", 0});
  EXPECT_TRUE(on["success"].get<bool>()) << outcome(on);
  EXPECT_NEAR(on["body_initial"]["y"].get<double>(), 0.003, 1e-12);
}

TEST(Beam, ALateralPushOfTwoNewtonSecondsOnTwoFeetIsSurvivedWithTheLaw) {
  // 20 N for 0.1 s = 2 N·s along the world y, from the middle of cross.2.a (two feet stand).
  // (Noise-free, the designed law survives up to 3.7 N·s: tests/sim/beam_balance_test.cpp.)
  // Without the law the crossing fails pushed or not (unpushed in cross.6.a at 19.87 s; pushed,
  // measured, later, in cross.4.a): the push is felt (the run differs) but the law's absence fails it.
  const std::vector<std::string> push = {"perturb.push.stage=\"cross.2.a\"", "perturb.push.force_n=20",
                                         "perturb.push.duration_s=0.1", "perturb.push.dir=[0,1,0]"};
  RunJson on = run_scenario({kBeam, push, 0, "", 0});
  EXPECT_TRUE(on["success"].get<bool>()) << outcome(on);
  bool pushed = false;
  for (const auto& ev : on["events"]) pushed |= ev["kind"] == "push" && ev["stage"] == "cross.2.a";
  EXPECT_TRUE(pushed);
  std::vector<std::string> no_law = push;
  no_law.push_back("balance.enabled=false");
  RunJson off = run_scenario({kBeam, no_law, 0, "", 0});
  RunJson off_plain = run_scenario({kBeam, {"balance.enabled=false"}, 0, "", 0});
  EXPECT_FALSE(off["success"].get<bool>());
  EXPECT_TRUE(in_crossing(off)) << outcome(off);
  EXPECT_FALSE(off_plain["success"].get<bool>());
  EXPECT_TRUE(in_crossing(off_plain)) << outcome(off_plain);
  EXPECT_NE(off["failure_time_s"], off_plain["failure_time_s"]) << "the push changed the law-off run";
}

namespace {
/// A stance of the beam's programme in the middle of stage `name`.
Stance stance_of(const Model& m, const std::string& name) {
  const ProgrammeStances ps = programme_stances(m, 0.01);
  double mid = -1;
  for (const Stage& st : m.programme.stages)
    if (st.name == name) mid = (st.t0 + st.t1) / 2;
  const StaticsSample* best = nullptr;
  for (const StaticsSample& s : ps.samples)
    if (!best || std::fabs(s.t_s - mid) < std::fabs(best->t_s - mid)) best = &s;
  return best->stance;
}
/// The stance with every standing contact moved by `shift` (world): the centre of mass moves by −shift relative to them.
Stance shifted(Stance s, const Eigen::Vector3d& shift) {
  for (int leg = 0; leg < kLegs; ++leg)
    if (s.standing[leg]) s.world_p_contact[leg] += shift;
  return s;
}
double mu_star(const Model& m, const Stance& s) {
  StaticsSolver solver;
  std::array<double, kJoints> u;
  for (int j = 0; j < kJoints; ++j) u[j] = m.drives.cls[j % 3].u_max;
  return solver.least_friction(stance_problem(m.robot, u, s)).mu;
}
}  // namespace

TEST(Beam, StaticsTwoFeetNeedTheCentreOfMassExactlyOverTheSupportLineFourFeetDoNot) {
  const LoadedScenario sc = load_scenario(kBeam, {});
  const Model& m = sc.model;
  // Two feet: (2,5) stand while (1,6) swing.
  Stance two = stance_of(m, "cross.2.a");
  ASSERT_TRUE(two.standing[1] && two.standing[4]);
  int n = 0;
  for (bool b : two.standing) n += b;
  ASSERT_EQ(n, 2);
  const Eigen::Vector3d com = robot_com(m.robot, two.world_p_body, two.world_q_body, two.q);
  Eigen::Vector3d u = two.world_p_contact[4] - two.world_p_contact[1];
  u.z() = 0;
  u.normalize();
  const Eigen::Vector3d across(-u.y(), u.x(), 0);
  const double off = across.dot(com - two.world_p_contact[1]);  // the programme's own deviation
  const Stance on_line = shifted(two, off * across);            // the centre of mass exactly over the line
  EXPECT_TRUE(std::isfinite(mu_star(m, on_line)));
  EXPECT_FALSE(std::isfinite(mu_star(m, shifted(on_line, 0.001 * across))));   // 1 mm off: none
  EXPECT_FALSE(std::isfinite(mu_star(m, shifted(on_line, -0.001 * across))));
  // Four feet on the narrow track (a body move): feasible up to 2 cm either side at friction 1.
  const Stance four = stance_of(m, "cross.2.body");
  n = 0;
  for (bool b : four.standing) n += b;
  ASSERT_EQ(n, 4);
  for (double d : {-0.02, 0.0, 0.02}) EXPECT_LE(mu_star(m, shifted(four, Eigen::Vector3d(0, d, 0))), 1.0) << d;
  EXPECT_FALSE(std::isfinite(mu_star(m, shifted(four, Eigen::Vector3d(0, 0.09, 0)))));  // beyond the track: none
}

TEST(Beam, TheBalancePoleIsStableAtTheDefaultImplicitStepWhereTheExplicitOneChatters) {
  // The default (implicit, 2 ms: the drives', the feet's and the balance law's rate terms at the
  // step's end) against the explicit scheme at 0.25 ms (the reference) and at 0.9 ms, above the
  // explicit bound over the programme (0.66 ms): there the torque-driven pole chatters (measured
  // with the designed law of issue 37: β3 torque peak 38.5 N·m where the reference has 13.3;
  // drives saturated 36.6 s in all against 0.14 s; with the first law it also failed, a collision
  // in cross.10.a; the designed law still crosses).  At 2 ms implicit the pole swings as in the
  // reference (its peak 0.163 rad against 0.144, |ξ_c| 4.3 mm against 4.1).
  const auto sb = [](const RunJson& r, const char* key) { return balance_peak(r, key); };
  const Model def = load_scenario(kBeam, {}).model;
  ASSERT_EQ(def.sim.scheme, "implicit");
  ASSERT_DOUBLE_EQ(def.sim.dt_s, 0.002);
  RunJson imp = run_scenario({kBeam, {}, 0, "", 0});
  RunJson ref = run_scenario({kBeam, {"sim.scheme=\"explicit\"", "sim.dt_s=0.00025"}, 0, "", 0});
  RunJson coarse = run_scenario({kBeam, {"sim.scheme=\"explicit\"", "sim.dt_s=0.0009", "sim.dt_guard=false"}, 0, "", 0});
  ASSERT_TRUE(ref["success"].get<bool>()) << outcome(ref);
  ASSERT_TRUE(imp["success"].get<bool>()) << outcome(imp);
  const double sat_ref = ref["saturation_s"]["total"].get<double>(), sat_imp = imp["saturation_s"]["total"].get<double>();
  EXPECT_GT(coarse["saturation_s"]["total"].get<double>(), 20 * sat_ref + 1.0);
  EXPECT_LT(sat_imp, 2 * sat_ref + 0.1);
  EXPECT_GT(sb(coarse, "torque_peak_nm"), 1.8 * sb(ref, "torque_peak_nm"));
  EXPECT_LT(sb(imp, "torque_peak_nm"), 1.2 * sb(ref, "torque_peak_nm"));
  // The pole's swing within 20 % and the centre of mass's deviation within 10 % of the reference's.
  EXPECT_NEAR(sb(imp, "beta_peak_rad"), sb(ref, "beta_peak_rad"), 0.2 * sb(ref, "beta_peak_rad"));
  EXPECT_NEAR(sb(imp, "xi_peak_m"), sb(ref, "xi_peak_m"), 0.1 * sb(ref, "xi_peak_m"));
}

TEST(Beam, TheBalanceLawsRateRowIsTheEstimatesDerivativeAlongTheSensedRates) {
  // The implicit scheme takes U3's c4 ξ̇_c/2 at the step's end through ξ̇_c = g·v
  // (xi_rate_gradient, the row of a DriveRow): g·v must be the estimate's own ξ̇_c for any sensed
  // joint and body rates, and the body's roll rate must enter (the centre of mass stands above
  // the support line: ∂ξ̇_c/∂ω_x is about its height, some 0.05-0.5 m).
  const Model m = load_scenario(kBeam, {}).model;
  const Stance two = stance_of(m, "cross.2.a");
  SensorReadings s;
  for (int leg = 0; leg < kLegs; ++leg)
    for (int k = 0; k < 3; ++k) s.phi[std::size_t(3 * leg + k)] = two.q[std::size_t(leg)][k];
  s.world_q_body = two.world_q_body;
  std::array<Eigen::Vector3d, kLegs> feet = two.world_p_contact;
  const Eigen::Matrix<double, 6 + kJoints, 1> g = xi_rate_gradient(m.robot, s, feet, two.standing);
  EXPECT_DOUBLE_EQ(g.head<3>().norm(), 0.0);  // the body's position is leg odometry: its velocity does not enter
  EXPECT_GT(std::fabs(g[3]), 0.05);
  EXPECT_LT(std::fabs(g[3]), 0.5);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::Matrix<double, 6 + kJoints, 1> v = Eigen::Matrix<double, 6 + kJoints, 1>::Zero();
    for (int i = 3; i < 6 + kJoints; ++i) v[i] = 0.4 * std::sin(1.7 * i + 0.9 * trial);
    s.world_w_body = v.segment<3>(3);
    for (int j = 0; j < kJoints; ++j) s.phi_dot[std::size_t(j)] = v[6 + j];
    const BalanceEstimate e = estimate_balance(m.robot, s, feet, two.standing);
    ASSERT_EQ(e.standing, 2);
    EXPECT_NEAR(g.dot(v), e.xi_dot_mps, 1e-3 * std::fabs(e.xi_dot_mps) + 1e-6) << trial;  // forward differences
    EXPECT_GT(std::fabs(e.xi_dot_mps), 1e-3) << trial;
  }
}
