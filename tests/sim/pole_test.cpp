// Pole: holding still mid-pole by friction alone (issue 4's static fact).
#include <gtest/gtest.h>

#include "tests/sim/pole_rim.hpp"

#include <cmath>

#include "core/sim/params.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"
#include "tests/sim/friction_failure.hpp"

using namespace hexclimb;

namespace {
const char* kPole = "configs/scenarios/pole_climb.toml";
}

TEST(Pole, HoldingStillMidPoleCarriesTheWeightWithoutSliding) {
  // All six feet in stance mid-pole, the drives holding the pose for 2 s.
  RunJson r = run_scenario({kPole, rim_climb({"pole.start=\"pole\"", "pole.until=\"cycles\"", "pole.cycles=0", "pole.hold_time=2", "contact.friction=1.0"}), 0, "", 0});
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " " << r["failure_stage"];
  const double weight = 21.0 * 9.81;
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), weight, 0.02 * weight);
  EXPECT_LT(r["stage_stance_slip_max_m"]["hold"].get<double>(), 0.001);
  // Only friction carries it: the vertical friction of the feet on the pole's side is the
  // weight, no foot stands on the ground or the top, and the squeeze cancels sideways
  // (the x resultant need not vanish: the rear feet are wrapped off the generatrices).
  double friction_z = 0, normal_y = 0;
  for (const auto& c : r["final_contacts"]) {
    const std::string surface = c["surface"].is_null() ? "" : c["surface"].get<std::string>();
    const double n = std::hypot(c["normal_n"][0].get<double>(), c["normal_n"][1].get<double>(), c["normal_n"][2].get<double>());
    if (surface == "pole.side") {
      friction_z += c["friction_n"][2].get<double>();
      normal_y += c["normal_n"][1].get<double>();
    } else {
      EXPECT_LE(n, 5.0) << "leg " << c["leg"] << " on " << surface;
    }
  }
  EXPECT_NEAR(friction_z, weight, 0.01 * weight);
  EXPECT_LT(std::fabs(normal_y), 0.02 * weight);
  for (const auto& t : r["torque_peak_nm"]["per_joint"]) EXPECT_TRUE(std::isfinite(t.get<double>()));
  // The body hangs beside the pole, not on the ground: the pole carries it.
  EXPECT_GT(r["body_final"]["z"].get<double>(), 0.35);
}

TEST(Pole, SlipperyPoleCannotBeHeld) {
  // Friction 0.1, below the hold stance's static bound (mu* = 0.129 with the default keys): no
  // force distribution holds it, so the dynamics must not (measured: 0.15 slips, 0.2 holds).
  RunJson r = run_scenario({kPole, rim_climb({"pole.start=\"pole\"", "pole.until=\"cycles\"", "pole.cycles=0", "pole.hold_time=2", "contact.friction=0.1"}), 0, "", 0});
  ASSERT_GT(r["statics"]["min_friction"].get<double>(), 0.1);
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "slip");
  // A foot on the pole slides, in a stage whose own bound the friction is below.
  EXPECT_EQ(test::slip_surface(r), "pole") << r["events"].dump();
  EXPECT_GT(test::stage_static_bound(r, r["failure_stage"].get<std::string>()), 0.1) << r["failure_stage"];
}

