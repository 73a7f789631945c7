#pragma once
// Is a failed run's failure caused by friction?  `slip` and `fall` are.  So is a `collision` of
// the body with its support that comes while standing feet slide at the friction cone (the event's
// detail lists them: "touches pole (feet 3, 4, 5, 6 sliding)"): with the designed stance presses
// (control.stance_press = "statics") the feet on a pole slide together rather than one after the
// other, and the body, 2 cm off the pole, meets it before any one foot has slid the 2 cm `slip`
// needs (measured on pole_ledge at k_f 0.527: four feet at |F_t|/|F_n| = 0.53 sliding at up to
// 0.32 m/s, the body on the pole 8 mm of travel later).
#include <string>

#include "experiments/run.hpp"

namespace hexclimb::test {

/// Empty if the run failed for friction; otherwise what it did instead.
inline std::string friction_failure_why_not(const RunJson& r) {
  if (r["success"].get<bool>()) return "succeeded";
  const std::string mode = r["failure_mode"].get<std::string>(), stage = r["failure_stage"].get<std::string>();
  if (mode == "slip" || mode == "fall") return "";
  if (mode != "collision") return mode + " in " + stage;
  const RunJson& last = r["events"].back();
  const std::string detail = last["detail"].get<std::string>();
  if (last["kind"] == "collision" && last["link"] == "body" && detail.find(" sliding)") != std::string::npos &&
      r["slip"]["peak_utilization"].get<double>() >= 0.999)
    return "";
  return "collision in " + stage + ": " + last.dump();
}

}  // namespace hexclimb::test
