// pole_climb — climbing a vertical pole by friction alone (SPEC §6.2).
//
// Frames: the pole axis stands at world (D, 0); the paper's frame is
// ξ = y, η = D − x, ζ = z.  On the pole the body is vertical, its long axis up
// (body x → world z), its belly towards the pole (body z → world −x), its
// centre at distance d from the axis; feet stand on the two opposite
// generatrices ξ = ±x_f, η = 0 with x_f = r − inset, i.e. inside the surface:
// the servo error of each leg squeezes the pole (SPEC §6.2 "Why it holds").
//
// Climbing cycle (the paper leaves it open; hexclimb's design, in the
// modified-gallop spirit): the body stands still while pairs step — front
// pair up by 2x*, middle pair up by x*, rear pair up by 2x*, middle pair up by
// x* (the middle legs step twice as often, each time landing nearer the pair
// that moves next) — then the body rises by 2x* with all six feet standing.
// Four feet always stand while a pair swings.
#include <cmath>

#include "core/kinematics/robot_points.hpp"
#include "core/sim/model.hpp"
#include "core/sim/params.hpp"

namespace hexclimb {

namespace {
struct PoleParams {
  double radius = 0.24;       ///< r [m]
  double height = 1.2;        ///< h [m]
  double inset_m = 0.02;      ///< footholds at x_f = r − inset [m]
  double rim_margin_m = 0.04; ///< front feet stop this far below the rim [m]
  double d = 0.30;            ///< body centre to pole axis when on the pole [m]
  double h0 = 0.15;           ///< height of the body's edges on the ground [m]
  double x_star = 0.03;       ///< x*: half the nominal step [m]
  double stage_time = 0.8;    ///< t* [s]
  double step_height = 0.05;  ///< apex of the step cycle, away from the surface [m]
  double middle_gap = 0.20;   ///< middle feet land this far from the feet of the pair moving next [m]
  std::string start = "pole"; ///< "pole": start in the gallop stance on the pole
  double start_height = 0.6;  ///< start = pole: body centre height [m]
  std::int64_t cycles = 2;    ///< start = pole: climbing cycles (0 = hold only)
  double settle_time = 0.5;   ///< [s]
  double hold_time = 1.0;     ///< final hold [s]
  double friction_ground = 1.0, friction_pole_side = 1.0, friction_pole_top = 1.0;

  template <class V>
  void fields(V& v) {
    v("pole.radius", radius, "m", 0.05, 2.0, "r, pole radius");
    v("pole.height", height, "m", 0.2, 20, "h, pole height");
    v("pole.inset_m", inset_m, "m", 0.0, 0.2, "footholds lie this far inside the pole surface (squeeze)");
    v("pole.rim_margin_m", rim_margin_m, "m", 0.0, 0.5, "front feet stop this far below the top rim");
    v("pole.d", d, "m", 0.05, 2.0, "distance of the body centre from the pole axis on the pole");
    v("pole.h0", h0, "m", 0.05, 1.0, "height of the body's edges before the transition");
    v("pole.x_star", x_star, "m", 0.005, 0.5, "x*, half the nominal step");
    v("pole.stage_time", stage_time, "s", 0.05, 100, "t*, duration of a stage");
    v("pole.step_height", step_height, "m", 0.0, 0.5, "apex of the step cycle away from the surface");
    v("pole.middle_gap", middle_gap, "m", 0.0, 1.0, "middle feet land this far from the feet of the pair that moves next");
    v("pole.start", start, "where the robot starts", {"pole", "ground"});
    v("pole.start_height", start_height, "m", 0.0, 20, "start = pole: height of the body centre");
    v("pole.cycles", cycles, "-", 0, 1000, "start = pole: climbing cycles before the hold");
    v("pole.settle_time", settle_time, "s", 0.0, 100, "standing still before the first stage");
    v("pole.hold_time", hold_time, "s", 0.0, 100, "standing still at the end (hold)");
    v("contact.friction_ground", friction_ground, "-", 0.0, 10, "Coulomb friction of the ground");
    v("contact.friction_pole_side", friction_pole_side, "-", 0.0, 10, "Coulomb friction of the pole's side");
    v("contact.friction_pole_top", friction_pole_top, "-", 0.0, 10, "Coulomb friction of the pole's top disc");
  }
};

/// Geometry of the manoeuvre in world coordinates.
struct PoleFrame {
  const RobotModel& robot;
  PoleParams p;
  double D;  ///< pole axis at world x = D [m]

  Eigen::Quaterniond vertical() const { return Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())); }
  BodyPose on_pole(double zc) const {
    BodyPose b;
    b.p = Eigen::Vector3d(D - p.d, 0, zc);
    b.q = vertical();
    return b;
  }
  /// Point of the pole side on the leg's generatrix at height z.
  Eigen::Vector3d side_point(int leg, double z) const { return Eigen::Vector3d(D, robot.side[leg] * p.radius, z); }
  /// Foothold for a leg standing on the pole side at height z while the body is at `body`:
  /// the surface point moved inside the pole so that its normal depth is the inset.
  /// The direction is shaped by the leg's compliance (Δ ∝ J Jᵀ n for equal joint
  /// gains): a blocked foot's servo error then pushes along the normal only, so
  /// the squeeze does not spend the friction budget on parasitic tangential force.
  Eigen::Vector3d side_press(int leg, double z, const BodyPose& body) const {
    const Eigen::Vector3d surf = side_point(leg, z);
    const Eigen::Vector3d n_in(0, -robot.side[leg], 0);  // into the pole, world
    const Eigen::Matrix3d R = body.q.toRotationMatrix();
    const Eigen::Vector3d rel = R.transpose() * (surf - body.p) - robot.body_p_attach[leg];
    const LegGeometry g = leg_geometry(robot, leg);
    const IkResult ik = leg_ik(g, rel, 0.0);
    if (ik.status != IkStatus::Ok) return p.inset_m * n_in;  // the run reports it unreachable
    const Eigen::Matrix3d J = R * leg_jacobian(g, ik.q);
    const Eigen::Vector3d dir = J * J.transpose() * n_in;
    return p.inset_m * dir / n_in.dot(dir);
  }
  Eigen::Vector3d away(int leg) const { return Eigen::Vector3d(0, robot.side[leg], 0); }
  /// Height of a leg's attachment when the body (vertical) is at zc.
  double attach_z(int leg, double zc) const { return zc + robot.body_p_attach[leg].x(); }
};

}  // namespace

