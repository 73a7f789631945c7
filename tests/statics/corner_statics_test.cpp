// The corner's statics (issue 16, SPEC §9): squeezing a convex wedge of interior angle θ needs
// μ ≥ tan(θ/2) before the weight is carried, and more once it is.  Checked on the stances of the
// corner's own programme (configs/scenarios/corner.toml) whose standing feet all stand on the
// corner's two faces, with the LP's own force distribution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/sim/params.hpp"
#include "core/statics/least_friction.hpp"
#include "core/statics/programme_statics.hpp"
#include "core/statics/stance.hpp"
#include "experiments/scenario.hpp"

using namespace hexclimb;

namespace {
const char* kCorner = "configs/scenarios/corner.toml";

struct FaceStance {
  double t_s;
  double mu;           ///< μ* of the stance
  double n_left = 0;   ///< total normal force of the LP's distribution on the +y face [N]
  double n_right = 0;  ///< ... on the −y face [N]
  int standing = 0;
};

struct CornerStatics {
  double theta = 0;        ///< [rad]
  double weight_n = 0;
  std::vector<FaceStance> stances;
  double largest = 0;      ///< the largest μ* over them
};

/// The stances of the corner programme at `overrides` whose standing feet all stand on the faces.
CornerStatics corner_statics(const std::vector<std::string>& overrides, double sample_s = 0.02) {
  const LoadedScenario sc = load_scenario(kCorner, overrides);
  const Model& m = sc.model;
  CornerStatics out;
  out.theta = sc.params.real("corner.angle_deg") * M_PI / 180;
  out.weight_n = m.robot.total_mass * kGravity;
  const Obstacle* corner = nullptr;
  for (const Obstacle& o : m.obstacles)
    if (o.name == "corner") corner = &o;
  EXPECT_NE(corner, nullptr);
  if (!corner) return out;
  const ProgrammeStances ps = programme_stances(m, sample_s);
  const auto u_max = drive_limits(m.drives, m.perturb);
  StaticsSolver solver;
  for (const StaticsSample& smp : ps.samples) {
    if (smp.unreachable_leg >= 0) continue;
    const Stance& s = smp.stance;
    bool on_faces = true;
    int standing = 0;
    for (int leg = 0; leg < kLegs; ++leg) {
      if (!s.standing[leg]) continue;
      ++standing;
      const SurfaceQuery q = query(*corner, s.world_p_contact[leg]);
      if (std::fabs(q.distance) > 1e-6 || q.surface != SurfaceKind::Side || std::fabs(s.world_n[leg].z()) > 1e-9) on_faces = false;
    }
    if (!on_faces || standing == 0) continue;
    const StaticsProblem p = stance_problem(m.robot, u_max, s);
    const LeastFriction r = solver.least_friction(p);
    FaceStance f{smp.t_s, r.mu};
    f.standing = standing;
    for (std::size_t i = 0; i < r.forces.size(); ++i) {
      const double n = p.contacts[i].world_n.dot(r.forces[i]);
      (p.contacts[i].world_n.y() > 0 ? f.n_left : f.n_right) += n;
    }
    out.stances.push_back(f);
    out.largest = std::max(out.largest, r.mu);
  }
  return out;
}
}  // namespace

