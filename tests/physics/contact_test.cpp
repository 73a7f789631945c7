// The foot contact model against physics facts: a block on a slope sticks
// below tan θ = k_f and slides above it; a resting block's normal force is its weight.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/model/obstacles.hpp"
#include "core/physics/contact.hpp"

using namespace hexclimb;

namespace {
// A 2 kg point block on the ground plane; the slope is modelled by tilting
// gravity by θ about the y axis (the same physics as a plane tilted by θ).
struct BlockRun {
  double slid_m;
  double normal_n;
};

BlockRun slide_block(double theta, double kf, double seconds = 2.0) {
  const double m = 2.0, g = 9.81, dt = 1e-4;
  const Eigen::Vector3d grav(g * std::sin(theta), 0, -g * std::cos(theta));
  std::vector<Obstacle> obs{{"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, kf, kf}};
  ContactParams cp;
  FootContact c;
  Eigen::Vector3d p(0, 0, -m * g * std::cos(theta) / cp.stiffness), v = Eigen::Vector3d::Zero();
  double slid = 0;
  for (int k = 0; k < int(seconds / dt); ++k) {
    foot_contact(cp, obs, p, v, 0.0, &c);
    if (k * dt > 0.5) slid += c.slip_step_m;  // after the loading transient
    v += dt * (grav + c.world_f / m);
    p += dt * v;
  }
  return {slid, c.normal_n};
}
}  // namespace

TEST(Contact, BlockOnSlopeSticksBelowAndSlidesAboveTheFrictionAngle) {
  for (double kf : {0.3, 0.6, 1.0}) {
    const double theta_c = std::atan(kf);
    const BlockRun stick = slide_block(std::atan(0.98 * kf), kf);
    const BlockRun slide = slide_block(std::atan(1.02 * kf), kf);
    EXPECT_LT(stick.slid_m, 1e-4) << "k_f " << kf;
    EXPECT_GT(slide.slid_m, 0.01) << "k_f " << kf;
    (void)theta_c;
  }
}

TEST(Contact, RestingBlockNormalForceEqualsWeight) {
  const BlockRun r = slide_block(0.0, 0.8);
  EXPECT_NEAR(r.normal_n, 2.0 * 9.81, 2.0 * 9.81 * 1e-3);
  EXPECT_LT(r.slid_m, 1e-9);
}

TEST(Contact, UnilateralReleaseForgetsTheAnchor) {
  std::vector<Obstacle> obs{{"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, 1, 1}};
  ContactParams cp;
  FootContact c;
  foot_contact(cp, obs, Eigen::Vector3d(0, 0, 0.019), Eigen::Vector3d::Zero(), 0.02, &c);
  EXPECT_TRUE(c.active);  // a 2 cm ball foot 1 mm into the ground
  EXPECT_NEAR(c.normal_n, cp.stiffness * 0.001, 1e-6);
  EXPECT_NEAR(c.world_p_contact.z(), -0.001, 1e-12);
  // Moving up fast: the damping term would pull — the contact releases instead.
  foot_contact(cp, obs, Eigen::Vector3d(0, 0, 0.0191), Eigen::Vector3d(0, 0, 5.0), 0.02, &c);
  EXPECT_FALSE(c.active);
  EXPECT_EQ(c.normal_n, 0.0);
  foot_contact(cp, obs, Eigen::Vector3d(0, 0, 0.021), Eigen::Vector3d::Zero(), 0.02, &c);
  EXPECT_FALSE(c.active);
}

TEST(Obstacles, SignedDistancesAndNormals) {
  Obstacle pole{"pole", ShapeKind::Cylinder, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.24, 0, 1.2), 0, 1, 1};
  SurfaceQuery q = query(pole, Eigen::Vector3d(1 - 0.3, 0, 0.6));
  EXPECT_NEAR(q.distance, 0.06, 1e-12);
  EXPECT_NEAR(q.normal.x(), -1, 1e-12);
  EXPECT_EQ(q.surface, SurfaceKind::Side);
  q = query(pole, Eigen::Vector3d(1.1, 0, 1.25));
  EXPECT_NEAR(q.distance, 0.05, 1e-12);
  EXPECT_EQ(q.surface, SurfaceKind::Top);
  q = query(pole, Eigen::Vector3d(1.0, 0.2, 1.0));  // inside, nearer the side
  EXPECT_NEAR(q.distance, -0.04, 1e-12);
  Obstacle box{"ledge", ShapeKind::Box, Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(1, 2, 1), 0, 1, 1};
  q = query(box, Eigen::Vector3d(0.8, 1.3, 1.0));  // outside near a vertical edge
  EXPECT_NEAR(q.distance, std::hypot(0.3, 0.3), 1e-12);
  q = query(box, Eigen::Vector3d(0.0, 0.0, 0.95));
  EXPECT_NEAR(q.distance, -0.05, 1e-12);
  EXPECT_EQ(q.surface, SurfaceKind::Top);
  Obstacle corner{"corner", ShapeKind::Corner, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(0, 0, 3), M_PI, 1, 1};
  // Edge points towards −x (the approaching robot); faces at ±45°.
  q = query(corner, Eigen::Vector3d(1.9, 0, 1));
  EXPECT_NEAR(q.distance, 0.1, 1e-12);
  q = query(corner, Eigen::Vector3d(2.5, 0.5 + 0.1 * std::sqrt(2.0), 1));  // in front of the +y face
  EXPECT_NEAR(q.distance, 0.1, 1e-12);
  EXPECT_LT(query(corner, Eigen::Vector3d(2.5, 0, 1)).distance, 0);
}

TEST(Obstacles, CornerOfAnyAngleHasExactSignedDistance) {
  // A corner of interior angle θ (its edge towards −x): compare with the distance to a dense
  // sampling of its boundary (two faces and the top), outside and inside, and check the
  // normal against finite differences of the distance.
  for (double deg : {50.0, 60.0, 90.0 + 1e-9, 120.0, 145.0}) {
    const double th = deg * M_PI / 180;
    Obstacle c{"corner", ShapeKind::Corner, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(0, 0, 1.5), M_PI, 1, 1};
    c.dihedral_rad = th;
    const Eigen::Vector3d f1(std::cos(th / 2), std::sin(th / 2), 0), f2(std::cos(th / 2), -std::sin(th / 2), 0);  // along the faces
    auto boundary_distance = [&](const Eigen::Vector3d& p) {
      double best = 1e9;
      for (int i = 0; i <= 600; ++i)
        for (int k = 0; k <= 60; ++k) {
          const double s = 3.0 * i / 600, z = 1.5 * k / 60;
          for (const Eigen::Vector3d& f : {f1, f2}) best = std::min(best, (p - (c.centre + s * f + Eigen::Vector3d(0, 0, z))).norm());
        }
      for (int i = 0; i <= 200; ++i)  // the top, a fan of segments from the edge
        for (int j = 0; j <= 40; ++j) {
          const double s = 3.0 * i / 200, u = double(j) / 40;
          const Eigen::Vector3d q = c.centre + s * ((1 - u) * f1 + u * f2) + Eigen::Vector3d(0, 0, 1.5);
          best = std::min(best, (p - q).norm());
        }
      return best;
    };
    const std::vector<Eigen::Vector3d> pts = {{1.7, 0.0, 0.7}, {1.8, 0.4, 0.5}, {2.3, 0.9, 1.0}, {1.9, -0.5, 1.7},
                                              {2.4, 0.05, 0.9}, {2.2, -0.02, 1.4}, {1.95, 0.3, 1.8}};
    for (const Eigen::Vector3d& p : pts) {
      const SurfaceQuery q = query(c, p);
      EXPECT_NEAR(std::fabs(q.distance), boundary_distance(p), 6e-3) << deg << " deg at " << p.transpose();
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[k] = h;
        EXPECT_NEAR((query(c, p + e).distance - query(c, p - e).distance) / (2 * h), q.normal[k], 1e-5)
            << deg << " deg at " << p.transpose() << " component " << k;
      }
    }
    // The paper's foothold line: a point x_f off the bisector at η_e = x_f / tan(θ/2) behind the edge is on a face.
    const double xf = 0.24;
    EXPECT_NEAR(query(c, c.centre + Eigen::Vector3d(xf / std::tan(th / 2), xf, 0.5)).distance, 0, 1e-12) << deg;
  }
}
