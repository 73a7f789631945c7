#pragma once
// Programmes designed for the obstacle they meet (`hexclimb design`).
//
// A manoeuvre that can be designed declares its design space (design_space.hpp): its free keys,
// each with a range (footholds, body path, presses' shares…), and what a design depends on (the
// obstacle's dimensions, the robot's, the scenario's other programme keys).  `design` searches the
// free keys for one geometry and writes a design: a small overlay of `key = value` plus its figures.
//
// A candidate is judged by the dry run and the statics (SPEC §9), without dynamics:
//  - clean: no unreachable sample, no joint past a stop, link clearance >= 10 mm, standing feet
//    within 1 mm of their surface, no programmed joint jumping 20 deg or more between samples;
//  - among clean candidates, the least static bound wins: the largest μ* over the programme's
//    stances with every drive's U_max scaled by the torque share the presses are designed at.
// An unclean candidate costs more than any clean one, by how far it misses (so that the search
// walks towards the clean region).  A space may carry the judgement on into the dynamics
// (DesignSpace::dynamics_margin): candidates along the search's path run noise-free a little
// above their bound, and the least noise-free threshold wins (Design::dynamics says what they
// found).  A geometry with no clean candidate is an outcome (status "none"), with the constraints
// that bound it over everything the search tried.
//
// Deterministic for a seed whatever the thread count: candidates are drawn in a fixed order from
// the seed and the selections, evaluated in parallel, and selected by (cost, index).  A journal
// of evaluations beside the design file lets an interrupted design resume where it stopped.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "experiments/design/design_space.hpp"

namespace hexclimb {

/// How one candidate programme fares in the dry run and the statics.
struct DesignFigures {
  bool clean = false;
  double cost = 0;               ///< what the search minimises (clean: mu_star; else > kUncleanCost)
  double mu_star = NAN;          ///< the static bound at the torque share (+inf: no friction is enough)
  int samples = 0;
  int unreachable = 0;           ///< samples with a target out of reach
  int past_stop = 0;             ///< samples with a joint past a stop
  double min_clearance_m = NAN;  ///< smallest link clearance over the programme
  double max_jump_deg = 0;       ///< largest programmed joint step between samples
  double max_support_gap_m = 0;  ///< largest gap between a standing foot and its surface
  std::string worst;             ///< the constraint it misses most, with stage (or the μ* stage when clean)
};
constexpr double kUncleanCost = 100;

struct Design {
  std::string digest;      ///< design_digest of its inputs
  std::string manoeuvre, version;
  std::string status;      ///< "clean" (a design) or "none" (no clean candidate found)
  std::string binding;     ///< status none: what bounds it over the whole search (else empty)
  std::string dynamics;    ///< the judgement in the dynamics (DesignSpace::dynamics_margin), else empty
  std::vector<std::pair<std::string, double>> keys;          ///< the designed free keys, in the space's order
  std::vector<std::pair<std::string, std::string>> geometry;  ///< the geometry keys' values (as text), shown
  DesignFigures figures;   ///< of the chosen candidate
  double torque_share = 1;
  std::uint64_t seed = 1;
  int budget = 0, evaluations = 0;
  double wall_s = 0;       ///< not part of what a design is (equal designs differ here)

  /// The overlay a run applies before its own overrides: the designed keys, design.digest, and
  /// for status none design.unbuildable (the run is `unreachable` at stage `design`).
  std::vector<std::string> overlay() const;
  /// The design file: [design] (digest, status, figures), [geometry], [set] (the overlay's keys).
  std::string toml() const;
  /// The design's identity for comparisons (merge, verify): everything but wall_s.
  std::string canonical() const;
};

/// @throws InputError naming `source` and the key.
Design parse_design(const std::string& toml_text, const std::string& source);

struct DesignOptions {
  int budget = 240;            ///< candidate evaluations
  std::uint64_t seed = 1;
  double torque_share = 0;     ///< (0, 1]; 0: the scenario's control.stance_press_share
  int threads = 0;             ///< 0: OpenMP's default
  double sample_s = 0.02;      ///< dry-run and statics sampling [s]
  bool progress = false;       ///< a line per generation on stderr, with an ETA
  std::string journal;         ///< non-empty: evaluations are appended here, and reused on resume
  const std::atomic<bool>* stop = nullptr;  ///< set: stop after the current generation (Design::status "interrupted")
};

/// The digest a design is keyed by: the manoeuvre, its design-code version, the torque share, the
/// free keys and their searched ranges, and every key the design depends on (design_space.hpp) as
/// resolved for these overrides.
/// Free keys the overrides give are pinned: they enter the digest and are not searched.
/// @throws InputError (bad scenario or override; a manoeuvre with no design space)
std::string design_digest(const std::string& scenario, const std::vector<std::string>& overrides, double torque_share = 0);

/// Searches the free keys for the geometry of `scenario` + `overrides`.  The result's status is
/// "clean", "none", or "interrupted" (options.stop; not a design: never store it).
Design design_programme(const std::string& scenario, const std::vector<std::string>& overrides,
                        const DesignOptions& options);

/// Evaluates one candidate (the scenario, the overrides, the design space's own evaluation
/// overrides); exposed for tests and for `design --evaluate`.
DesignFigures evaluate_candidate(const std::string& scenario, const std::vector<std::string>& overrides,
                                 double torque_share, double sample_s);

// --- where designs live --------------------------------------------------------------------
/// The shipped designs: configs/designs/ beside the scenario's folder (scenario/../../designs is
/// not assumed: the folder `designs` next to the scenario's parent folder).
std::string shipped_design_dir(const std::string& scenario);
/// The cache outside sweeps: $HEXCLIMB_DESIGN_CACHE, else results/designs (relative to the
/// working directory).
std::string design_cache_dir();
/// The stored design of this digest: the shipped folder first, then the cache.  nullopt: none.
/// `path_out` (optional): the file it came from.
std::optional<Design> find_design(const std::string& scenario, const std::string& digest, std::string* path_out = nullptr);
/// Writes the design to the cache (DIGEST.toml); returns the path.
std::string store_design(const Design& d);

/// The overrides a run applies when it uses the stored design of its geometry: the design's
/// overlay, then `overrides` (so that the user's keys win).  `design_first`: design (and store)
/// when none is stored; else nullopt when none is.
std::optional<std::vector<std::string>> designed_overrides(const std::string& scenario,
                                                           const std::vector<std::string>& overrides,
                                                           bool design_first, const DesignOptions& options,
                                                           std::string* note = nullptr);

}  // namespace hexclimb
