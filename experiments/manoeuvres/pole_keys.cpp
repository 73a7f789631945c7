#include "experiments/manoeuvres/pole_keys.hpp"

namespace hexclimb {

void PoleBaseParams::resolve(const RobotModel& r) {
  if (height_ratio > 0) pole.height = height_ratio * r.p.a;
  if (belly_clearance > 0) pole.d = pole.radius + r.p.c / 2 + belly_clearance;
  if (!(transition.stage_time > 0)) transition.stage_time = gallop.stage_time;
  if (pole.inset_m >= pole.radius) throw InputError("pole.inset_m must be smaller than pole.radius");
  if (pole.d - r.p.c / 2 <= pole.radius)
    throw InputError("pole.d = " + format_double(pole.d) + " m puts the body inside the pole (needs > pole.radius + robot.c/2 = " +
                     format_double(pole.radius + r.p.c / 2) + " m)");
}

void add_ground_and_pole(Model* m, const PoleFrame& f, double friction_ground, double friction_pole_top,
                         double friction_pole_side) {
  m->obstacles.push_back({"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0,
                          friction_ground, friction_ground});
  m->obstacles.push_back({"pole", ShapeKind::Cylinder, Eigen::Vector3d(f.D, 0, 0), Eigen::Vector3d(f.p.radius, 0, f.p.height),
                          0, friction_pole_top, friction_pole_side});
}

PoleStart ground_start(const PoleFrame& f, const GroundToPoleParams& p) {
  const GroundStance g = ground_stance(f, p);
  PoleStart s;
  s.body = g.body;
  s.feet = g.feet;
  for (auto& v : s.press) v.setZero();
  return s;
}

PoleStart top_start(const PoleFrame& f, const PoleBaseParams& base, const OntoTopParams& top) {
  const PoleStart g = ground_start(f, base.transition);
  ProgrammeBuilder b(g.body, g.feet, g.press);
  append_ground_to_climbing_stance(b, f, base.swing, base.transition, base.gallop);
  const double zc0 = f.p.h0 + f.robot.p.a / 2;
  const std::int64_t cycles = rim_cycles(base.gallop, zc0, onto_top_start_z(f, top));
  const double zc = append_gallop_climb(b, f, base.swing, base.gallop, zc0, cycles);
  append_onto_top(b, f, base.swing, top, base.gallop.stage_time, zc);
  PoleStart s;
  s.body = b.body();
  for (int leg = 0; leg < kLegs; ++leg) {
    s.feet[std::size_t(leg)] = b.chord_end(leg);
    s.press[std::size_t(leg)] = b.foot(leg) - b.chord_end(leg);
  }
  return s;
}

}  // namespace hexclimb
