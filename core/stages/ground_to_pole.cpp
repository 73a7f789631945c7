#include "core/stages/ground_to_pole.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/motion/blend.hpp"

namespace hexclimb {

namespace {
/// Staged body law: over [t0, t0 + T) the share goes from share0 to share1, λ-blended
/// (SPEC §4), so the body is at rest at every stage boundary.
BodyPath ground_to_pole_path(const PoleFrame& f, double share0, double share1, double t0, double T) {
  return staged_law([f](double share) { return ground_to_pole_pose(f, share); }, share0, share1, t0, T);
}
}  // namespace

GroundStance ground_stance(const PoleFrame& f, const GroundToPoleParams& p) {
  return gallop_ground_stance(f.robot, f.p.h0, p.x_star_transition, p.foot_span, p.ground_middle_ahead);
}

/// The front edge rises vertically at η = d, ζ_f = h0 + s, while the rear edge slides along
/// the ground, η_r = d + sqrt(a² − s²), ζ_r = h0, with s = a·share.
BodyPose ground_to_pole_pose(const PoleFrame& f, double share) {
  const double a = f.robot.p.a, s = a * std::clamp(share, 0.0, 1.0), c = std::sqrt(std::max(0.0, a * a - s * s));
  const Eigen::Vector3d F(f.D - f.p.d, 0, f.p.h0 + s), R(f.D - f.p.d - c, 0, f.p.h0);
  BodyPose b;
  b.p = (F + R) / 2;
  b.q = Eigen::Quaterniond(Eigen::AngleAxisd(-std::atan2(s, c), Eigen::Vector3d::UnitY()));
  return b;
}

void append_ground_to_pole(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw, const GroundToPoleParams& p,
                           const GallopClimbParams& g) {
  // Stages 1–4 under the body law of ground_to_pole_path, staged: the front edge's rise
  // s = a·share reaches a·rise_k at the end of stage k (λ-blended, at rest at each stage
  // boundary; defaults: 0.3a in stage 1, 0.6a by the end of stage 2, vertical by the end
  // of stage 3, still in stage 4), each stage lasting p.stage_time.
  //
  // Deviation from the paper's footholds (measured, see configs/scenarios/pole_climb.toml):
  // the paper puts the feet at r_i(t_k) = (±x_f, 0, h0 + h_k) with h_1 = a − 5x*,
  // h_3 = a/2 − 4x*, h_4 = −3x*, i.e. 5x*, 4x* and 3x* below the front, middle and
  // rear attachments of the final vertical pose.  With our proportions these cannot
  // all be met: at the end of stage 1 the front foot is then far above its hip unless
  // x* ≳ 0.05 (the knee-up branch then turns the knee inboard and the front thighs
  // cross), h_4 = −3x* puts the rear feet so far below their hips that the rear
  // thighs reach the ground, and a low front foothold leaves a short lever between
  // the front and the middle feet (the couple m·g·d must come out of it while the
  // rear pair swings: slip).  So here:
  //  * each pair lands relative to its own attachment at the end of its landing
  //    stage (pole.transition_front_dz / _middle_dz / _rear_dz) — the front feet at
  //    the end of stage 1, the middle feet at the end of stage 3, the rear feet (end
  //    of stage 4, body vertical) directly in the climbing stance;
  //  * while the body is still low its leg planes are nearly vertical, and a plane
  //    through a hip and the pole's lateral generatrix cuts the pole: the stage-1
  //    front footholds sit round towards the robot (pole.transition_polar_deg), the
  //    middle ones too (pole.transition_polar_middle_deg; their push away from the
  //    pole is the right one for the lower supports);
  //  * near-side front feet would push the robot away from the pole when the rear
  //    pair leaves the ground, so once the body is vertical, and while the rear feet
  //    still stand on the ground, the front pair steps onto its climbing footholds on
  //    the generatrices (a second stage named ground_to_pole.4: a pair swings only
  //    while four feet stand, and the front pair can neither move in stage 3, when
  //    the middle pair swings, nor in stage 4 proper, when the rear pair does);
  //  * pair transfers named `climb` (append_gallop_stance) then bring the middle pair
  //    into the climbing stance.
  const RobotModel& r = f.robot;
  const double xt = p.x_star_transition, dur = p.stage_time;
  const double zc0 = f.p.h0 + r.p.a / 2;  // the body centre once vertical on the pole
  double share = 0;
  auto rise_to = [&](double share1) {  // the body path of the next stage and its end pose
    const BodyPath path = ground_to_pole_path(f, share, share1, b.now(), dur);
    share = share1;
    return std::make_pair(path, ground_to_pole_pose(f, share1));
  };
  auto hip_z = [&](int leg, const BodyPose& at) { return (at.p + at.q * r.body_p_attach[leg]).z(); };
  const double pol = p.polar_deg * M_PI / 180;
  {
    const auto [path, end] = rise_to(p.rise_1);
    b.stage_path("ground_to_pole.1", dur, path, end,
                 {onto_pole_at(f, sw, 4, hip_z(4, end) + p.front_dz, pol, end),
                  onto_pole_at(f, sw, 5, hip_z(5, end) + p.front_dz, pol, end)});
  }
  {
    const auto [path, end] = rise_to(p.rise_2);
    std::vector<ProgrammeBuilder::Swing> rear;
    for (int leg : {0, 1})
      rear.push_back({leg, b.chord_end(leg) + Eigen::Vector3d(2 * xt, 0, 0), Eigen::Vector3d::UnitZ(), sw.step_height});
    b.stage_path("ground_to_pole.2", dur, path, end, rear);
  }
  const double pol3 = p.polar_middle_deg * M_PI / 180;
  {
    const auto [path, end] = rise_to(p.rise_3);
    b.stage_path("ground_to_pole.3", dur, path, end,
                 {onto_pole_at(f, sw, 2, hip_z(2, end) + p.middle_dz, pol3, end),
                  onto_pole_at(f, sw, 3, hip_z(3, end) + p.middle_dz, pol3, end)});
  }
  const BodyPose vertical = f.on_pole(zc0);
  if (p.front_replace) {
    // The front feet onto their climbing footholds while the rear feet still stand on the ground.
    const double z = gallop_foot_z(f, g, 4, zc0);
    b.stage("ground_to_pole.4", dur, b.body(), {onto_pole(f, sw, 4, z, b.body()), onto_pole(f, sw, 5, z, b.body())});
  }
  {
    const auto [path, end] = rise_to(1.0);
    std::vector<ProgrammeBuilder::Swing> rear;
    const double lift = p.rear_lift_deg * M_PI / 180;
    for (int leg : {0, 1}) {
      rear.push_back(onto_pole(f, sw, leg, hip_z(leg, vertical) + p.rear_dz, vertical));
      rear.back().e_n = std::cos(lift) * rear.back().e_n + std::sin(lift) * Eigen::Vector3d::UnitZ();
    }
    b.stage_path("ground_to_pole.4", dur, path, vertical, rear);
  }
}

std::vector<Stage> ground_to_pole_stages(const PoleFrame& f, const PoleSwingParams& sw, const GroundToPoleParams& p,
                                         const GallopClimbParams& g) {
  const GroundStance gs = ground_stance(f, p);
  ProgrammeBuilder b(gs.body, gs.feet);
  append_ground_to_climbing_stance(b, f, sw, p, g);
  return b.stages();
}

void append_ground_to_climbing_stance(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw,
                                      const GroundToPoleParams& p, const GallopClimbParams& g) {
  append_ground_to_pole(b, f, sw, p, g);
  append_gallop_stance(b, f, sw, g, f.p.h0 + f.robot.p.a / 2);
}

std::vector<Stage> descent_of(const std::vector<Stage>& transition, double t0) {
  std::vector<Stage> out = time_reversed(transition, t0);
  for (std::size_t k = 0; k < out.size(); ++k) out[k].name = "descent." + std::to_string(k + 1);
  return out;
}

}  // namespace hexclimb
