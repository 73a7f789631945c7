#pragma once
// `hexclimb merge OUT SHARD...`: shard databases of one sweep into one.
#include <iostream>
#include <string>
#include <vector>

namespace hexclimb::runner {

struct MergeOutcome {
  std::size_t inputs = 0;
  std::size_t runs_added = 0;        ///< new keys (or stored as aborted in OUT and done in a shard)
  std::size_t duplicates = 0;        ///< keys already present
  std::size_t digest_conflicts = 0;  ///< duplicates whose digests differ (should never happen)
};

/// Merges `inputs` into `out_path` (created if missing).  Every input (and OUT, if
/// it holds a sweep) must hold the same sweep: same name, sweep file text and code
/// version.  Runs are de-duplicated by key; each input and the output pass
/// PRAGMA integrity_check; a damaged input (truncated, corrupted) is refused, naming the
/// file and what is wrong, before anything is written.  The output is written under its
/// writer lock (writer_lock.hpp): a merge into a database a sweep or merge is writing is
/// refused; `notes` gets the note of a stale lock taken over.  Each input is merged in one
/// transaction: a merge killed part-way leaves the output holding whole shards, and the
/// same merge run again completes it.  @throws InputError naming the file and what differs.
MergeOutcome merge_databases(const std::string& out_path, const std::vector<std::string>& inputs,
                             std::ostream& notes = std::cerr);

}  // namespace hexclimb::runner
