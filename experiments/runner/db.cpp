#include "experiments/runner/db.hpp"

#include <utility>

#include "core/sim/params.hpp"

namespace hexclimb::runner {

namespace {
[[noreturn]] void fail(sqlite3* db, const std::string& path, const std::string& what) {
  throw InputError(path + ": SQLite: " + what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
}
}  // namespace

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
    std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw InputError(path_ + ": SQLite: cannot execute \"" + sql.substr(0, 200) + "\": " + msg);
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
