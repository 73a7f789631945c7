#pragma once
// The search behind `hexclimb margin`: the smallest perturbation size at which a
// successful run fails, by bracketing and bisection, with a check that failure is
// monotone in the size.  Pure logic over an evaluation callback (tests plug fakes;
// experiments/margin/margin.cpp plugs stored, ordinary runs).
//
// Sizes grow with the perturbation: s0 is the unperturbed run (a success), larger
// sizes perturb more.  A perturbation with several directions (the push) has a margin
// that is the minimum over the directions.
#include <functional>
#include <string>
#include <vector>

namespace hexclimb::margin {

/// One evaluation: the run at `size` (and `direction`).
struct Evaluation {
  double size = 0;
  int direction = 0;
  bool success = false;
  std::string key;           ///< run key of the stored run
  std::string failure_mode;  ///< "" on success
  std::string failure_stage;
};
using Evaluate = std::function<Evaluation(double size, int direction)>;

struct SearchSpec {
  double s0 = 0;                 ///< the unperturbed size (the parent run, a success)
  std::vector<double> probes;    ///< ascending sizes > s0 tried until one fails (the last is the largest allowed)
  double tol = 0.01;             ///< stop when the bracket's half-width is at most this
  int directions = 1;            ///< the margin is the minimum over directions 0 … directions−1
  int budget = 60;               ///< evaluations at most
  int checks = 3;                ///< interior points of the final bracket evaluated to check monotonicity
  std::string parent_key;        ///< the run at s0
};

struct SearchResult {
  /// "margin": the threshold lies in (ok_size, fail_size]; "no_failure": every probe up to the
  /// largest allowed size succeeded; "non_monotone": success and failure alternate along the
  /// sizes of the worst direction (see `seen`); "budget": the budget ran out first (bracket so far).
  std::string status;
  double ok_size = 0, fail_size = 0;  ///< the bracket (fail_size: NaN without a failure)
  Evaluation ok, fail;                ///< the bracketing runs (ok.key = parent at s0)
  int direction = 0;                  ///< the worst direction (that of `fail`)
  int evaluations = 0;                ///< runs evaluated (stored ones included)
  std::vector<Evaluation> seen;       ///< every evaluation, in order
};

/// @pre spec.probes ascending, all > spec.s0; tol > 0; directions >= 1
SearchResult find_margin(const SearchSpec& spec, const Evaluate& evaluate);

}  // namespace hexclimb::margin
