#include "core/motion/programme.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/motion/blend.hpp"

namespace hexclimb {

BodyPath blended_move(const BodyPose& from, const BodyPose& to, double t0, double duration) {
  // Relative rotation as axis-angle, so that ω = λ̇ · angle · axis (world frame).
  const Eigen::AngleAxisd rel(to.q * from.q.conjugate());
  const Eigen::Vector3d rel_rotvec = rel.angle() * rel.axis();
  return [=](double t) {
    const Blend b = blend(t, t0, duration);
    BodyPose out;
    out.p = from.p + b.lambda * (to.p - from.p);
    out.v = b.lambda_dot * (to.p - from.p);
    out.q = from.q.slerp(b.lambda, to.q);
    out.w = b.lambda_dot * rel_rotvec;
    return out;
  };
}

BodyPath hold_pose(const BodyPose& at) {
  BodyPose still = at;
  still.v.setZero();
  still.w.setZero();
  return [still](double) { return still; };
}

BodyPath differentiated_path(std::function<BodyPose(double)> pose) {
  return [pose = std::move(pose)](double t) {
    const double h = 1e-6;
    BodyPose b = pose(t);
    const BodyPose p1 = pose(t + h), p0 = pose(t - h);
    b.v = (p1.p - p0.p) / (2 * h);
    const Eigen::AngleAxisd dq(p1.q * p0.q.conjugate());
    b.w = dq.angle() * dq.axis() / (2 * h);
    return b;
  };
}

PointMotion carried_point(const BodyPose& body, const Eigen::Vector3d& body_target) {
  const Eigen::Vector3d rel = body.q * body_target;
  return {body.p + rel, body.v + body.w.cross(rel)};
}

int Programme::stage_at(double t) const {
  // Stages are contiguous and sorted: binary search on t1.
  auto it = std::upper_bound(stages.begin(), stages.end(), t, [](double x, const Stage& s) { return x < s.t1; });
  if (it == stages.end()) return int(stages.size()) - 1;
  return int(it - stages.begin());
}

ProgrammedState Programme::eval(double t, const FootLatch* latch) const {
  ProgrammedState out;
  out.stage = stage_at(t);
  const Stage& s = stages[out.stage];
  const double tc = std::min(t, s.t1);
  out.body = s.body(tc);
  if (t > s.t1) {
    out.body.v.setZero();
    out.body.w.setZero();
  }
  for (int leg = 0; leg < kLegs; ++leg) {
    const LegPlan& lp = s.legs[leg];
    ProgrammedLeg& pl = out.legs[leg];
    pl.mode = lp.mode;
    pl.straighten = lp.straighten;
    const std::optional<Eigen::Vector3d>* sensed = latch ? &latch->stand[leg] : nullptr;
    if (lp.mode == LegMode::Stance) {
      pl.world_p = (sensed && sensed->has_value()) ? Eigen::Vector3d(**sensed + lp.press) : lp.foothold;
      pl.world_v.setZero();
      if (press_blend_s > 0 && out.stage > 0 && stages[std::size_t(out.stage - 1)].legs[leg].mode == LegMode::Stance) {
        const Eigen::Vector3d change = lp.press - stages[std::size_t(out.stage - 1)].legs[leg].final_press();
        const Blend r = blend(tc, s.t0, std::min(press_blend_s, s.t1 - s.t0));
        pl.world_p -= change * (1 - r.lambda);
        if (t <= s.t1) pl.world_v = change * r.lambda_dot;
      }
      if (lp.press_end) {
        const Eigen::Vector3d change = *lp.press_end - lp.press;
        const Blend r = blend(tc, lp.press_t0, std::max(lp.press_t1 - lp.press_t0, 1e-9));
        pl.world_p += change * r.lambda;
        if (t <= s.t1) pl.world_v += change * r.lambda_dot;
      }
      if (latch && latch->landed_from[leg] && sensed && sensed->has_value()) {
        const Blend r = blend(tc, s.t0, std::min(latch->ramp_s, s.t1 - s.t0));
        const Eigen::Vector3d gap = pl.world_p - *latch->landed_from[leg];
        pl.world_p = *latch->landed_from[leg] + gap * r.lambda;
        if (t <= s.t1) pl.world_v = gap * r.lambda_dot;
      }
      if (latch && latch->shift.squaredNorm() > 0) {
        const Blend r = blend(tc, s.t0, s.t1 - s.t0);
        pl.world_p += latch->shift * r.lambda;
        if (t <= s.t1) pl.world_v += latch->shift * r.lambda_dot;
      }
    } else {
      StepCycle cycle = lp.swing;
      if (!latch) cycle.search_m = 0;  // a search is the controller's: the nominal programme lands at B
      if (sensed && sensed->has_value()) {
        cycle.A = **sensed;
        if (latch->release_from[leg] && cycle.press_fraction > 0) {
          if (cycle.release_lift_m > 0) cycle.A += cycle.release_lift_m * latch->release_normal[leg];
          cycle.press_A = *latch->release_from[leg] - cycle.A;
          cycle.normal_A = latch->release_normal[leg];
          cycle.shear_share = latch->shear_share;
        }
      }
      if (lp.carried) {  // held with the body (a straightened leg): no step cycle, no latch
        const PointMotion m = carried_point(out.body, lp.body_target);
        pl.world_p = m.p;
        pl.world_v = m.v;
        continue;
      }
      if (latch && latch->touched[leg]) {  // a search met the support: stay there
        pl.world_p = *latch->touched[leg];
        pl.world_v.setZero();
        continue;
      }
      const PointMotion m = step_cycle(cycle, tc, s.t0, s.t1 - s.t0);
      pl.world_p = m.p;
      pl.world_v = t > s.t1 ? Eigen::Vector3d::Zero() : m.v;
    }
  }
  return out;
}

namespace {
std::array<Eigen::Vector3d, kLegs> no_press() {
  std::array<Eigen::Vector3d, kLegs> z;
  for (auto& v : z) v.setZero();
  return z;
}
}  // namespace

ProgrammeBuilder::ProgrammeBuilder(const BodyPose& body, const std::array<Eigen::Vector3d, kLegs>& feet)
    : ProgrammeBuilder(body, feet, no_press()) {}

ProgrammeBuilder::ProgrammeBuilder(const BodyPose& body, const std::array<Eigen::Vector3d, kLegs>& start_feet,
                                   const std::array<Eigen::Vector3d, kLegs>& press)
    : body_(body), chord_(start_feet), press_(press) {
  body_.v.setZero();
  body_.w.setZero();
  prog_.initial_body = body_;
  prog_.start_feet = start_feet;
  for (int leg = 0; leg < kLegs; ++leg) prog_.initial_feet[leg] = start_feet[leg] + press[leg];
}

void ProgrammeBuilder::stage(const std::string& name, double duration, const BodyPose& body_to,
                             const std::vector<Swing>& swings) {
  BodyPose end = body_to;
  end.v.setZero();
  end.w.setZero();
  stage_path(name, duration, blended_move(body_, end, t_, duration), end, swings);
}

void ProgrammeBuilder::stage_path(const std::string& name, double duration, BodyPath path, const BodyPose& body_end,
                                  const std::vector<Swing>& swings) {
  if (!(duration > 0)) throw std::logic_error("stage " + name + ": duration must be positive");
  Stage s;
  s.name = name;
  s.t0 = t_;
  s.t1 = t_ + duration;
  s.body = std::move(path);
  int stance = kLegs;
  for (int leg = 0; leg < kLegs; ++leg) {
    s.legs[leg].foothold = foot(leg);
    s.legs[leg].press = press_[leg];
  }
  for (const Swing& sw : swings) {
    LegPlan& lp = s.legs[sw.leg];
    if (lp.mode == LegMode::Swing) throw std::logic_error("stage " + name + ": a leg swings twice");
    lp.mode = LegMode::Swing;
    lp.swing = StepCycle{chord_[sw.leg], sw.target, sw.e_n.normalized(), sw.height_m, press_[sw.leg], sw.press,
                         sw.press_fraction, sw.chord_window};
    lp.swing.release_lift_m = sw.release_lift_m;
    lp.straighten = sw.straighten;
    lp.airborne = sw.airborne;
    if (sw.carried) {
      lp.carried = true;
      lp.body_target = sw.target;
      lp.swing.B = body_end.p + body_end.q * sw.target;
    }
    --stance;
  }
  s.expect_stance = stance > 0;
  for (const Swing& sw : swings) {
    chord_[sw.leg] = s.legs[sw.leg].swing.B;
    press_[sw.leg] = sw.press;
  }
  prog_.stages.push_back(std::move(s));
  t_ += duration;
  body_ = body_end;
}

Stage& ProgrammeBuilder::last_stage() {
  if (prog_.stages.empty()) throw std::logic_error("last_stage: no stage yet");
  return prog_.stages.back();
}

namespace {
/// Where a stage's leg plan starts: a swing's lift-off point plus its press, or the stance foothold.
Eigen::Vector3d plan_start(const LegPlan& lp) {
  return lp.mode == LegMode::Swing ? Eigen::Vector3d(lp.swing.A + lp.swing.press_A) : lp.foothold;
}

std::string point_text(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6f, %.6f, %.6f)", p.x(), p.y(), p.z());
  return buf;
}
}  // namespace

