// Stage elements (core/stages/): contracts on the programmes they append.
#include <gtest/gtest.h>

#include "tests/sim/pole_rim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "core/control/foothold_latch.hpp"
#include "core/stages/ground_to_pole.hpp"
#include "core/stages/side_traverse.hpp"
#include "core/stages/turn_in_place.hpp"

using namespace hexclimb;

namespace {

/// Per leg, the footholds it stands on in turn (support points, without the press).
std::array<std::vector<Eigen::Vector3d>, kLegs> foothold_sequence(const std::vector<Stage>& stages) {
  std::array<std::vector<Eigen::Vector3d>, kLegs> out;
  for (int leg = 0; leg < kLegs; ++leg) {
    const LegPlan& first = stages.front().legs[leg];
    out[leg].push_back(first.mode == LegMode::Swing ? first.swing.A : Eigen::Vector3d(first.foothold - first.press));
    for (const Stage& s : stages)
      if (s.legs[leg].mode == LegMode::Swing) out[leg].push_back(s.legs[leg].swing.B);
  }
  return out;
}

/// The default robot on the default pole, in the frame the pole manoeuvres use (axis at d + a/2).
struct DefaultPole {
  RobotModel robot;
  PoleGeometry geo;
  PoleFrame f{robot, geo, geo.d + robot.p.a / 2};
  DefaultPole() = default;
  DefaultPole(const DefaultPole&) = delete;  // f refers to robot
};


}  // namespace

TEST(Stages, DescentIsTheGroundToPoleTransitionInReverseTime) {
  const RobotModel r;
  PoleGeometry geo;
  geo.d = 0.33;
  geo.h0 = 0.21;
  const PoleFrame f{r, geo, geo.d + r.p.a / 2};
  const PoleSwingParams sw;
  const GroundToPoleParams tp;
  const GallopClimbParams g;
  const GroundStance ground = ground_stance(f, tp);
  ProgrammeBuilder b(ground.body, ground.feet);
  append_ground_to_pole(b, f, sw, tp, g);
  const std::vector<Stage> up = b.stages();
  const double t_top = b.now();
  ASSERT_EQ(up.size(), 5u);  // ground_to_pole.1 … .4, the front re-placement a second .4

  const std::vector<Stage> down = descent_of(up, t_top);
  b.append(down);
  ASSERT_EQ(down.size(), up.size());
  // The same footholds, in reverse order, for every leg.
  const auto seq_up = foothold_sequence(up), seq_down = foothold_sequence(down);
  for (int leg = 0; leg < kLegs; ++leg) {
    ASSERT_EQ(seq_up[leg].size(), seq_down[leg].size()) << "leg " << leg + 1;
    for (std::size_t k = 0; k < seq_up[leg].size(); ++k)
      EXPECT_LT((seq_down[leg][k] - seq_up[leg][seq_up[leg].size() - 1 - k]).norm(), 1e-12) << "leg " << leg + 1 << " foothold " << k;
  }
  // Stage by stage: the same legs swing, each from where the transition's swing landed back
  // to where it lifted off, with its presses swapped; the stages' names are descent.k.
  for (std::size_t k = 0; k < up.size(); ++k) {
    const Stage& u = up[up.size() - 1 - k];
    const Stage& d = down[k];
    EXPECT_EQ(d.name, "descent." + std::to_string(k + 1));
    EXPECT_NEAR(d.t1 - d.t0, u.t1 - u.t0, 1e-12);
    for (int leg = 0; leg < kLegs; ++leg) {
      ASSERT_EQ(d.legs[leg].mode, u.legs[leg].mode) << d.name << " leg " << leg + 1;
      if (u.legs[leg].mode == LegMode::Swing) {
        EXPECT_EQ(d.legs[leg].swing.A, u.legs[leg].swing.B);
        EXPECT_EQ(d.legs[leg].swing.B, u.legs[leg].swing.A);
        EXPECT_EQ(d.legs[leg].swing.press_B, u.legs[leg].swing.press_A);
      } else {
        EXPECT_EQ(d.legs[leg].foothold, u.legs[leg].foothold);
      }
    }
    // The body runs the transition's path backwards, its velocity reversed.
    for (double x : {0.0, 0.3, 0.5, 0.9, 1.0}) {
      const double td = d.t0 + x * (d.t1 - d.t0), tu = u.t1 - x * (u.t1 - u.t0);
      const BodyPose pd = d.body(td), pu = u.body(tu);
      EXPECT_LT((pd.p - pu.p).norm(), 1e-9) << d.name << " at " << x;
      EXPECT_LT(pd.q.angularDistance(pu.q), 1e-9) << d.name << " at " << x;
      EXPECT_LT((pd.v + pu.v).norm(), 1e-6) << d.name << " at " << x;
    }
  }
  // It ends where the transition started: the ground stance.
  EXPECT_LT((b.body().p - ground.body.p).norm(), 1e-12);
  for (int leg = 0; leg < kLegs; ++leg) EXPECT_LT((b.foot(leg) - ground.feet[leg]).norm(), 1e-12) << "leg " << leg + 1;
  EXPECT_NEAR(b.now(), 2 * t_top, 1e-9);
}