TEST(CornerStatics, EveryStanceOnTheFacesNeedsMoreThanOneAndTheSqueezeBound) {
  const CornerStatics c = corner_statics({});
  ASSERT_NEAR(c.theta, M_PI / 2, 1e-12);
  ASSERT_GT(c.stances.size(), 100u) << "the default programme has few stances on the faces";
  int finite = 0;
  for (const FaceStance& f : c.stances) {
    EXPECT_GT(f.mu, 1.0) << "t = " << f.t_s;
    if (!std::isfinite(f.mu)) continue;
    ++finite;
    // Force balance alone (SPEC §9): along the approach, each face's normal force needs an
    // equal in-face friction on a 90° corner (H_k = N_other), and the friction carries the
    // weight, so Σ_k μ² N_k² ≥ Σ_k (N_other² + V_k²) with V_1 + V_2 = m g:
    // μ² ≥ 1 + (m g / 2N)² with N the rms of the two faces' normal forces (= N per face when
    // they are equal).  The LP's distribution at μ* satisfies its pyramids, inside the cones.
    const double n_rms = std::sqrt((f.n_left * f.n_left + f.n_right * f.n_right) / 2);
    ASSERT_GT(n_rms, 0) << "t = " << f.t_s;
    const double bound = std::sqrt(1 + std::pow(c.weight_n / (2 * n_rms), 2));
    EXPECT_GE(f.mu, bound * (1 - 1e-6)) << "t = " << f.t_s << " N " << f.n_left << " / " << f.n_right;
    // ... and so with the larger face's N (a weaker bound).
    const double n_max = std::max(f.n_left, f.n_right);
    EXPECT_GE(f.mu, std::sqrt(1 + std::pow(c.weight_n / (2 * n_max), 2)) * (1 - 1e-6)) << "t = " << f.t_s;
  }
  EXPECT_GT(finite, 0);
}

TEST(CornerStatics, TheLargestBoundRisesWithTheAngleAndStaysAboveTanHalfTheta) {
  // The default programme at each angle: x_f follows θ (corner.span_per_deg).  At 60° some of
  // its samples are out of reach and some α joints past their stops: the statics skip the first
  // and do not judge the second, so the faces' stances still say what the friction must be.
  double last = 0;
  for (double deg : {60.0, 90.0, 120.0}) {
    const CornerStatics c = corner_statics({"corner.angle_deg=" + std::to_string(deg)});
    std::printf("corner %.0f deg: %zu stances on the faces, largest mu* %.4f, tan(theta/2) %.4f\n", deg, c.stances.size(), c.largest,
                std::tan(c.theta / 2));
    ASSERT_GT(c.stances.size(), 50u) << deg << " deg: few stances on the faces";
    const double t = std::tan(c.theta / 2);
    // Along the approach each face's normal force must be cancelled by in-face friction:
    // μ ≥ tan(θ/2) at every stance on the faces, and more once the weight is carried.
    for (const FaceStance& f : c.stances) EXPECT_GT(f.mu, t) << deg << " deg, t = " << f.t_s;
    EXPECT_GT(c.largest, t) << deg << " deg";
    EXPECT_GT(c.largest, last) << deg << " deg: the largest mu* does not rise with the angle";
    last = c.largest;
  }
}

TEST(CornerScenario, BadInputNamesTheKeyAndTheLimit) {
  try {
    load_scenario(kCorner, {"corner.angle_deg=30"});
    FAIL() << "an angle of 30 deg was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("corner.angle_deg"), std::string::npos) << msg;
    EXPECT_NE(msg.find("40"), std::string::npos) << msg;
  }
  try {
    load_scenario(kCorner, {"corner.angle_deg=151"});
    FAIL() << "an angle of 151 deg was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("150"), std::string::npos) << e.what();
  }
  try {
    load_scenario(kCorner, {"corner.height=0.8"});
    FAIL() << "a corner 0.8 m tall was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("corner.height"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at least"), std::string::npos) << msg;
  }
  try {
    load_scenario(kCorner, {"corner.angle_deg=150", "corner.span_per_deg=-0.01"});
    FAIL() << "a negative foothold half-span was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("corner.span_per_deg"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at least 0.02 m"), std::string::npos) << msg;
  }
  // The minimum it names is accepted, a millimetre less is not.
  std::string minimum;
  try {
    load_scenario(kCorner, {"corner.height=0.8"});
  } catch (const InputError& e) {
    const std::string msg = e.what();
    const auto at = msg.find("at least ") + 9;
    minimum = msg.substr(at, msg.find(' ', at) - at);
  }
  ASSERT_FALSE(minimum.empty());
  EXPECT_NO_THROW(load_scenario(kCorner, {"corner.height=" + minimum}));
  EXPECT_THROW(load_scenario(kCorner, {"corner.height=" + std::to_string(std::stod(minimum) - 0.002)}), InputError);
}
