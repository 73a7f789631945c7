#include "experiments/runner/db.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

#include "core/sim/params.hpp"

namespace hexclimb::runner {

namespace {
bool damaged_code(int rc) {
  const int primary = rc & 0xff;
  return primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB;
}
[[noreturn]] void fail(sqlite3* db, const std::string& path, const std::string& what) {
  const std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
  if (db && damaged_code(sqlite3_extended_errcode(db))) {
    const std::string d = file_damage(path);
    throw InputError(path + ": the database file is damaged" + (d.empty() ? "" : " (" + d + ")") + ": SQLite: " + what +
                     ": " + msg + "\n  " + damaged_advice(path));
  }
  throw InputError(path + ": SQLite: " + what + ": " + msg);
}
std::uint32_t be(const unsigned char* p, int n) {
  std::uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
}  // namespace

std::string file_damage(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return "";
  unsigned char h[100] = {0};
  const std::size_t got = std::fread(h, 1, sizeof h, f);
  std::fseek(f, 0, SEEK_END);
  const long long size = std::ftell(f);
  std::fclose(f);
  if (size == 0) return "the file is empty";
  if (got < sizeof h || std::memcmp(h, "SQLite format 3", 16) != 0)
    return "not an SQLite database: its first bytes are not the SQLite header";
  std::uint32_t page = be(h + 16, 2);
  if (page == 1) page = 65536;
  const std::uint32_t pages = be(h + 28, 4);
  const bool count_valid = be(h + 24, 4) == be(h + 92, 4) && pages > 0;
  if (page < 512 || (page & (page - 1)) != 0) return "the header is damaged (page size " + std::to_string(page) + ")";
  if (count_valid && size < (long long)pages * page)
    return "truncated: the file has " + std::to_string(size) + " bytes but its header says " + std::to_string(pages) +
           " pages of " + std::to_string(page) + " bytes (" + std::to_string((long long)pages * page) +
           "): it was cut short, e.g. by a job cancelled while writing or copying it";
  if (size % page != 0)
    return "truncated in the middle of a page: " + std::to_string(size) + " bytes is not a multiple of the page size " +
           std::to_string(page);
  return "";
}

// A writer checkpointing its WAL writes page 1 (whose header gives the page count) before the
// pages after the file's end: while a non-empty WAL is beside the file, a short file may be
// that moment, and SQLite's full check decides.
void require_sound_file(const std::string& path) {
  const std::string d = file_damage(path);
  if (d.empty()) return;
  if (d.rfind("truncated", 0) == 0) {
    std::error_code ec;
    const auto wal = std::filesystem::file_size(path + "-wal", ec);
    if (!ec && wal > 0) {
      Db db(path, Db::Mode::ReadOnly);
      db.require_intact();
      return;
    }
  }
  throw InputError(path + ": the database file is damaged (" + d + ")\n  " + damaged_advice(path));
}

std::string damaged_advice(const std::string& path) {
  return "A damaged result database is not repaired in place: restore " + path +
         " from a copy, or move it aside and run its sweep again into a new file (the command is in its `executions` "
         "table or the job's log).";
}

// The file's size is looked at only once SQLite found damage: while a sweep checkpoints
// its WAL, the main file's header may announce pages not yet written.
void Db::require_intact() {
  std::vector<std::string> problems;
  {
    Stmt s = prepare("PRAGMA quick_check(5)");  // a damaged page SQLite cannot even read throws (fail())
    while (s.step()) problems.push_back(s.column_str(0));
  }
  if (problems.size() == 1 && problems[0] == "ok") return;
  const std::string d = file_damage(path_);
  std::string msg = path_ + ": the database file is damaged" + (d.empty() ? "" : " (" + d + ")") +
                    "; PRAGMA quick_check reports:";
  for (auto p : problems) {
    for (std::size_t at = p.find('\n'); at != std::string::npos; at = p.find('\n', at + 5)) p.replace(at, 1, "\n    ");
    msg += "\n    " + p;
  }
  throw InputError(msg + "\n  " + damaged_advice(path_));
}

Stmt::Stmt(sqlite3* db, const std::string& sql, const std::string& db_path) : db_(db), db_path_(db_path) {
  if (sqlite3_prepare_v2(db, sql.c_str(), int(sql.size()), &stmt_, nullptr) != SQLITE_OK)
    fail(db, db_path, "cannot prepare \"" + sql.substr(0, 200) + "\"");
}
Stmt::Stmt(Stmt&& o) noexcept
    : stmt_(std::exchange(o.stmt_, nullptr)), db_(o.db_), db_path_(std::move(o.db_path_)) {}
Stmt& Stmt::operator=(Stmt&& o) noexcept {
  if (this != &o) {
    if (stmt_) sqlite3_finalize(stmt_);
    stmt_ = std::exchange(o.stmt_, nullptr);
    db_ = o.db_;
    db_path_ = std::move(o.db_path_);
  }
  return *this;
}
Stmt::~Stmt() {
  if (stmt_) sqlite3_finalize(stmt_);
}

Stmt& Stmt::bind(int index, const SqlValue& v) {
  int rc = SQLITE_OK;
  if (std::holds_alternative<std::monostate>(v)) rc = sqlite3_bind_null(stmt_, index);
  else if (auto i = std::get_if<std::int64_t>(&v)) rc = sqlite3_bind_int64(stmt_, index, *i);
  else if (auto d = std::get_if<double>(&v)) rc = sqlite3_bind_double(stmt_, index, *d);
  else {
    const auto& s = std::get<std::string>(v);
    rc = sqlite3_bind_text(stmt_, index, s.data(), int(s.size()), SQLITE_TRANSIENT);
  }
  if (rc != SQLITE_OK) fail(db_, db_path_, "cannot bind parameter " + std::to_string(index));
  return *this;
}

bool Stmt::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string sql = sqlite3_sql(stmt_) ? sqlite3_sql(stmt_) : "";
  sqlite3_reset(stmt_);
  fail(db_, db_path_, "cannot execute \"" + sql.substr(0, 200) + "\"");
}

void Stmt::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}
int Stmt::columns() const { return sqlite3_column_count(stmt_); }
std::string Stmt::column_name(int i) const { return sqlite3_column_name(stmt_, i); }
std::string Stmt::column_str(int i) const {
  auto p = sqlite3_column_text(stmt_, i);
  return p ? std::string(reinterpret_cast<const char*>(p), std::size_t(sqlite3_column_bytes(stmt_, i))) : "";
}
SqlValue Stmt::column(int i) const {
  switch (sqlite3_column_type(stmt_, i)) {
    case SQLITE_NULL: return std::monostate{};
    case SQLITE_INTEGER: return std::int64_t(sqlite3_column_int64(stmt_, i));
    case SQLITE_FLOAT: return sqlite3_column_double(stmt_, i);
    default: return column_str(i);
  }
}