TEST(Stages, AppendRefusesStagesThatDoNotStartAtTheFootholds) {
  const RobotModel r;
  const TripodStance stance = tripod_stance(r, 0.24);
  BodyPose body;
  body.p = Eigen::Vector3d(0, 0, 0.18);
  ProgrammeBuilder b(body, tripod_feet(stance, body));
  append_turn_in_place(b, stance, {90, 30, {}});
  std::vector<Stage> again = time_reversed(b.stages(), b.now());
  again.erase(again.begin());  // skips the first reversed stage: legs no longer start where they stand
  EXPECT_THROW(b.append(again), std::logic_error);
}

class TurnInPlace : public ::testing::TestWithParam<double> {};

TEST_P(TurnInPlace, FeetStayOnTheGroundOneTripodSwingsAndTheYawEndsAtTheGoal) {
  const double angle_deg = GetParam(), max_step_deg = 30;
  const RobotModel r;
  const double ground_z = 0.4;  // a ledge top
  const TripodStance stance = tripod_stance(r, 0.24, ground_z);
  BodyPose body;
  body.p = Eigen::Vector3d(1.0, -0.5, ground_z + 0.18);
  body.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  ProgrammeBuilder b(body, tripod_feet(stance, body));
  const BodyPose end = append_turn_in_place(b, stance, {angle_deg, max_step_deg, {}});
  const Programme p = std::move(b).build();
  ASSERT_GE(p.stages.size(), 2u);
  const std::set<int> tripod_a{0, 3, 4}, tripod_b{1, 2, 5};
  for (const Stage& s : p.stages) {
    std::set<int> swinging;
    for (int leg = 0; leg < kLegs; ++leg) {
      const LegPlan& lp = s.legs[leg];
      if (lp.mode == LegMode::Swing) {
        swinging.insert(leg);
        EXPECT_NEAR(lp.swing.A.z(), stance.world_z_foot, 1e-12) << s.name;
        EXPECT_NEAR(lp.swing.B.z(), stance.world_z_foot, 1e-12) << s.name;
        // A foot turns about the body's axis by at most the largest swing.
        const Eigen::Vector3d a = lp.swing.A - body.p, c = lp.swing.B - body.p;
        EXPECT_LE(std::fabs(std::atan2(a.x() * c.y() - a.y() * c.x(), a.x() * c.x() + a.y() * c.y())),
                  max_step_deg * M_PI / 180 + 1e-9) << s.name << " leg " << leg + 1;
      } else {
        EXPECT_NEAR(lp.foothold.z(), stance.world_z_foot, 1e-12) << s.name;
      }
    }
    EXPECT_FALSE(swinging.empty()) << s.name;
    auto within = [&](const std::set<int>& tripod) { return std::includes(tripod.begin(), tripod.end(), swinging.begin(), swinging.end()); };
    EXPECT_TRUE(within(tripod_a) || within(tripod_b)) << s.name << ": more than one tripod swings";
    EXPECT_TRUE(s.expect_stance);
    // The body stays put, turning only about the vertical.
    const BodyPose mid = s.body(0.5 * (s.t0 + s.t1));
    EXPECT_LT((mid.p - body.p).norm(), 1e-12) << s.name;
    EXPECT_NEAR((mid.q * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-12) << s.name;
  }
  const BodyPose last = p.stages.back().body(p.stages.back().t1);
  const double turned = std::remainder(heading_yaw(last.q) - 0.7 - angle_deg * M_PI / 180, 2 * M_PI);
  EXPECT_NEAR(turned, 0.0, 1e-9);
  EXPECT_LT(last.q.angularDistance(end.q), 1e-12);
  // All six feet end at their tripod stance for the final yaw.
  const auto goal = tripod_feet(stance, last);
  const Stage& close = p.stages.back();
  for (int leg = 0; leg < kLegs; ++leg) {
    const LegPlan& lp = close.legs[leg];
    const Eigen::Vector3d at = lp.mode == LegMode::Swing ? lp.swing.B : lp.foothold;
    EXPECT_LT((at - goal[leg]).norm(), 1e-9) << "leg " << leg + 1;
  }
}

INSTANTIATE_TEST_SUITE_P(Angles, TurnInPlace, ::testing::Values(180.0, -90.0, 45.0, 10.0));

#include "experiments/scenario.hpp"

namespace {
const Obstacle* pole_of(const Model& m) {
  for (const Obstacle& o : m.obstacles)
    if (o.name == "pole") return &o;
  return nullptr;
}
// pole.top_turn_law = roll: in every turning stage (onto_top.4 to .6) the rim point below
// the body (world (D - r, 0, h)) lies under the belly at the gap, which goes linearly in the
// turn from pole.d - r - c/2 (vertical) to pole.top_roll_gap (horizontal): the body never
// comes nearer the rim than the smaller of the two, whatever the footholds.
TEST(Stages, RollingTurnKeepsTheBellyAtItsGapAboveTheRim) {
  const std::vector<std::string> sets = seven_stages({"pole.until=\"top\"", "pole.start=\"pole\"", "pole.start_height=0.77",
                                                      "pole.top_turn_law=\"roll\"", "pole.top_roll_gap=0.02", "pole.top_rise=-0.1",
                                                      "pole.d=0.315", "pole.top_turn_deg=40", "pole.top_body5_deg=70",
                                                      "pole.top_body6_deg=90"});
  const Model m = hexclimb::load_scenario("configs/scenarios/pole_climb.toml", sets).model;
  const Obstacle* pole = pole_of(m);
  ASSERT_NE(pole, nullptr);
  const double r = pole->size.x(), h = pole->size.z(), half_c = m.robot.p.c / 2;
  const Eigen::Vector3d rim(pole->centre.x() - r, 0, h);
  const double g0 = 0.315 - r - half_c, g1 = 0.02;  // pole.d of the scenario
  int samples = 0;
  double last_tau = 0;
  for (const Stage& s : m.programme.stages) {
    if (s.name != "onto_top.4" && s.name != "onto_top.5" && s.name != "onto_top.6") continue;
    for (int k = 0; k <= 20; ++k) {
      const BodyPose b = s.body(s.t0 + (s.t1 - s.t0) * k / 20.0);
      const Eigen::Vector3d ex = b.q * Eigen::Vector3d::UnitX();
      const double tau = std::atan2(ex.x(), ex.z());  // 0 vertical, pi/2 horizontal
      if (tau > 1.5707) break;                         // stage 6 lifts off the law once horizontal
      const Eigen::Vector3d rel = b.q.conjugate() * (rim - b.p);
      const double gap = g0 + (g1 - g0) * tau / (M_PI / 2);
      EXPECT_NEAR(-rel.z() - half_c, gap, 1e-9) << s.name << " tau " << tau;
      EXPECT_NEAR(rel.y(), 0, 1e-12);
      EXPECT_GE(tau, last_tau - 1e-9) << "the turn runs one way";
      last_tau = tau;
      ++samples;
    }
  }
  EXPECT_GT(samples, 40);
  EXPECT_GT(last_tau, 1.55);  // the turn reaches the horizontal (the last samples lie on the lift)
}
}  // namespace

TEST(Stages, TransformedStagesMoveTheBodyAndTheFeetRigidly) {
  // The ledge descent is a ground → pole transition built in front of the pole and carried half
  // round it and up: every pose and foothold moves by the same rigid motion.
  const DefaultPole pole;
  const PoleFrame& f = pole.f;
  const std::vector<Stage> up = ground_to_pole_stages(f, PoleSwingParams{}, GroundToPoleParams{}, GallopClimbParams{});
  const Eigen::Isometry3d T = f.about_axis(M_PI, 0.9);
  const std::vector<Stage> moved = transformed(up, T);
  ASSERT_EQ(moved.size(), up.size());
  for (std::size_t k = 0; k < up.size(); ++k) {
    const double t = (up[k].t0 + up[k].t1) / 2;
    const BodyPose a = up[k].body(t), b = moved[k].body(t);
    EXPECT_LT((b.p - T * a.p).norm(), 1e-12);
    EXPECT_LT((b.v - T.linear() * a.v).norm(), 1e-12);
    EXPECT_LT(b.q.angularDistance(Eigen::Quaterniond(T.linear()) * a.q), 1e-12);
    for (int leg = 0; leg < kLegs; ++leg) {
      const LegPlan &p = up[k].legs[leg], &q = moved[k].legs[leg];
      ASSERT_EQ(p.mode, q.mode);
      EXPECT_LT((q.foothold - T * p.foothold).norm(), 1e-12);
      if (p.mode == LegMode::Swing) {
        EXPECT_LT((q.swing.B - T * p.swing.B).norm(), 1e-12);
        EXPECT_LT((q.swing.press_B - T.linear() * p.swing.press_B).norm(), 1e-12);
      }
    }
  }
  // Half round the axis at D: a point 0.3 m in front of the pole ends 0.3 m beyond it, 0.9 m up.
  EXPECT_LT((T * Eigen::Vector3d(f.D - 0.3, 0.1, 0) - Eigen::Vector3d(f.D + 0.3, -0.1, 0.9)).norm(), 1e-12);
}

TEST(Stages, SideTraverseCarriesTheBodyHalfRoundThePoleInTripods) {
  const DefaultPole pole;
  const PoleFrame& f = pole.f;
  const GallopClimbParams g;
  const double zc = 1.2;
  const PoleClimbingStance start = pole_climbing_stance(f, g, zc);
  const BodyPose& body = start.body;
  const auto& feet = start.feet;
  ProgrammeBuilder b(body, feet, start.press);
  SideTraverseParams p;  // 180 deg, sigma = 30 deg per two stages
  const double tau = append_side_traverse(b, f, PoleSwingParams{}, p, 0.8, zc, 0);
  EXPECT_NEAR(tau, M_PI, 1e-12);
  ASSERT_EQ(b.stages().size(), 12u);
  const std::set<int> A{0, 3, 4}, B{1, 2, 5};
  for (std::size_t k = 0; k < b.stages().size(); ++k) {
    const Stage& s = b.stages()[k];
    EXPECT_EQ(s.name, "traverse." + std::to_string(k + 1));
    std::set<int> swinging;
    for (int leg = 0; leg < kLegs; ++leg) {
      if (s.legs[leg].mode != LegMode::Swing) continue;
      swinging.insert(leg);
      const StepCycle& c = s.legs[leg].swing;
      // Each swing turns the foot by sigma about the axis at its own height, on the pole surface.
      EXPECT_NEAR(c.B.z(), c.A.z(), 1e-12);
      EXPECT_NEAR(std::hypot(c.B.x() - f.D, c.B.y()), pole.geo.radius + pole.robot.p.foot_radius, 1e-12);
      const double turn = std::atan2(c.B.y(), c.B.x() - f.D) - std::atan2(c.A.y(), c.A.x() - f.D);
      EXPECT_NEAR(std::remainder(turn, 2 * M_PI), M_PI / 6, 1e-9) << s.name << " leg " << leg + 1;
    }
    EXPECT_EQ(swinging, k % 2 == 0 ? A : B) << s.name;
    // The body's centre advances by sigma/2 per stage round the axis, at distance d.
    const BodyPose end = s.body(s.t1);
    EXPECT_NEAR(std::hypot(end.p.x() - f.D, end.p.y()), pole.geo.d, 1e-12);
    EXPECT_NEAR(std::remainder(std::atan2(end.p.y(), end.p.x() - f.D) - M_PI - (k + 1) * M_PI / 12, 2 * M_PI), 0, 1e-9);
  }
  // The robot ends in the climbing stance it started in, turned half round the pole.
  const Eigen::Isometry3d T = f.about_axis(M_PI);
  for (int leg = 0; leg < kLegs; ++leg) EXPECT_LT((b.chord_end(leg) - T * feet[leg]).norm(), 1e-9) << "leg " << leg + 1;
  EXPECT_LT((b.body().p - T * body.p).norm(), 1e-12);
}

TEST(Stages, GallopClimbByRisesExactlyWithAShorterLastCycle) {
  const DefaultPole pole;
  const PoleFrame& f = pole.f;
  GallopClimbParams g;
  g.x_star = 0.028;
  const double zc = 0.52;
  const PoleClimbingStance start = pole_climbing_stance(f, g, zc);
  const BodyPose& body = start.body;
  const auto& feet = start.feet;
  ProgrammeBuilder b(body, feet, start.press);
  const double end = append_gallop_climb_by(b, f, PoleSwingParams{}, g, zc, 0.3);  // 5 cycles of 0.056 and one of 0.02
  EXPECT_NEAR(end, zc + 0.3, 1e-12);
  EXPECT_EQ(b.stages().size(), 6u * 5u);
  EXPECT_NEAR(b.body().p.z(), zc + 0.3, 1e-12);
  for (int leg = 0; leg < kLegs; ++leg)
    EXPECT_NEAR(b.chord_end(leg).z(), gallop_foot_z(f, g, leg, zc + 0.3), 1e-12) << "leg " << leg + 1;
}

TEST(Stages, SideTraverseInPairsTurnsOnePairAtATimeAndTheBodyWithSixFeet) {
  const DefaultPole pole;
  const PoleFrame& f = pole.f;
  const GallopClimbParams g;
  const double zc = 1.2;
  const PoleClimbingStance start = pole_climbing_stance(f, g, zc);
  ProgrammeBuilder b(start.body, start.feet, start.press);
  SideTraverseParams p;
  p.gait = "pairs";
  const double tau = append_side_traverse(b, f, PoleSwingParams{}, p, 0.8, zc, 0);
  EXPECT_NEAR(tau, M_PI, 1e-12);
  ASSERT_EQ(b.stages().size(), 1u + 6u * 4u);  // the body's lead, then per sigma three pairs and a body turn
  for (const Stage& s : b.stages()) {
    int swinging = 0;
    for (const LegPlan& lp : s.legs) swinging += lp.mode == LegMode::Swing;
    const bool body_moves = (s.body(s.t1).p - s.body(s.t0).p).norm() > 1e-9;
    EXPECT_TRUE(swinging == 2 ? !body_moves : swinging == 0 && body_moves) << s.name;  // a pair, the body still; or six feet
  }
  const Eigen::Isometry3d T = f.about_axis(M_PI);
  for (int leg = 0; leg < kLegs; ++leg) EXPECT_LT((b.chord_end(leg) - T * start.feet[leg]).norm(), 1e-9) << "leg " << leg + 1;
}

namespace {
const std::vector<std::string> kPlanBase = {"pole.until=\"top\"", "pole.start=\"pole\"", "pole.start_height=0.77",
                                            "pole.top_rearrange=false"};
Model plan_model(const std::string& plan) {
  std::vector<std::string> sets = kPlanBase;
  sets.push_back("pole.top_plan=\"" + plan + "\"");
  return hexclimb::load_scenario("configs/scenarios/pole_climb.toml", sets).model;
}
/// Leg `leg`'s plan in stage `name`, if it swings there (nullptr otherwise); `stage` gets the stage.
const LegPlan* swing_in(const Model& m, const std::string& name, int leg, const Stage** stage = nullptr) {
  for (const Stage& s : m.programme.stages)
    if (s.name == name && s.legs[std::size_t(leg)].mode == LegMode::Swing) {
      if (stage) *stage = &s;
      return &s.legs[std::size_t(leg)];
    }
  return nullptr;
}
std::string plan_error(const std::string& plan) {
  try {
    plan_model(plan);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Stages, OntoTopPlanRejectsABadStageNamingItAndTheWord) {
  EXPECT_NE(plan_error("side 56 -0.04 0; jump 56").find("pole.top_plan: stage 2 (' jump 56'): unknown word 'jump'"),
            std::string::npos)
      << plan_error("side 56 -0.04 0; jump 56");
  EXPECT_NE(plan_error("top 7 0 0.1").find("legs are numbered 1..6"), std::string::npos);
  EXPECT_NE(plan_error("top 35 0 0.1").find("at most one pair"), std::string::npos);
  EXPECT_NE(plan_error("top 5 0 0.1; side 2 -0.1").find("stage 2"), std::string::npos);
  EXPECT_NE(plan_error("body -0.3 0 120").find("0..90 deg"), std::string::npos);
  EXPECT_NE(plan_error("roll 0.1 0 20").find("gap under the belly must be > 0"), std::string::npos);
  EXPECT_NE(plan_error("yaw -90; roll 0.1 0.05 20 yaw 0").find("a roll keeps the yaw"), std::string::npos);
  EXPECT_NE(plan_error(" ; ").find("no stages"), std::string::npos);
  EXPECT_EQ(plan_error("side 56 -0.04 0; top 5 0.05 0.12;"), "");
  // An edge foothold on the disc names the rule, the distance and the radius.
  const std::string e = plan_error("edge 2 0.1 0.1");
  EXPECT_NE(e.find("stage 1"), std::string::npos) << e;
  EXPECT_NE(e.find("must lie beyond the rim"), std::string::npos) << e;
  EXPECT_NE(e.find("pole.radius = 0.24"), std::string::npos) << e;
}

TEST(Stages, OntoTopPlanEdgePutsTheBallOnTheRimAlongTheContactNormalOfTheTopFoothold) {
  // edge 2 0.163 0.1931 (the log roll's legs 2/6, 12.7 mm beyond the rim): the ball touches the
  // rim's edge circle, in the direction of (x, y) from the axis, along the normal the ball just
  // over the top's plane at (x, y) would have; that ball would hang 4.7 mm off the edge.
  const Model m = plan_model("body -0.315 -0.2 0 yaw -90; edge 2 0.163 0.1931");
  const Obstacle* pole = pole_of(m);
  ASSERT_NE(pole, nullptr);
  const double r = pole->size.x(), h = pole->size.z(), rho = m.robot.p.foot_radius;
  const LegPlan* swing = swing_in(m, "onto_top.2", 1);
  ASSERT_NE(swing, nullptr);
  const LegPlan& l2 = *swing;
  const Eigen::Vector3d B = l2.swing.B - Eigen::Vector3d(pole->centre.x(), pole->centre.y(), 0);
  const SurfaceQuery q = query(*pole, l2.swing.B);
  EXPECT_NEAR(q.distance, rho, 1e-12);                              // touching
  EXPECT_NEAR(std::atan2(B.y(), B.x()), std::atan2(0.1931, 0.163), 1e-12);  // in the foothold's direction
  const double over = std::hypot(0.163, 0.1931) - r;                // the top foothold's overhang
  EXPECT_NEAR(q.normal.z() / std::hypot(q.normal.x(), q.normal.y()), rho / over, 1e-9);  // its normal
  EXPECT_GT(std::hypot(B.x(), B.y()), r);                           // on the edge, not the disc
  EXPECT_GT(B.z(), h);
}

TEST(Stages, OntoTopPlanStepFromTheTopDownOntoTheSideLeavesTheDiscUpwardsAndClearsTheRim) {
  // side 2 -0.03 -20 from a top foothold: the swing must lift off the disc and pass outside the
  // rim before it drops to the side.  Along the side's horizontal normal alone the half-ellipse
  // would lie flat on the top and drag the foot across it to the edge (measured in the dynamics:
  // a slip of the stance foot in the step itself, at every friction).
  const Model m = plan_model("body -0.315 -0.2 0 yaw -90; top 2 -0.05 0.19; side 2 -0.03 -20");
  const Obstacle* pole = pole_of(m);
  ASSERT_NE(pole, nullptr);
  const double r = pole->size.x(), h = pole->size.z(), rho = m.robot.p.foot_radius;
  const Stage* st = nullptr;
  const LegPlan* swing = swing_in(m, "onto_top.3", 1, &st);
  ASSERT_NE(swing, nullptr);
  const LegPlan& l2 = *swing;
  const StepCycle c = stopped_by_support(l2.swing);
  EXPECT_GT(c.A.z(), h);       // it leaves the top
  EXPECT_LT(c.B.z(), h - 0.02);  // for the side
  double apex = -1, over_disc_low = 1;
  for (int k = 1; k < 200; ++k) {
    const Eigen::Vector3d p = step_cycle(c, st->t0 + (st->t1 - st->t0) * k / 200.0, st->t0, st->t1 - st->t0).p;
    const double radial = std::hypot(p.x() - pole->centre.x(), p.y() - pole->centre.y());
    apex = std::max(apex, p.z() - (h + rho));
    if (radial < r + rho) over_disc_low = std::min(over_disc_low, p.z() - (h + rho));  // over the disc or the rim
  }
  EXPECT_GT(apex, 0.02) << "the foot rises off the disc";
  EXPECT_GT(over_disc_low, -1e-9) << "the ball never goes into the top or the rim before it is outside it";
}

TEST(Stages, OntoTopPlanTuckedLegsEndTheirSwingsInTheAirSoTheControllerLatchesNoFootholdAfterThem) {
  // tuck 1 to a point on its hip's alpha axis, across it (lift 0: a straight chord, alpha stays
  // 0), then down onto the side: each swing after a tuck starts where the tuck left the foot.
  // Were a tuck taken for a landing on a support, the latch would keep the leg's old foothold
  // and the next swing would start there (measured: leg 1's alpha target jumped by 77 deg when
  // the second tuck began, and its thigh hit leg 3's).
  const Model m = plan_model("body -0.315 -0.2 0 yaw -90; tuck 1 0 0.03 -0.35; tuck 1 0 -0.03 -0.35 lift 0; side 1 -0.3 135");
  const Programme& prog = m.programme;
  std::vector<int> k;
  for (int i = 0; i < int(prog.stages.size()); ++i)
    if (prog.stages[i].name.rfind("onto_top.", 0) == 0) k.push_back(i);
  ASSERT_EQ(k.size(), 4u);
  for (int i = 1; i < 4; ++i) ASSERT_EQ(prog.stages[k[i]].legs[0].mode, LegMode::Swing) << i;
  EXPECT_TRUE(prog.stages[k[1]].legs[0].airborne);
  EXPECT_TRUE(prog.stages[k[2]].legs[0].airborne);
  EXPECT_FALSE(prog.stages[k[3]].legs[0].airborne);        // it lands on the side
  EXPECT_TRUE(starts_on_support(prog, k[1], 0));            // from its stance
  EXPECT_FALSE(starts_on_support(prog, k[2], 0));           // from the first tuck, in the air
  EXPECT_FALSE(starts_on_support(prog, k[3], 0));           // from the second
  EXPECT_TRUE(starts_on_support(prog, k[3] + 1, 0));        // after the landing (the hold)
  // The chord of each swing starts where the one before ended, and the straight one keeps the
  // foot on the alpha axis' plane: no body-x offset from the hip at either end.
  EXPECT_LT((prog.stages[k[2]].legs[0].swing.A - prog.stages[k[1]].legs[0].swing.B).norm(), 1e-12);
  EXPECT_LT((prog.stages[k[3]].legs[0].swing.A - prog.stages[k[2]].legs[0].swing.B).norm(), 1e-12);
  EXPECT_EQ(prog.stages[k[2]].legs[0].swing.height_m, 0.0);
}

TEST(Stages, OntoTopPlanPlacesFeetWhereItSaysAndItsRollKeepsTheBellyAboveTheRim) {
  // Yawed by −90° (long axis along the rim), then rolled 35° about the long axis from a gap of
  // 45 mm to 70 mm: at every sample the rim point sits below the belly at a gap between the two,
  // and the gap and the turn move one way.
  const Model m = plan_model("body -0.315 -0.2 0 yaw -90; top 2 -0.05 0.19; side 5 -0.53 45; roll 0.14 0.07 35");
  const Obstacle* pole = pole_of(m);
  ASSERT_NE(pole, nullptr);
  const double r = pole->size.x(), h = pole->size.z(), half_c = m.robot.p.c / 2, rho = m.robot.p.foot_radius;
  const Eigen::Vector3d axis(pole->centre.x(), 0, h);
  std::vector<const Stage*> plan;
  for (const Stage& s : m.programme.stages)
    if (s.name.rfind("onto_top.", 0) == 0) plan.push_back(&s);
  ASSERT_EQ(plan.size(), 4u);
  EXPECT_EQ(plan[3]->name, "onto_top.4");
  // top 2 -0.05 0.19: leg 2 (left, +y) lands on the disc at x = −0.05 ahead of the axis, y = +0.19.
  const LegPlan& l2 = plan[1]->legs[1];
  ASSERT_EQ(l2.mode, LegMode::Swing);
  EXPECT_NEAR((l2.swing.B - axis - Eigen::Vector3d(-0.05, 0.19, rho)).norm(), 0, 1e-12);
  // side 5 -0.53 45: leg 5 (right) on the side 0.53 m below the top, 45° round towards the robot.
  const LegPlan& l5 = plan[2]->legs[4];
  ASSERT_EQ(l5.mode, LegMode::Swing);
  const Eigen::Vector3d n(-std::sin(M_PI / 4), -std::cos(M_PI / 4), 0);
  EXPECT_NEAR((l5.swing.B - (axis + Eigen::Vector3d(0, 0, -0.53) + (r + rho) * n)).norm(), 0, 1e-12);
  // The roll.
  const Eigen::Vector3d rim(pole->centre.x() - r, 0, h);
  double last_gap = 0, last_tau = -1;
  for (int k = 0; k <= 40; ++k) {
    const BodyPose b = plan[3]->body(plan[3]->t0 + (plan[3]->t1 - plan[3]->t0) * k / 40.0);
    const Eigen::Vector3d rel = b.q.conjugate() * (rim - b.p);
    const double gap = -rel.z() - half_c;
    const Eigen::Vector3d long_axis = b.q * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::fabs(long_axis.y()), 1, 1e-9) << "the long axis stays along the rim";
    const Eigen::Vector3d up = b.q * Eigen::Vector3d::UnitY();  // the left side, up before the roll
    const double tau = std::atan2(up.x(), up.z());
    EXPECT_GE(gap, 0.045 - 1e-9);
    EXPECT_LE(gap, 0.07 + 1e-9);
    EXPECT_GE(gap, last_gap - 1e-9);
    EXPECT_GE(tau, last_tau - 1e-9);
    last_gap = gap;
    last_tau = tau;
  }
  EXPECT_NEAR(last_tau, 35 * M_PI / 180, 1e-9);
  EXPECT_NEAR(last_gap, 0.07, 1e-9);
}

TEST(Stages, OntoTopPlanTuckHoldsALegOffTheSupportCarriedWithTheBodyUntilItStepsAgain) {
  // tuck 1: leg 1 leaves the side for a point 5 cm ahead of, 10 cm outboard of and 5 cm above
  // its hip; it is then held there (carried, not supporting: a contact would be a collision)
  // through the roll, until `top 1` steps it onto the disc from there.
  const Model m = plan_model("tuck 1 0.05 0.1 0.05; roll 0.3 0.05 10; top 1 -0.1 -0.1");
  std::vector<const Stage*> plan;
  for (const Stage& s : m.programme.stages)
    if (s.name.rfind("onto_top.", 0) == 0) plan.push_back(&s);
  ASSERT_EQ(plan.size(), 3u);
  const Eigen::Vector3d body_t = m.robot.body_p_attach[0] + Eigen::Vector3d(0.05, -0.1, 0.05);  // leg 1 is on the right
  const LegPlan& tuck = plan[0]->legs[0];
  ASSERT_EQ(tuck.mode, LegMode::Swing);
  EXPECT_FALSE(tuck.carried);
  EXPECT_FALSE(plan[0]->non_supporting[0]) << "it lifts off the support in its own stage";
  const BodyPose end0 = plan[0]->body(plan[0]->t1);
  EXPECT_NEAR((tuck.swing.B - (end0.p + end0.q * body_t)).norm(), 0, 1e-12);
  const LegPlan& held = plan[1]->legs[0];
  ASSERT_EQ(held.mode, LegMode::Swing);
  EXPECT_TRUE(held.carried);
  EXPECT_TRUE(plan[1]->non_supporting[0]);
  EXPECT_NEAR((held.body_target - body_t).norm(), 0, 1e-12);
  for (int leg = 1; leg < kLegs; ++leg) EXPECT_FALSE(plan[1]->non_supporting[leg]) << leg;
  const LegPlan& step = plan[2]->legs[0];
  ASSERT_EQ(step.mode, LegMode::Swing);
  EXPECT_FALSE(step.carried);
  EXPECT_FALSE(plan[2]->non_supporting[0]);
  const BodyPose end1 = plan[1]->body(plan[1]->t1);
  EXPECT_NEAR((step.swing.A - (end1.p + end1.q * body_t)).norm(), 0, 1e-9) << "it steps from where it was held";
  EXPECT_NE(plan_error("tuck 1 0.05 0.1").find("expected a number for z"), std::string::npos);
}

namespace {
std::string load_error(const std::string& path, const std::vector<std::string>& sets) {
  try {
    load_scenario(path, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

// pole.top_plan_file: the shipped plan lives in configs/plans/onto_top.plan.  Its content, not its path,
// is the run's pole.top_plan (so in its parameters and digest); the same plan inline builds the same
// programme; a --set of either replaces the scenario's other; both at once, or a missing file, are
// input errors naming the keys and the file.
TEST(Stages, TheOntoTopPlanFileIsReadIntoTheRunsParametersAndAnInlinePlanOfTheSameTextBuildsTheSame) {
  const std::string scenario = "configs/scenarios/pole_climb.toml";
  const std::string text = read_text("configs/plans/onto_top.plan");
  ASSERT_GT(text.size(), 1000u);
  const LoadedScenario shipped = load_scenario(scenario, {});
  EXPECT_EQ(shipped.params.string("pole.top_plan"), text);
  EXPECT_EQ(shipped.params.string("pole.top_plan_file"), "");
  // The same text inline (as a --set replaces the scenario's file): the same stages, the same footholds.
  const LoadedScenario inl = load_scenario(scenario, {"pole.top_plan='''" + text + "'''"});
  EXPECT_EQ(inl.params.string("pole.top_plan"), text);
  const Programme& a = shipped.model.programme;
  const Programme& b = inl.model.programme;
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (std::size_t k = 0; k < a.stages.size(); ++k) {
    EXPECT_EQ(a.stages[k].name, b.stages[k].name);
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_EQ(a.stages[k].legs[i].foothold, b.stages[k].legs[i].foothold) << a.stages[k].name << " leg " << i + 1;
      EXPECT_EQ(a.stages[k].legs[i].final_press(), b.stages[k].legs[i].final_press()) << a.stages[k].name << " leg " << i + 1;
    }
  }
  // An empty inline plan is the paper's seven stages, whatever the scenario's file.
  const LoadedScenario paper = load_scenario(scenario, {"pole.top_plan=\"\""});
  EXPECT_EQ(paper.params.string("pole.top_plan"), "");
  EXPECT_LT(paper.model.programme.stages.size(), a.stages.size());
  // A changed file is a changed run: another file, given by --set, relative to the scenario.
  const std::string other = "configs/scenarios/.stages_test_other.plan";
  { std::ofstream(other) << "side 56 -0.04 0; top 5 0.05 0.12;\n"; }
  const LoadedScenario changed = load_scenario(scenario, {"pole.top_plan_file=\".stages_test_other.plan\""});
  std::remove(other.c_str());
  EXPECT_EQ(changed.params.string("pole.top_plan"), "side 56 -0.04 0; top 5 0.05 0.12;\n");
  // Errors name the keys and the file.
  const std::string both = load_error(scenario, {"pole.top_plan_file=\"../plans/onto_top.plan\"", "pole.top_plan=\"top 5 0 0.1\""});
  EXPECT_NE(both.find("pole.top_plan_file"), std::string::npos) << both;
  EXPECT_NE(both.find("'pole.top_plan' are both given"), std::string::npos) << both;
  const std::string missing = load_error(scenario, {"pole.top_plan_file=\"nowhere.plan\""});
  EXPECT_NE(missing.find("configs/scenarios/nowhere.plan not found"), std::string::npos) << missing;
  EXPECT_NE(missing.find("pole.top_plan_file"), std::string::npos) << missing;
}

// pole.top_search_m: the plan's first step onto the top (leg 6 in onto_top.16) searches for the top,
// straight down, so that the gap it finds corrects the leg odometry; no later step does (they come after
// the drift is known; near the rim a search's press was read as odometry error).  0: no search at all.
TEST(Stages, OnlyThePlansFirstStepOntoTheTopSearchesForIt) {
  auto searches = [](const std::string& value) {
    std::vector<std::string> found;
    const LoadedScenario sc = load_scenario("configs/scenarios/pole_climb.toml", {"pole.top_search_m=" + value});
    for (const Stage& st : sc.model.programme.stages)
      for (int leg = 0; leg < kLegs; ++leg) {
        const LegPlan& lp = st.legs[std::size_t(leg)];
        if (lp.mode != LegMode::Swing || lp.swing.search_m <= 0) continue;
        found.push_back(st.name + " leg " + std::to_string(leg + 1));
        EXPECT_LT((lp.swing.search_dir + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
        EXPECT_EQ(lp.swing.search_m, 0.02);
      }
    return found;
  };
  EXPECT_EQ(searches("0.02"), std::vector<std::string>{"onto_top.16 leg 6"});
  EXPECT_TRUE(searches("0").empty());
}
