#pragma once
// How slip and standing are judged (SPEC §7), per foot:
//  - a foot *stands* while its normal force exceeds outcome.stand_force_n;
//  - a *contact interval* starts the first time the foot's normal force exceeds
//    outcome.stand_force_n and ends when the contact is released (δ ≤ 0 or
//    F'·n ≤ 0: the anchor is forgotten), not when the force dips below the
//    threshold — so a chattering foot keeps one interval;
//  - the slide within an interval counts whatever the programme calls the phase
//    (stance, or a swing's release and press) and whatever the force is meanwhile;
//    more than outcome.slip_m of it is `slip`.
#include "core/physics/contact.hpp"

namespace hexclimb {

inline bool stands(const FootContact& c, double stand_force_n) { return c.active && c.normal_n > stand_force_n; }

struct ContactInterval {
  bool open = false;
  double slide_m = 0;        ///< anchor path length since the interval opened [m]
  bool was_sliding = false;  ///< the foot slid at the previous step of the interval

  /// Advances by one step with the foot's contact after that step.
  void update(const FootContact& c, double stand_force_n) {
    if (!c.active) {  // released: the interval ends
      *this = ContactInterval{};
      return;
    }
    if (!open && c.normal_n > stand_force_n) open = true;
    if (open) slide_m += c.slip_step_m;
  }
};

}  // namespace hexclimb
