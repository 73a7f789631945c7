#pragma once
// The pieces of the manoeuvres' success rules (Model::goal) that several manoeuvres share:
// each returns "" when it holds, else the reason a run's detail reports.
#include <string>

#include "core/sim/model.hpp"
#include "core/stages/tripod_walk.hpp"

namespace hexclimb {

/// Lengths in messages, to the millimetre.
std::string fmt_mm(double x);

/// Every foot stands (normal force > stand_n); with `obstacle` non-empty, on that obstacle's
/// `surface` ("foot k is not on <where>" otherwise).
std::string six_feet_standing(const GoalView& g, double stand_n, const std::string& obstacle = "",
                              const std::string& where = "", SurfaceKind surface = SurfaceKind::Top);
/// The body's z axis within 10° of the vertical (the success rules' "horizontal").
std::string body_horizontal(const GoalView& g);
/// Every foot's contact within `tol_m` of its place in `stance`, in the body's heading frame.
std::string in_tripod_stance(const GoalView& g, const TripodStance& stance, double tol_m = 0.03);

}  // namespace hexclimb
