#pragma once
// Helpers of the runner tests: a temporary directory, a sweep file over the fake
// engine's keys, a sweep run in-process, and a dump of every stored value.
#include <stdlib.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "experiments/runner/runner.hpp"
#include "experiments/runner/store.hpp"
#include "fake_engine.hpp"

namespace hexclimb::test {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char tmpl[] = "/tmp/hexclimb-runner-test-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

inline runner::CodeVersion test_code() {
  return runner::CodeVersion{"0123456789abcdef", false, "feedface00000000", "0", "c++", "-O2"};
}

inline std::string write_sweep(const std::filesystem::path& dir, const std::string& body) {
  std::ofstream(dir / "scenario.toml") << "# fake scenario\n";
  const auto p = (dir / "sweep.toml").string();
  std::ofstream(p) << "name = \"fake\"\nscenario = \"scenario.toml\"\nseed = 5\n" << body;
  return p;
}

inline const char* kBody = "[grid]\n\"fake.a\" = { start = 0.0, stop = 2.0, count = 9 }\n\"fake.b\" = [0.5, 1.0, 2.0]\n";

inline runner::SweepOutcome sweep(const std::string& file, const std::string& db, int threads,
                                  const runner::Engine& e = fake_engine(),
                                  std::optional<std::uint64_t> max_runs = std::nullopt, runner::Shard shard = {}) {
  runner::SweepOptions o;
  o.sweep_path = file;
  o.db_path = db;
  o.threads = threads;
  o.max_runs = max_runs;
  o.shard = shard;
  o.wall_limit_s = 0;
  o.batch_rows = 4;
  std::atomic<int> stop{0};
  std::ostringstream progress;
  return run_sweep(o, e, test_code(), stop, progress);
}

// Every stored value but execution columns, by key (runs columns, torque peaks, events, stage metrics).
inline std::string dump(const std::string& path) {
  runner::Db db = runner::open_store_read_only(path);
  std::ostringstream os;
  for (const auto& k : runner::verifiable_keys(db, std::nullopt)) {
    auto r = runner::load_run(db, k);
    for (const auto& [c, v] : r->columns)
      if (!runner::is_execution_column(c)) os << c << "=" << runner::sql_text(v) << "|" << v.index() << ";";
    for (const auto& t : r->torque_peaks) os << runner::sql_text(t.peak_nm) << ",";
    for (const auto& e : r->events) os << runner::sql_text(e.kind) << runner::sql_text(e.t) << ",";
    for (const auto& m : r->stage_metrics)
      os << m.stage_index << " " << m.stage << " " << m.metric << "=" << runner::sql_text(m.value) << ",";
    os << "\n";
  }
  return os.str();
}

}  // namespace hexclimb::test
