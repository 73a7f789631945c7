#pragma once
// A query result as a table, and its three renderings (aligned text, CSV, JSON).
#include <ostream>
#include <string>
#include <vector>

#include "experiments/runner/db.hpp"

namespace hexclimb::analysis {

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<runner::SqlValue>> rows;
};

/// Runs one SQL statement and collects its rows.  @throws InputError
Table query_table(runner::Db& db, const std::string& sql);

void print_aligned(const Table& t, std::ostream& os);  ///< reals with 6 significant digits, numbers right-aligned
void print_csv(const Table& t, std::ostream& os);      ///< RFC 4180; reals in shortest round-trip form
void print_json(const Table& t, std::ostream& os);     ///< array of objects; reals in shortest round-trip form

/// Per sweep: runs, done/error/aborted, successes, success rate, failures by mode, wall time.
Table summary_table(runner::Db& db);

}  // namespace hexclimb::analysis