void ProgrammeBuilder::append(std::vector<Stage> stages) {
  for (Stage& s : stages) {
    if (std::fabs(s.t0 - t_) > 1e-9 || !(s.t1 > s.t0)) throw std::logic_error("stage " + s.name + ": not contiguous with the programme");
    for (int leg = 0; leg < kLegs; ++leg) {
      const LegPlan& lp = s.legs[leg];
      const Eigen::Vector3d from = plan_start(lp);
      if ((from - foot(leg)).norm() > 1e-9)
        throw std::logic_error("stage " + s.name + ": leg " + std::to_string(leg + 1) + " does not start at its foothold (" +
                               point_text(from) + " m, the foothold is " + point_text(foot(leg)) + " m)");
      if (lp.mode == LegMode::Swing) {
        chord_[leg] = lp.swing.B;
        press_[leg] = lp.swing.press_B;
      }
    }
    t_ = s.t1;
    body_ = s.body(s.t1);
    body_.v.setZero();
    body_.w.setZero();
    prog_.stages.push_back(std::move(s));
  }
}

double heading_yaw(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

BodyPath staged_law(std::function<BodyPose(double s)> law, double s0, double s1, double t0, double T) {
  auto pose = [=](double t) { return law(s0 + (s1 - s0) * blend(t, t0, T).lambda); };
  const BodyPath moving = differentiated_path(pose);
  return [moving, pose, t0, T](double t) {
    if (t <= t0 || t >= t0 + T) return pose(t);  // at rest outside the stage
    return moving(t);
  };
}

void ProgrammeBuilder::append_from_here(std::vector<Stage> stages, double max_gap_m) {
  std::array<bool, kLegs> moved{};
  for (Stage& s : stages)
    for (int leg = 0; leg < kLegs; ++leg) {
      if (moved[leg]) continue;
      LegPlan& lp = s.legs[leg];
      const Eigen::Vector3d from = plan_start(lp);
      if ((from - foot(leg)).norm() > max_gap_m)
        throw std::logic_error("stage " + s.name + ": leg " + std::to_string(leg + 1) + " starts " + point_text(from) +
                               " m, more than " + std::to_string(max_gap_m) + " m from its foothold " + point_text(foot(leg)) + " m");
      if (lp.mode == LegMode::Swing) {
        lp.swing.A = chord_[leg];
        lp.swing.press_A = press_[leg];
        moved[leg] = true;
      } else {
        lp.foothold = foot(leg);
        lp.press = press_[leg];
      }
    }
  append(std::move(stages));
}

std::vector<Stage> time_reversed(const std::vector<Stage>& stages, double t0) {
  std::vector<Stage> out;
  double t = t0;
  for (auto it = stages.rbegin(); it != stages.rend(); ++it) {
    Stage s = *it;
    const double b = it->t1, start = t;
    s.t0 = t;
    s.t1 = t + (b - it->t0);
    s.body = [path = it->body, b, start](double tt) {  // tt = start ↔ the original's end
      BodyPose p = path(b - (tt - start));
      p.v = -p.v;
      p.w = -p.w;
      return p;
    };
    for (LegPlan& lp : s.legs) {
      if (lp.mode == LegMode::Stance && lp.press_end) {  // the press runs backwards too
        const Eigen::Vector3d stand = lp.foothold - lp.press;
        std::swap(lp.press, *lp.press_end);
        const double p0 = lp.press_t0;
        lp.press_t0 = start + (b - lp.press_t1);
        lp.press_t1 = start + (b - p0);
        lp.foothold = stand + lp.press;
      }
      if (lp.mode != LegMode::Swing) continue;
      StepCycle& c = lp.swing;
      std::swap(c.A, c.B);
      std::swap(c.press_A, c.press_B);
      c.normal_A.setZero();  // set from the sensed support at run time
      c.search_m = 0;        // a search belongs to a landing, not to a lift-off
      c.search_dir.setZero();
      lp.foothold = c.A + c.press_A;
      lp.press = c.press_A;
    }
    out.push_back(std::move(s));
    t = out.back().t1;
  }
  return out;
}

std::vector<Stage> transformed(const std::vector<Stage>& stages, const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Quaterniond qR(R);
  std::vector<Stage> out = stages;
  for (Stage& s : out) {
    s.body = [path = s.body, T, R, qR](double t) {
      BodyPose p = path(t);
      p.p = T * p.p;
      p.q = (qR * p.q).normalized();
      p.v = R * p.v;
      p.w = R * p.w;
      return p;
    };
    for (LegPlan& lp : s.legs) {
      lp.foothold = T * lp.foothold;
      lp.press = R * lp.press;
      if (lp.press_end) lp.press_end = R * *lp.press_end;
      if (lp.mode != LegMode::Swing) continue;
      StepCycle& c = lp.swing;
      c.A = T * c.A;
      c.B = T * c.B;
      c.e_n = R * c.e_n;
      c.press_A = R * c.press_A;
      c.press_B = R * c.press_B;
      c.normal_A = R * c.normal_A;
      c.search_dir = R * c.search_dir;
    }
  }
  return out;
}

Programme ProgrammeBuilder::build() && { return std::move(prog_); }

GaitSchedule tripod_gait() { return {"tripod", {{0, 3, 4}, {1, 2, 5}}}; }
GaitSchedule gallop_gait() { return {"gallop", {{4, 5}, {2, 3}, {0, 1}}}; }
GaitSchedule modified_gallop_gait() { return {"modified_gallop", {{4, 5}, {2, 3}, {0, 1}, {2, 3}}}; }
GaitSchedule diagonal_gait() { return {"diagonal", {{0, 5}, {1, 4}}}; }

}  // namespace hexclimb
