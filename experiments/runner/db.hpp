#pragma once
// Thin RAII wrapper over the SQLite C API: a connection and prepared statements.
// Every failure throws InputError naming the database file and the SQLite message.
#include <sqlite3.h>

#include <string>
#include <vector>

#include "experiments/runner/record.hpp"

namespace hexclimb::runner {

/// What is wrong with a database file judged from its header and size, without SQLite
/// ("" = nothing seen): empty, not an SQLite file, or truncated (shorter than the page
/// count its header gives: a job cancelled while writing or copying it).
std::string file_damage(const std::string& path);
/// The cheap check on opening a database: its header and its size against the page count the
/// header gives (file_damage()), without reading the file.  @throws InputError if damaged.
void require_sound_file(const std::string& path);
/// Advice printed with every damaged-file error.
std::string damaged_advice(const std::string& path);

class Stmt {
 public:
  Stmt() = default;
  Stmt(sqlite3* db, const std::string& sql, const std::string& db_path);
  Stmt(Stmt&& o) noexcept;
  Stmt& operator=(Stmt&& o) noexcept;
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt();

  Stmt& bind(int index, const SqlValue& v);  ///< 1-based
  bool step();                               ///< true while a row is available
  void run() { step(); reset(); }            ///< a statement without rows
  void reset();
  bool prepared() const { return stmt_ != nullptr; }
  int columns() const;
  std::string column_name(int i) const;
  SqlValue column(int i) const;              ///< 0-based
  std::int64_t column_int(int i) const { return sqlite3_column_int64(stmt_, i); }
  std::string column_str(int i) const;

 private:
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
  std::string db_path_;
};

class Db {
 public:
  enum class Mode { ReadOnly, ReadWrite };
  Db(const std::string& path, Mode mode);
  Db(Db&& o) noexcept;
  Db& operator=(Db&&) = delete;
  Db(const Db&) = delete;
  ~Db();

  void exec(const std::string& sql);
  Stmt prepare(const std::string& sql) { return Stmt(db_, sql, path_); }
  /// All rows of a query, each as values (for small result sets).
  std::vector<std::vector<SqlValue>> rows(const std::string& sql, const std::vector<SqlValue>& args = {});
  std::int64_t scalar_int(const std::string& sql, const std::vector<SqlValue>& args = {});
  std::int64_t last_insert_id() const { return sqlite3_last_insert_rowid(db_); }
  /// Reads every page (PRAGMA quick_check).  @throws InputError naming the file, what is
  /// damaged and what to do, if the database is damaged (a corrupted page, a truncated file).
  void require_intact();
  sqlite3* raw() { return db_; }
  const std::string& path() const { return path_; }

  /// RAII transaction: BEGIN IMMEDIATE; commit() or rollback on destruction.
  class Tx {
   public:
    explicit Tx(Db& db);
    ~Tx();
    void commit();
   private:
    Db& db_;
    bool done_ = false;
  };

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  bool writable_ = false;
};

}  // namespace hexclimb::runner