Db::Db(const std::string& path, Mode mode) : path_(path), writable_(mode != Mode::ReadOnly) {
  const int flags = mode == Mode::ReadOnly ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": cannot open database: " + msg);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, 30000);
}
Db::Db(Db&& o) noexcept : db_(std::exchange(o.db_, nullptr)), path_(std::move(o.path_)), writable_(o.writable_) {}
Db::~Db() {
  if (!db_) return;
  // The last connection to close checkpoints the WAL under an exclusive lock, and a
  // reader without a busy timeout (the sqlite3 shell) then sees "database is locked".
  // A passive checkpoint first (it never blocks readers) leaves that final one almost
  // nothing to do, so the window is short.
  if (writable_) sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
  sqlite3_close_v2(db_);
}

void Db::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    sqlite3_free(err);
    fail(db_, path_, "cannot execute \"" + sql.substr(0, 200) + "\"");
  }
}

std::vector<std::vector<SqlValue>> Db::rows(const std::string& sql, const std::vector<SqlValue>& args) {
  Stmt s = prepare(sql);
  for (std::size_t i = 0; i < args.size(); ++i) s.bind(int(i + 1), args[i]);
  std::vector<std::vector<SqlValue>> out;
  while (s.step()) {
    std::vector<SqlValue> row;
    for (int c = 0; c < s.columns(); ++c) row.push_back(s.column(c));
    out.push_back(std::move(row));
  }
  return out;
}

std::int64_t Db::scalar_int(const std::string& sql, const std::vector<SqlValue>& args) {
  auto r = rows(sql, args);
  if (r.empty() || r[0].empty()) return 0;
  if (auto i = std::get_if<std::int64_t>(&r[0][0])) return *i;
  return 0;
}

Db::Tx::Tx(Db& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }
Db::Tx::~Tx() {
  if (!done_) sqlite3_exec(db_.raw(), "ROLLBACK", nullptr, nullptr, nullptr);
}
void Db::Tx::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

}  // namespace hexclimb::runner
