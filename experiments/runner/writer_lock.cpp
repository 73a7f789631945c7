#include "experiments/runner/writer_lock.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/sim/params.hpp"
#include "experiments/runner/store.hpp"

namespace hexclimb::runner {

namespace {

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f s", std::max(0.0, s));
  return buf;
}

std::string record_text(const LockInfo& l) {
  char beat[32];
  std::snprintf(beat, sizeof beat, "%.3f", l.heartbeat_unix);
  std::string cmd = l.command;
  for (char& c : cmd)
    if (c == '\n') c = ' ';
  return "pid=" + std::to_string(l.pid) + "\nhost=" + l.host + "\nstarted_at=" + l.started_at +
         "\nheartbeat_at=" + l.heartbeat_at + "\nheartbeat_unix=" + beat + "\ntoken=" + l.token + "\ncommand=" + cmd +
         "\n";
}

std::optional<LockInfo> parse_record(const std::string& text) {
  LockInfo l;
  std::istringstream in(text);
  std::string line;
  bool have_pid = false, have_beat = false;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    try {
      if (k == "pid") { l.pid = std::stol(v); have_pid = true; }
      else if (k == "host") l.host = v;
      else if (k == "started_at") l.started_at = v;
      else if (k == "heartbeat_at") l.heartbeat_at = v;
      else if (k == "heartbeat_unix") { l.heartbeat_unix = std::stod(v); have_beat = true; }
      else if (k == "token") l.token = v;
      else if (k == "command") l.command = v;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  if (!have_pid || !have_beat || l.token.empty()) return std::nullopt;
  return l;
}

std::optional<std::string> read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::nullopt;
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Seconds since the file was last modified (nullopt: no such file).
std::optional<double> age_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return unix_now() - (double(st.st_mtim.tv_sec) + 1e-9 * double(st.st_mtim.tv_nsec));
}

bool write_all(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return false;
  std::size_t at = 0;
  while (at < text.size()) {
    const ssize_t n = ::write(fd, text.data() + at, text.size() - at);
    if (n <= 0) {
      ::close(fd);
      ::unlink(path.c_str());
      return false;
    }
    at += std::size_t(n);
  }
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) ::unlink(path.c_str());
  return ok;
}

/// "hexclimb sweep" / "hexclimb merge": the first two words of the holder's command.
std::string kind_of(const LockInfo& l) {
  std::istringstream in(l.command);
  std::string a, b;
  in >> a >> b;
  return a.empty() ? std::string("hexclimb writer") : b.empty() ? a : a + " " + b;
}

std::string holder_text(const LockInfo& l, double now) {
  return "pid " + std::to_string(l.pid) + " on host " + l.host + ", since " + l.started_at + " (last heartbeat " +
         seconds_text(now - l.heartbeat_unix) + " ago): `" + l.command + "`";
}

}  // namespace

std::string lock_path_of(const std::string& db_path) { return db_path + ".writer"; }

std::optional<LockInfo> read_lock(const std::string& db_path) {
  auto text = read_text(lock_path_of(db_path));
  if (!text) return std::nullopt;
  return parse_record(*text);
}

std::string stale_reason(const LockInfo& l, double now_unix) {
  if (l.host == host_name() && l.pid > 0 && ::kill(pid_t(l.pid), 0) != 0 && errno == ESRCH)
    return "pid " + std::to_string(l.pid) + " is gone on this host (" + l.host + ")";
  const double age = now_unix - l.heartbeat_unix;
  if (age > kStaleAfterS)
    return "no heartbeat for " + seconds_text(age) + " (a writer rewrites it every " + seconds_text(kHeartbeatS) +
           "; its lock is stale after " + seconds_text(kStaleAfterS) + ")";
  return "";
}

