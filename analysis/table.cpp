#include "analysis/table.hpp"

#include <cstdio>
#include <iomanip>

#include <nlohmann/json.hpp>

namespace hexclimb::analysis {

using runner::SqlValue;

Table query_table(runner::Db& db, const std::string& sql) {
  runner::Stmt s = db.prepare(sql);
  Table t;
  for (int i = 0; i < s.columns(); ++i) t.columns.push_back(s.column_name(i));
  while (s.step()) {
    std::vector<SqlValue> row;
    for (int i = 0; i < s.columns(); ++i) row.push_back(s.column(i));
    t.rows.push_back(std::move(row));
  }
  return t;
}

namespace {
std::string short_text(const SqlValue& v) {
  if (auto d = std::get_if<double>(&v)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", *d);
    return buf;
  }
  if (std::holds_alternative<std::monostate>(v)) return "";
  return runner::sql_text(v);
}
bool numeric(const SqlValue& v) { return std::holds_alternative<double>(v) || std::holds_alternative<std::int64_t>(v); }
}  // namespace

void print_aligned(const Table& t, std::ostream& os) {
  std::vector<std::size_t> w(t.columns.size());
  for (std::size_t c = 0; c < t.columns.size(); ++c) w[c] = t.columns[c].size();
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : t.rows) {
    std::vector<std::string> line;
    for (std::size_t c = 0; c < r.size(); ++c) {
      line.push_back(short_text(r[c]));
      if (line.back().size() > 60) line.back() = line.back().substr(0, 57) + "...";
      w[c] = std::max(w[c], line.back().size());
    }
    cells.push_back(std::move(line));
  }
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    os << (c ? "  " : "") << std::left << std::setw(int(w[c])) << t.columns[c];
  os << "\n";
  for (std::size_t c = 0; c < t.columns.size(); ++c) os << (c ? "  " : "") << std::string(w[c], '-');
  os << "\n";
  for (std::size_t r = 0; r < cells.size(); ++r) {
    for (std::size_t c = 0; c < cells[r].size(); ++c) {
      os << (c ? "  " : "");
      if (numeric(t.rows[r][c])) os << std::right; else os << std::left;
      os << std::setw(int(w[c])) << cells[r][c];
    }
    os << "\n";
  }
  os << std::left << "(" << t.rows.size() << " row" << (t.rows.size() == 1 ? "" : "s") << ")\n";
}

void print_csv(const Table& t, std::ostream& os) {
  auto field = [](const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  for (std::size_t c = 0; c < t.columns.size(); ++c) os << (c ? "," : "") << field(t.columns[c]);
  os << "\n";
  for (const auto& r : t.rows) {
    for (std::size_t c = 0; c < r.size(); ++c)
      os << (c ? "," : "") << (std::holds_alternative<std::monostate>(r[c]) ? "" : field(runner::sql_text(r[c])));
    os << "\n";
  }
}

void print_json(const Table& t, std::ostream& os) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const auto& r : t.rows) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (std::size_t c = 0; c < r.size(); ++c) {
      const auto& v = r[c];
      if (std::holds_alternative<std::monostate>(v)) o[t.columns[c]] = nullptr;
      else if (auto i = std::get_if<std::int64_t>(&v)) o[t.columns[c]] = *i;
      else if (auto d = std::get_if<double>(&v)) o[t.columns[c]] = *d;
      else o[t.columns[c]] = std::get<std::string>(v);
    }
    arr.push_back(std::move(o));
  }
  os << arr.dump(1) << "\n";
}

Table summary_table(runner::Db& db) {
  return query_table(db, R"SQL(
SELECT s.id AS sweep, s.name AS name, s.total_runs AS total_runs,
       count(r.key) AS stored,
       coalesce(sum(r.status = 'done'), 0) AS done,
       coalesce(sum(r.status = 'error'), 0) AS errors,
       coalesce(sum(r.status = 'aborted'), 0) AS aborted,
       coalesce(sum(r.status = 'done' AND r.success = 1), 0) AS successes,
       round(1.0 * sum(r.status = 'done' AND r.success = 1) / nullif(sum(r.status IN ('done', 'error')), 0), 4)
         AS success_rate,
       (SELECT group_concat(fm || ':' || n, ' ') FROM
          (SELECT r2.failure_mode AS fm, count(*) AS n FROM sweep_runs m2 JOIN runs r2 ON r2.key = m2.key
            WHERE m2.sweep = s.id AND r2.status IN ('done', 'error') AND r2.success = 0
            GROUP BY r2.failure_mode ORDER BY n DESC, fm)) AS failures,
       round(sum(r.wall_time_s), 3) AS wall_time_s,
       round(avg(r.wall_time_s), 4) AS mean_wall_time_s,
       s.created_at AS created_at, s.finished_at AS finished_at
  FROM sweeps s LEFT JOIN sweep_runs m ON m.sweep = s.id LEFT JOIN runs r ON r.key = m.key
 GROUP BY s.id ORDER BY s.id
)SQL");
}

}  // namespace hexclimb::analysis