void declare_pole_climb(ParamSet& p) { declare_fields(p, PoleParams{}); }

void build_pole_climb(const ParamSet& ps, Model* m) {
  const PoleParams pp = read_fields<PoleParams>(ps);
  const RobotModel& r = m->robot;
  const PoleFrame f{r, pp, pp.d + r.p.a / 2};
  if (pp.inset_m >= pp.radius) throw InputError("pole.inset_m must be smaller than pole.radius");
  if (pp.d - r.p.c / 2 <= pp.radius)
    throw InputError("pole.d = " + format_double(pp.d) + " m puts the body inside the pole (needs > pole.radius + robot.c/2 = " +
                     format_double(pp.radius + r.p.c / 2) + " m)");
  m->obstacles.push_back({"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0,
                          pp.friction_ground, pp.friction_ground});
  m->obstacles.push_back({"pole", ShapeKind::Cylinder, Eigen::Vector3d(f.D, 0, 0), Eigen::Vector3d(pp.radius, 0, pp.height),
                          0, pp.friction_pole_top, pp.friction_pole_side});
  if (pp.start != "pole") throw InputError("pole.start = \"ground\": the ground → pole transition is not implemented yet");

  const double xs = pp.x_star, dur = pp.stage_time;
  // Gallop start stance on the pole: front feet x* below their attachments, middle level, rear x* above.
  const double zc0 = pp.start_height;
  auto gallop_offset = [&](int leg) { return leg >= 4 ? -xs : leg <= 1 ? xs : 0.0; };
  std::array<Eigen::Vector3d, kLegs> press, start;
  for (int leg = 0; leg < kLegs; ++leg) {
    const double z = f.attach_z(leg, zc0) + gallop_offset(leg);
    press[leg] = f.side_press(leg, z, f.on_pole(zc0));
    start[leg] = f.side_point(leg, z);
  }
  const double lowest = f.attach_z(0, zc0) + gallop_offset(0);
  if (lowest < 0.05) throw InputError("pole.start_height: the rear feet would stand below the ground");
  const double top_needed = f.attach_z(4, zc0) + gallop_offset(4) + pp.cycles * 2 * xs + 2 * xs + pp.rim_margin_m;
  if (top_needed > pp.height)
    throw InputError("pole.height = " + format_double(pp.height) + " m is too short for pole.start_height and pole.cycles (needs at least " +
                     format_double(top_needed) + " m)");

  BodyPose body = f.on_pole(zc0);
  ProgrammeBuilder b(body, start, press);
  if (pp.settle_time > 0) b.stage_path("settle", pp.settle_time, hold_pose(body), body, {});
  auto step_pair = [&](const std::string& name, std::vector<int> legs, double dz) {
    std::vector<ProgrammeBuilder::Swing> sw;
    for (int leg : legs) {
      const double z = b.chord_end(leg).z() + dz;
      sw.push_back({leg, f.side_point(leg, z), f.away(leg), pp.step_height, false, f.side_press(leg, z, b.body())});
    }
    b.stage(name, dur, b.body(), sw);
  };
  double zc = zc0;
  // Middle pair to `gap` below the front feet (or above the rear feet): it takes over the
  // role of the pair that moves next, so the lever between upper and lower supports stays long.
  auto middle_to = [&](double z) { step_pair("climb", {2, 3}, z - b.chord_end(2).z()); };
  for (int k = 1; k <= pp.cycles; ++k) {
    middle_to(b.chord_end(4).z() - pp.middle_gap);
    step_pair("climb", {4, 5}, 2 * xs);
    middle_to(b.chord_end(0).z() + pp.middle_gap);
    step_pair("climb", {0, 1}, 2 * xs);
    zc += 2 * xs;
    b.stage("climb", dur, f.on_pole(zc), {});
  }
  if (pp.hold_time > 0) b.stage_path("hold", pp.hold_time, hold_pose(b.body()), b.body(), {});
  m->programme = std::move(b).build();

  const double stand_n = m->outcome.stand_force_n;
  const double goal_z = zc;
  m->goal = [stand_n, goal_z](const GoalView& g) -> std::string {
    if (std::fabs(g.body.world_p.z() - goal_z) > 0.05) return "body not at its final height";
    for (int leg = 0; leg < kLegs; ++leg)
      if (!g.feet[leg].active || g.feet[leg].normal_n <= stand_n)
        return "foot " + std::to_string(leg + 1) + " is not standing at the end";
    return "";
  };
}

}  // namespace hexclimb