WriterLock::WriterLock(const std::string& db_path, const std::string& command, std::ostream& notes)
    : db_path_(db_path), path_(lock_path_of(db_path)), command_(command) {
  self_.pid = long(::getpid());
  self_.host = host_name();
  self_.command = command;
  self_.started_at = utc_now();
  self_.heartbeat_at = self_.started_at;
  self_.heartbeat_unix = unix_now();
  self_.token = self_.host + ":" + std::to_string(self_.pid) + ":" +
                std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());

  for (int attempt = 0;; ++attempt) {
    if (write_record(true)) break;
    if (attempt >= 20)
      throw InputError(db_path_ + ": cannot take the writer lock " + path_ + " (" + std::strerror(errno) + ")");
    const double now = unix_now();
    const auto text = read_text(path_);
    if (!text) continue;  // released meanwhile: try again
    const auto held = parse_record(*text);
    std::string reason;
    if (held) {
      reason = stale_reason(*held, now);
      if (reason.empty())
        throw InputError(db_path_ + ": another " + kind_of(*held) + " is writing this database: " + holder_text(*held, now) +
                         ".\n  One writer at a time: wait for it to finish, or stop it (readers such as hexclimb query "
                         "and report may read meanwhile).\n  Its lock " + path_ + " is taken over once pid " +
                         std::to_string(held->pid) + " is gone from " + held->host + ", or after " +
                         seconds_text(kStaleAfterS) + " without heartbeat.");
    } else {
      const double age = age_of(path_).value_or(0);
      if (age <= kStaleAfterS)
        throw InputError(db_path_ + ": its writer lock " + path_ + " is unreadable and was modified " +
                         seconds_text(age) + " ago: another writer may be starting; try again in a minute");
      reason = "the lock file is unreadable and " + seconds_text(age) + " old";
    }
    // Stale: move it aside, and take it over only if what was moved is what was judged.
    const std::string aside = path_ + ".stale-" + self_.host + "-" + std::to_string(self_.pid);
    if (::rename(path_.c_str(), aside.c_str()) != 0) continue;
    const auto moved = read_text(aside);
    if (moved != text) {  // another writer took it over in between: put its lock back
      if (::link(aside.c_str(), path_.c_str()) != 0 && errno != EEXIST) {}
      ::unlink(aside.c_str());
      continue;
    }
    ::unlink(aside.c_str());
    notes << "hexclimb: note: " << db_path_ << ": taking over the stale writer lock "
          << (held ? "of a " + kind_of(*held) + ", " + holder_text(*held, now) : path_) << ": " << reason
          << "; what it committed is kept\n"
          << std::flush;
  }
  beat_ = std::thread([this] { heartbeat_loop(); });
}

bool WriterLock::write_record(bool create) {
  const std::string tmp = path_ + ".tmp-" + self_.host + "-" + std::to_string(self_.pid);
  if (!write_all(tmp, record_text(self_))) {
    if (create) throw InputError(db_path_ + ": cannot write the writer lock " + tmp + " (" + std::strerror(errno) + ")");
    return false;  // a heartbeat on a full disk: the next one tries again
  }
  if (create) {
    const bool ok = ::link(tmp.c_str(), path_.c_str()) == 0;
    const int err = errno;
    ::unlink(tmp.c_str());
    if (!ok && err != EEXIST)
      throw InputError(db_path_ + ": cannot create the writer lock " + path_ + " (" + std::strerror(err) + ")");
    return ok;
  }
  return ::rename(tmp.c_str(), path_.c_str()) == 0;
}

void WriterLock::heartbeat_loop() {
  std::unique_lock lk(mu_);
  for (;;) {
    if (cv_.wait_for(lk, std::chrono::duration<double>(kHeartbeatS), [this] { return stopping_; })) return;
    const auto now_lock = read_lock(db_path_);
    if (!now_lock || now_lock->token != self_.token) {
      lost_ = true;
      return;
    }
    self_.heartbeat_at = utc_now();
    self_.heartbeat_unix = unix_now();
    write_record(false);
  }
}

void WriterLock::check() {
  // The file itself, not only the heartbeat's last look: a writer resumed after a
  // suspension commits nothing once another has taken the lock over.
  const auto l = read_lock(db_path_);
  if (!lost() && l && l->token == self_.token) return;
  lost_ = true;
  throw InputError(db_path_ + ": this writer lost its lock " + path_ + " (suspended or stalled for more than " +
                   seconds_text(kStaleAfterS) + ", or the file was removed)" +
                   (l ? "; it is now held by " + holder_text(*l, unix_now()) : std::string()) +
                   ". Stopped before the next commit: every run committed so far is kept.");
}

WriterLock::~WriterLock() {
  {
    std::lock_guard lk(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (beat_.joinable()) beat_.join();
  if (lost_) return;
  const auto l = read_lock(db_path_);
  if (l && l->token == self_.token) ::unlink(path_.c_str());
}

}  // namespace hexclimb::runner
