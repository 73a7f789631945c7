#pragma once
// The writer lock of a result database: a sidecar file DB.writer saying who writes
// the database (pid, host, command, start time, heartbeat).  One writer at a time
// (`hexclimb sweep`, `hexclimb merge` into it); readers never take it.
//
// - Acquired atomically (the record is written under a temporary name, then hard-linked
//   to DB.writer, which fails if the file exists), before the database is opened.
// - A second writer is refused (InputError: exit 2) with a message naming the holder.
// - A lock is stale, and taken over with a note, when its pid is gone on this host, or
//   when it has had no heartbeat for kStaleAfterS seconds (any host: a killed job on a
//   cluster node, a laptop asleep).  The holder rewrites its heartbeat every
//   kHeartbeatS seconds from a thread of its own.
// - A holder whose lock was taken over (it was suspended longer than kStaleAfterS)
//   notices it at its next commit (check() reads the lock file) or heartbeat, and stops
//   before committing anything more.  Every commit is a whole run, so nothing is lost either way.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <ostream>
#include <string>
#include <thread>

namespace hexclimb::runner {

inline constexpr double kHeartbeatS = 5;    ///< period of the heartbeat
inline constexpr double kStaleAfterS = 60;  ///< a lock without heartbeat for this long is stale

/// What a lock file says.
struct LockInfo {
  long pid = 0;
  std::string host, command, started_at, heartbeat_at, token;
  double heartbeat_unix = 0;  ///< seconds since the epoch (heartbeat_at)
};

/// The lock file of a database: DB + ".writer".
std::string lock_path_of(const std::string& db_path);
/// The current lock of a database, if any (nullopt: none, or unreadable).
std::optional<LockInfo> read_lock(const std::string& db_path);
/// Why a lock is stale ("" = it is not): pid gone on this host, or no heartbeat for kStaleAfterS.
std::string stale_reason(const LockInfo& l, double now_unix);

class WriterLock {
 public:
  /// Takes the lock of `db_path` for `command` ("hexclimb sweep …").  A stale lock is taken
  /// over, with a note on `notes`.  @throws InputError if another writer holds it.
  WriterLock(const std::string& db_path, const std::string& command, std::ostream& notes);
  ~WriterLock();  ///< releases the lock (if still ours)
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

  /// True once the lock file no longer names this writer (taken over while suspended).
  bool lost() const { return lost_.load(); }
  /// Reads the lock file: @throws InputError, if it no longer names this writer, saying
  /// what happened and that the committed runs are kept.  Called before every commit.
  void check();
  const std::string& path() const { return path_; }

 private:
  void heartbeat_loop();
  bool write_record(bool create);  ///< create: link (fails if a lock exists); else replace ours

  std::string db_path_, path_, command_;
  LockInfo self_;
  std::atomic<bool> lost_{false};
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::thread beat_;
};

}  // namespace hexclimb::runner
