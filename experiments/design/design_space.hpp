#pragma once
// The design space of each manoeuvre that can be designed (`hexclimb design`, design.hpp): the
// free keys the search moves, each within a range, and the keys a design depends on.  Drives,
// gains, friction and perturbations never enter a design: presses are designed from the statics
// at run time, as before.
#include <string>
#include <vector>

#include "core/sim/params.hpp"

namespace hexclimb {

struct DesignKey {
  std::string key;
  double lo = 0, hi = 0;  ///< the searched range, inside the key's declared range
};

struct DesignSpace {
  std::string manoeuvre;
  /// The design-code version: bump it when the search, the judgement or the programme code of
  /// the designed part changes (a stored design of an older version is not found).
  std::string version;
  std::string part;                     ///< what the design shapes, in words
  std::vector<DesignKey> free;          ///< searched, in this order
  std::vector<std::string> geometry;    ///< the geometry keys shown with a design (obstacle, robot)
  /// A design depends on every resolved key under these prefixes (the obstacle, the robot, the
  /// manoeuvre's programme keys) except the free keys and `ignore` (keys of parts not designed).
  std::vector<std::string> depends_prefixes;
  std::vector<std::string> ignore;      ///< exact keys, or prefixes ending in '.' or '_'
  /// Overrides a candidate is evaluated with (after the run's): only the designed part.
  std::vector<std::string> eval_overrides;
  /// Empty: the design applies to this parameter set; else why not (e.g. a start past the part).
  std::string (*not_applicable)(const ParamSet&) = nullptr;
  /// Where the search starts on a key (NaN: its resolved value), e.g. a key whose 0 means
  /// "derived from another" starts at the value it derives.  May be null.
  double (*start_value)(const ParamSet&, const std::string& key) = nullptr;
  /// > 0: the judgement goes on into the dynamics.  Up to `dynamics_candidates` clean candidates
  /// along the search's path (the best, the start, evenly between) are run noise-free (seed 0) at
  /// k_f = μ* + 0.05, 0.1, ... up to μ* + this; a candidate's threshold is the least k_f tried that
  /// succeeds, and the design is the candidate of least threshold (ties: most successes, least μ*;
  /// the least μ* when none succeeds, said so in the design's `dynamics`).  The runs take the
  /// scenario file's drives, gains and integrator: a run's own overrides of those do not enter the
  /// design, as they do not enter its digest.
  double dynamics_margin = 0;
  int dynamics_candidates = 0;
};

/// Every manoeuvre's design space, in a fixed order.
const std::vector<const DesignSpace*>& design_spaces();
/// The design space of a manoeuvre, or nullptr when it has none.
const DesignSpace* design_space(const std::string& manoeuvre);

/// design.digest and design.unbuildable: declared for every manoeuvre with a design space.
void declare_design_keys(ParamSet& p);

/// Whether `key` is in `space`'s dependencies (depends_prefixes, not free, not ignored).
bool design_depends_on(const DesignSpace& space, const std::string& key);

}  // namespace hexclimb
