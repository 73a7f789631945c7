#pragma once
// `hexclimb verify` and `hexclimb replay`: re-simulating stored runs from what the
// database holds (sweep text → planned run; scenario relative to the sweep's base dir).
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "experiments/runner/code_version.hpp"
#include "experiments/runner/plan.hpp"
#include "experiments/runner/record.hpp"
#include "experiments/runner/store.hpp"

namespace hexclimb::runner {

struct Mismatch {
  std::string key, what, stored, recomputed;
};

/// A stored run turned back into what re-simulates it.
struct Reconstructed {
  StoredRun stored;
  SweepRow sweep;
  PlannedRun run;
  std::string scenario_path;
};
/// @param base_dir_override directory the sweep's scenario path is relative to ("" = stored base dir,
///        then the sweep path as given, relative to the current directory)
Reconstructed reconstruct(Db& db, const std::string& key, const std::string& base_dir_override);

/// Differences between a stored run and a recomputed record, column by column
/// (all but key, sweep and execution columns), torque peaks, events, stage metrics,
/// digest, and the record's schema violations.  A run stored under an older schema
/// version is compared on the columns both layouts have (and its digest).
std::vector<Mismatch> compare(const StoredRun& stored, const RunRecord& recomputed);

struct VerifyOutcome {
  std::size_t checked = 0;
  std::vector<Mismatch> mismatches;
  std::vector<std::string> notes;
};
/// Re-simulates `keys` on `threads` threads and compares.
VerifyOutcome verify_runs(Db& db, const Engine& engine, const CodeVersion& code, const std::vector<std::string>& keys,
                          int threads, const std::string& base_dir_override);

/// The scenario file of a stored sweep (relative to `base_dir_override`, else to the stored base
/// directory, else to the sweep path as given).  @throws InputError if none exists
std::string scenario_of_sweep(Db& db, const SweepRow& sweep, const std::string& base_dir_override);

/// `verify --redesign`: a stored design re-derived from its inputs (the scenario of its sweep, the
/// overrides it was made from, its budget, seed and torque share) and compared by canonical().
struct Redesigned {
  std::string digest;
  bool same = false;
  std::string stored, recomputed;  ///< canonical() of each
  std::string note;                ///< why it could not be re-derived ("" when it was)
  double wall_s = 0;               ///< of the re-derivation
  int evaluations = 0;
};
/// Every stored design, re-derived in digest order (each search on `threads` threads); a line per
/// design on `progress`.  @throws InputError (a scenario not found, a bad stored design)
std::vector<Redesigned> redesign_stored(Db& db, const std::string& base_dir_override, int threads, std::ostream& progress);

/// `n` keys chosen deterministically from `keys` by hash order under `seed` (all if n >= size).
std::vector<std::string> sample_keys(const std::vector<std::string>& keys, std::size_t n, std::uint64_t seed);

}  // namespace hexclimb::runner
