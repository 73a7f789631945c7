// The writer lock of a result database (experiments/runner/writer_lock.hpp): one writer
// at a time, the holder named in the refusal, stale locks taken over with a note.
// End to end (a second hexclimb sweep, a killed writer): tests/faults.test.sh.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include "core/sim/params.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/runner/writer_lock.hpp"
#include "runner_helpers.hpp"

namespace hexclimb::runner {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void forge(const std::string& db, long pid, const std::string& host, double age_s) {
  std::ofstream(lock_path_of(db)) << "pid=" << pid << "\nhost=" << host << "\nstarted_at=2026-01-01T00:00:00.000Z\n"
                                  << "heartbeat_at=-\nheartbeat_unix=" << std::fixed << now_s() - age_s
                                  << "\ntoken=forged\ncommand=hexclimb sweep x.toml --db " << db << "\n";
}

TEST(WriterLock, ASecondWriterIsRefusedNamingTheFirstAndTheLockIsReleased) {
  test::TempDir dir;
  const std::string db = (dir.path / "r.sqlite").string();
  std::ostringstream notes;
  {
    WriterLock first(db, "hexclimb sweep a.toml --db " + db, notes);
    const auto held = read_lock(db);
    ASSERT_TRUE(held);
    EXPECT_EQ(held->pid, long(::getpid()));
    EXPECT_EQ(held->host, host_name());
    try {
      WriterLock second(db, "hexclimb merge " + db, notes);
      FAIL() << "a second writer was let in";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("another hexclimb sweep is writing this database: pid " + std::to_string(::getpid()) + " on host " +
                       host_name() + ", since " + held->started_at),
                std::string::npos) << m;
    }
    EXPECT_FALSE(first.lost());
  }
  EXPECT_FALSE(std::filesystem::exists(lock_path_of(db)));
  EXPECT_TRUE(notes.str().empty()) << notes.str();
}

TEST(WriterLock, ALockWithoutHeartbeatIsStaleAndTakenOverWithANote) {
  test::TempDir dir;
  const std::string db = (dir.path / "r.sqlite").string();
  forge(db, 4242, "node-elsewhere", 10);
  std::ostringstream notes;
  EXPECT_THROW(WriterLock(db, "hexclimb sweep", notes), InputError);  // beating 10 s ago: live
  forge(db, 4242, "node-elsewhere", kStaleAfterS + 30);
  {
    WriterLock taken(db, "hexclimb sweep", notes);
    EXPECT_EQ(read_lock(db)->pid, long(::getpid()));
  }
  EXPECT_NE(notes.str().find("taking over the stale writer lock of a hexclimb sweep, pid 4242 on host node-elsewhere"),
            std::string::npos) << notes.str();
  EXPECT_NE(notes.str().find("no heartbeat for 9"), std::string::npos) << notes.str();
}

TEST(WriterLock, ALockOfAPidGoneOnThisHostIsStaleWhateverItsHeartbeat) {
  test::TempDir dir;
  const std::string db = (dir.path / "r.sqlite").string();
  // A pid that is gone: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  forge(db, long(child), host_name(), 0);
  EXPECT_NE(stale_reason(*read_lock(db), now_s()).find("is gone on this host"), std::string::npos);
  std::ostringstream notes;
  WriterLock taken(db, "hexclimb sweep", notes);
  EXPECT_NE(notes.str().find("pid " + std::to_string(child) + " is gone on this host"), std::string::npos) << notes.str();
}

}  // namespace
}  // namespace hexclimb::runner
