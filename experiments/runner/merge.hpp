#pragma once
// `hexclimb merge OUT SHARD...`: shard databases of one sweep into one.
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
/// PRAGMA integrity_check.  @throws InputError naming the file and what differs.
MergeOutcome merge_databases(const std::string& out_path, const std::vector<std::string>& inputs);

}  // namespace hexclimb::runner