TEST(Pole, TooShortPoleIsRejectedWithTheMinimum) {
  try {
    run_scenario({kPole, rim_climb({"pole.height=0.5"}), 0, "", 0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs at least"), std::string::npos) << e.what();
  }
}

TEST(Pole, ClimbsTwoCyclesAtFrictionOne) {
  RunJson r = run_scenario({kPole, rim_climb({"pole.start=\"pole\"", "pole.until=\"cycles\"", "contact.friction=1.0"}), 0, "", 0});
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " " << r["failure_stage"] << " " << r["failure_time_s"];
  // Two cycles raise the body by 4 x* = 0.12 m, carried by friction on the pole side alone.
  EXPECT_NEAR(r["body_final"]["z"].get<double>(), 0.45 + 0.12, 0.03);
  EXPECT_TRUE(r["stage_torque_peak_norm"].contains("climb"));
}

TEST(Pole, LowFrictionFailsOnThePoleBySlipOrFall) {
  // Two cycles from the pole need k_f 0.7.  At 0.4-0.5 the robot slides down so that the body
  // meets the pole within 3 ms of a foot's 2 cm slide (either event may come first: a
  // collision then); at 0.3 the slide comes 2 s earlier, clearly first.
  RunJson r = run_scenario({kPole, rim_climb({"pole.start=\"pole\"", "pole.until=\"cycles\"", "contact.friction=0.3"}), 0, "", 0});
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "slip");
  // Why: a foot on the pole slides in a climbing cycle whose stances need more than 0.3 statically
  // (the climb's bound, 0.41 at its worst stance).
  EXPECT_EQ(r["failure_stage"], "climb");
  EXPECT_EQ(test::slip_surface(r), "pole") << r["events"].dump();
  EXPECT_GT(test::stage_static_bound(r, "climb"), 0.3);
}

TEST(Pole, FromTheGroundOntoThePoleAndOneCycleUpAtFrictionOne) {
  // SPEC §6.2 ground → pole (stages ground_to_pole.1–4), then one climbing cycle, by friction alone.
  RunJson r = run_scenario({kPole, rim_climb({"pole.start=\"ground\"", "pole.until=\"cycles\"", "pole.cycles=1", "contact.friction=1.0"}), 0, "", 0});
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " " << r["failure_stage"] << " " << r["failure_time_s"];
  for (const char* s : {"ground_to_pole.1", "ground_to_pole.2", "ground_to_pole.3", "ground_to_pole.4", "climb"})
    EXPECT_TRUE(r["stage_torque_peak_norm"].contains(s)) << s;
  // Body vertical beside the pole at h0 + a/2 = 0.51 m, raised 2x* = 0.06 m by the cycle; the pole carries it.
  EXPECT_NEAR(r["body_final"]["z"].get<double>(), 0.51 + 0.06, 0.03);
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
}

TEST(Pole, FromTheGroundAtLowFrictionFailsBySlipOrFallAfterTheFirstStage) {
  // Measured (stance presses designed at both ends of each stage): one climbing cycle from the ground
  // holds from friction 0.75; at 0.5-0.7 the feet on the pole slide together in the first cycle and the
  // body meets the pole (tests/sim/friction_failure.hpp); at 0.4 (implicit 2 ms) a foot on the
  // ground slides in ground_to_pole.4 (3.84 s, as the explicit scheme at 0.25 ms; ground_to_pole.3
  // at 3.78 s while the implicit step's sliding anchor followed the foot, docs/physics.md).  That
  // stage's static bound is 0.28: a dynamic failure above the bound (the bound is a lower one), on
  // the ground, not the pole.
  RunJson r = run_scenario({kPole, rim_climb({"pole.start=\"ground\"", "pole.until=\"cycles\"", "pole.cycles=1", "contact.friction=0.4"}), 0, "", 0});
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "slip");
  EXPECT_EQ(r["failure_stage"], "ground_to_pole.4");
  EXPECT_EQ(test::slip_surface(r), "ground") << r["events"].dump();
  const double bound = test::stage_static_bound(r, "ground_to_pole.4");
  EXPECT_GT(bound, 0.2);
  EXPECT_LT(bound, 0.4);
}

TEST(Pole, TheRimClimbGoesFromTheGroundToTheRimAtFrictionOne) {
  // The rim climb: ground → pole, then as many climbing cycles as the 1.2 m pole allows.
  RunJson r = run_scenario({kPole, rim_climb({"contact.friction=1.0"}), 0, "", 0});
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " " << r["failure_stage"] << " " << r["failure_time_s"];
  // Body centre from h0 + a/2 = 0.51 m up five cycles of 2x* = 0.06 m: the front feet end 0.12 m below the rim.
  EXPECT_NEAR(r["body_final"]["z"].get<double>(), 0.51 + 5 * 0.06, 0.03);
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
}

TEST(Pole, TheRimClimbAtFrictionPointFourFailsBySlipOrFall) {
  // As from the ground with one cycle: a foot on the ground slides in ground_to_pole.4 (as the
  // explicit scheme at 0.25 ms), above that stage's static bound (0.28) and below the climb's (0.44)
  // it never reaches.
  RunJson r = run_scenario({kPole, rim_climb({"contact.friction=0.4"}), 0, "", 0});
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "slip");
  EXPECT_EQ(r["failure_stage"], "ground_to_pole.4");
  EXPECT_EQ(test::slip_surface(r), "ground") << r["events"].dump();
  EXPECT_LT(test::stage_static_bound(r, "ground_to_pole.4"), 0.4);
  EXPECT_GT(test::stage_static_bound(r, "climb"), 0.4);
}

TEST(Pole, HeightRatioSetsThePoleHeightAndATallerPoleTakesMoreCycles) {
  // h = 2.4a = 1.44 m (taller poles: see the scenario file — the body drifts towards the pole
  // over many cycles under the honest controller): the climb ends where the front edge is
  // within 2x* + x*_top of the rim.
  RunJson r = run_scenario({kPole, rim_climb({"pole.height_ratio=2.4", "contact.friction=1.0"}), 0, "", 0});
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " " << r["failure_stage"];
  const double zc = r["body_final"]["z"].get<double>();
  EXPECT_GT(zc + 0.3, 1.44 - 0.06 - 2 * 0.03 - 0.03);
  EXPECT_LT(zc + 0.3, 1.44);
}

namespace hexclimb {
namespace {
TEST(Pole, BellyClearanceMakesTheBodyDistanceFollowTheRadius) {
  // pole.belly_clearance > 0: d = r + c/2 + clearance, so a radius sweep keeps the belly's gap.
  for (double r : {0.18, 0.30}) {
    const Model m = load_scenario(kPole, rim_climb({"pole.radius=" + std::to_string(r), "pole.belly_clearance=0.045"})).model;
    const double d = r + m.robot.p.c / 2 + 0.045;
    bool found = false;
    for (const Obstacle& o : m.obstacles)
      if (o.name == "pole") {
        found = true;
        EXPECT_NEAR(o.centre.x(), d + m.robot.p.a / 2, 1e-12);  // the axis at D = d + a/2
        EXPECT_NEAR(o.size.x(), r, 1e-12);
      }
    EXPECT_TRUE(found);
  }
}
}  // namespace
}  // namespace hexclimb
