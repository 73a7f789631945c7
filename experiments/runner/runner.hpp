#pragma once
// `hexclimb sweep`: plan, resume bookkeeping, the OpenMP run loop and the single
// writer thread that commits results in batched transactions.
#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>

#include "experiments/runner/code_version.hpp"
#include "experiments/runner/plan.hpp"

namespace hexclimb::runner {

struct SweepOptions {
  std::string sweep_path;
  std::string db_path;
  int threads = 1;
  Shard shard;
  std::optional<std::uint64_t> max_runs;
  double wall_limit_s = 600;     ///< per-run wall-clock guard, 0 = none
  bool force_new = false;        ///< start a new sweep even if the stored one differs
  bool retry_errors = false;     ///< re-run runs stored with status 'error'
  bool progress_tty = false;     ///< rewrite one progress line (stderr is a terminal)
  double progress_interval_s = 10;  ///< period of plain progress lines otherwise
  std::size_t batch_rows = 64;   ///< commit at least every this many results ...
  double batch_interval_s = 1.0; ///< ... or this often
  std::string command_line;      ///< recorded in `executions`
  bool design_progress = false;  ///< design = true: the search's own progress lines (with an ETA) on stderr
};

struct SweepOutcome {
  std::int64_t sweep_id = 0;
  std::uint64_t planned = 0;    ///< runs selected by --max-runs / --shard
  std::uint64_t skipped = 0;    ///< already stored (resume)
  std::uint64_t executed = 0;   ///< run and committed in this invocation
  std::uint64_t successes = 0, errors = 0, aborted = 0;  ///< over all planned runs stored so far
  std::map<std::string, std::uint64_t> failures_by_mode;
  bool interrupted = false;
  std::int64_t execution = 0;   ///< its `executions` row while it runs (0 once closed)
  double wall_s = 0;            ///< of the run loop
  double db_write_s = 0;        ///< wall time of the writer thread inside write transactions
  /// CPU time of the writer thread inside write transactions.  With as many workers as
  /// cores, db_write_s also counts the time the writer waits for a core (the workers
  /// keep running then), so it overstates what the writes take from the runs.
  double db_write_cpu_s = 0;
};

/// Runs (or resumes) a sweep into a database.  `stop` becomes non-zero on
/// Ctrl-C / SIGTERM: no further runs are handed out, finished ones are committed.
/// @throws InputError on a bad sweep file or a refused resume (before any run starts).
SweepOutcome run_sweep(const SweepOptions& opts, const Engine& engine, const CodeVersion& code,
                       const std::atomic<int>& stop, std::ostream& progress);

}  // namespace hexclimb::runner
