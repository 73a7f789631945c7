#include "core/stages/beam_crossing.hpp"

#include <cmath>

#include "core/stages/track_change.hpp"

namespace hexclimb {

int crossing_cycles(const BeamCrossingParams& p, double distance) {
  return std::max(1, int(std::ceil(distance / (4 * p.step) - 1e-9)));
}

BodyPose append_beam_crossing(ProgrammeBuilder& b, const RobotModel& r, const BeamCrossingParams& p, int cycles,
                              const std::string& prefix) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const BodyPose start = b.body();
  const double yaw = heading_yaw(start.q);
  const Eigen::Vector3d heading(std::cos(yaw), std::sin(yaw), 0);
  const double advance = 4 * p.step;
  // The middle legs held straight sideways with the body.
  auto pole = [&](double margin) {
    std::vector<ProgrammeBuilder::Swing> sw;
    for (int leg : {2, 3}) {
      ProgrammeBuilder::Swing s{leg, straight_leg_target(r, leg, margin), up, 0.0};
      s.straighten = true;
      s.carried = true;
      sw.push_back(s);
    }
    return sw;
  };
  auto mark = [&](BalanceMode mode) {
    Stage& st = b.last_stage();
    st.balance = mode;
    st.non_supporting[2] = st.non_supporting[3] = true;
  };
  auto pair_step = [&](const std::string& name, const std::vector<int>& pair) {
    std::vector<ProgrammeBuilder::Swing> sw = pole(p.straighten_margin_m);
    for (int leg : pair) sw.push_back({leg, b.chord_end(leg) + advance * heading, up, p.step_height});
    b.stage(name, p.stage_time, b.body(), sw);
    mark(BalanceMode::TwoFeet);
  };
  if (p.rest_time > 0) {  // four feet: the straightening settles before the first two-foot phase
    b.stage(prefix + "0", p.rest_time, b.body(), pole(p.straighten_margin_m));
    mark(BalanceMode::Return);
  }
  const GaitSchedule diagonal = diagonal_gait();  // (1,6), (2,5)
  for (int k = 1; k <= cycles; ++k) {
    const std::string c = prefix + std::to_string(k) + ".";
    pair_step(c + "a", diagonal.groups[0]);
    BodyPose to = b.body();
    to.p += advance * heading;
    b.stage(c + "body", p.body_time, to, pole(p.straighten_margin_m));
    mark(BalanceMode::Return);
    pair_step(c + "b", diagonal.groups[1]);
  }
  // The last targets at the straight leg's tip (the same straight pose): the change back
  // starts from there (track_change.hpp, stage 7).
  b.stage(prefix + "end", p.end_time, b.body(), pole(0.0));
  mark(BalanceMode::Return);
  return b.body();
}

}  // namespace hexclimb
