// hexclimb sweep | query | verify | replay | merge
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <thread>

#include "analysis/adaptive_report.hpp"
#include "analysis/feasibility.hpp"
#include "analysis/table.hpp"
#include "cli/commands.hpp"
#include "cli/view_commands.hpp"
#include "experiments/runner/merge.hpp"
#include "experiments/runner/runner.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/runner/verify.hpp"

namespace hexclimb::cli {

namespace {

// The one piece of process-wide mutable state: a signal handler can only reach
// a static.  It holds the number of the first SIGINT/SIGTERM received (0 = none).
std::atomic<int>& stop_signal() {
  static std::atomic<int> s{0};
  return s;
}
extern "C" void on_stop_signal(int sig) {
  int expected = 0;
  stop_signal().compare_exchange_strong(expected, sig);
}

// Installs the handlers for the lifetime of a sweep; a second signal of the same
// kind kills the process (SA_RESETHAND) — the database stays consistent either way.
struct StopSignals {
  struct sigaction old_int {}, old_term {};
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

int default_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

std::string shell_quote(const std::string& s) {
  if (s.find_first_of(" \t'\"$\\*?;&|<>()") == std::string::npos && !s.empty()) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void print_mismatches(const std::vector<runner::Mismatch>& ms, std::ostream& os) {
  analysis::Table t{{"key", "what", "stored", "recomputed"}, {}};
  for (const auto& m : ms) t.rows.push_back({m.key.substr(0, 16), m.what, m.stored, m.recomputed});
  analysis::print_aligned(t, os);
}

}  // namespace

void register_runner_commands(CLI::App& app, int& exit_code) {
  // ---------------------------------------------------------------- sweep
  {
    struct Opts {
      std::string sweep, db, shard = "0/1";
      int threads = default_threads();
      std::int64_t max_runs = -1;
      double wall_limit_s = 600, progress_interval_s = 10;
      bool force_new = false, retry_errors = false;
    };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("sweep", "run (or resume) a parameter sweep into a SQLite result database");
    c->add_option("sweep", o->sweep, "sweep TOML file (configs/sweeps/*.toml)")->required();
    c->add_option("--db", o->db, "result database (created if missing)")->required();
    c->add_option("-j,--jobs", o->threads, "runs in parallel (OpenMP threads; default: all cores)")->check(CLI::PositiveNumber);
    c->add_option("--shard", o->shard, "run the K-th of N deterministic slices, K from 0 (SLURM_ARRAY_TASK_ID/N)");
    c->add_option("--max-runs", o->max_runs, "run only the first N runs in canonical order")->check(CLI::NonNegativeNumber);
    c->add_option("--wall-limit", o->wall_limit_s, "per-run wall-clock guard in seconds (0 disables); a run over it is "
                                                   "stored as 'aborted' and retried on resume")->check(CLI::NonNegativeNumber);
    c->add_flag("--force-new", o->force_new, "start a new sweep in the database even if the stored one differs");
    c->add_flag("--retry-errors", o->retry_errors, "re-run runs stored with status 'error'");
    c->add_option("--progress-interval", o->progress_interval_s,
                  "seconds between progress lines when stderr is not a terminal")->check(CLI::PositiveNumber);
    c->callback([o, &exit_code] {
      runner::SweepOptions so;
      so.sweep_path = o->sweep;
      so.db_path = o->db;
      so.threads = o->threads;
      so.shard = runner::parse_shard(o->shard);
      if (o->max_runs >= 0) so.max_runs = std::uint64_t(o->max_runs);
      so.wall_limit_s = o->wall_limit_s;
      so.force_new = o->force_new;
      so.retry_errors = o->retry_errors;
      so.progress_tty = isatty(STDERR_FILENO) != 0;
      so.progress_interval_s = o->progress_interval_s;
      std::string cmd = "hexclimb sweep " + shell_quote(o->sweep) + " --db " + shell_quote(o->db) + " -j " +
                        std::to_string(o->threads);
      if (so.shard.count != 1) cmd += " --shard " + o->shard;
      if (so.max_runs) cmd += " --max-runs " + std::to_string(*so.max_runs);
      if (o->wall_limit_s != 600) cmd += " --wall-limit " + format_double(o->wall_limit_s);
      if (o->retry_errors) cmd += " --retry-errors";
      so.command_line = cmd;
      so.design_progress = true;

      stop_signal() = 0;
      StopSignals guard;
      const auto out = runner::run_sweep(so, runner::real_engine(), runner::this_code_version(), stop_signal(), std::cerr);
      const double pct = out.wall_s > 0 ? 100.0 * out.db_write_s / out.wall_s : 0;
      std::cerr << "sweep " << out.sweep_id << ": " << out.executed << " run now, " << out.skipped
                << " already stored, " << out.planned << " planned; database writes " << std::fixed
                << std::setprecision(3) << out.db_write_s << " s of " << out.wall_s << " s (" << std::setprecision(2)
                << pct << " %; writer CPU " << std::setprecision(3) << out.db_write_cpu_s << " s)\n" << std::defaultfloat;
      if (out.interrupted) {
        const int sig = stop_signal().load();
        std::cerr << "interrupted by " << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << ": "
                  << out.skipped + out.executed << " of " << out.planned
                  << " runs are stored; resume with the same command:\n  " << cmd.substr(0, cmd.find(" --retry-errors"))
                  << "\n";
        exit_code = 128 + sig;
        return;
      }
      if (out.aborted) {
        std::cerr << out.aborted << " run(s) hit the wall-clock limit and are stored as 'aborted'; rerun the same "
                  << "command (perhaps with a larger --wall-limit) to retry them\n";
        exit_code = 1;
        return;
      }
      exit_code = 0;
    });
  }

  // ---------------------------------------------------------------- query
  {
    struct Opts {
      std::string db, sql, run;
      bool csv = false, json = false, summary = false, boundary = false, check = false;
      std::vector<std::string> feas;
      std::int64_t sweep = -1;
    };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("query", "query a result database (read-only; safe while a sweep is writing it)");
    c->add_option("--db", o->db, "result database")->required();
    c->add_option("sql", o->sql, "SQL statement (e.g. \"SELECT status, count(*) FROM runs GROUP BY 1\")");
    auto* csv = c->add_flag("--csv", o->csv, "CSV output");
    c->add_flag("--json", o->json, "JSON output (array of objects)")->excludes(csv);
    c->add_flag("--summary", o->summary, "per sweep: runs, success rate, failures by mode, wall time");
    c->add_option("--feasibility", o->feas, "success rate, runs and 95 % Wilson interval per cell of parameters X Y")
        ->expected(2);
    c->add_flag("--boundary", o->boundary, "adaptive sweep: per slice the estimated 50 % point, its 95 % band and the "
                                           "boundary point's Wilson half-width");
    c->add_option("--sweep", o->sweep, "sweep id for --feasibility (default: the latest sweep varying X and Y) or "
                                       "--boundary (default: the latest adaptive sweep)");
    c->add_option("--run", o->run, "print the stored run's full result JSON (key or a unique prefix), as `hexclimb sim "
                                   "--json` printed it");
    c->add_flag("--check", o->check, "check every page of the database first (PRAGMA quick_check; reads the whole file)");
    c->callback([o, &exit_code] {
      const int modes =
          int(!o->sql.empty()) + int(o->summary) + int(!o->feas.empty()) + int(o->boundary) + int(!o->run.empty());
      if (modes != 1) throw InputError("query: give exactly one of SQL, --summary, --feasibility X Y, --boundary or --run KEY");
      runner::Db db = runner::open_store_read_only(o->db);  // checks the file's header and size
      if (o->check) db.require_intact();
      for (const auto& n : runner::stale_executions(db)) std::cerr << "note: " << n << "\n";
      if (!o->run.empty()) {
        std::cout << runner::sim_json_of(db, runner::resolve_key(db, o->run)) << "\n";
        exit_code = 0;
        return;
      }
      analysis::Table t;
      if (o->boundary) {
        std::optional<runner::SweepRow> pick;
        for (const auto& sw : runner::load_sweeps(db))
          if (o->sweep >= 0 ? sw.id == o->sweep : analysis::is_adaptive_sweep(sw)) pick = sw;
        if (!pick)
          throw InputError(o->db + ": " + (o->sweep >= 0 ? "no sweep with id " + std::to_string(o->sweep)
                                                          : std::string("no adaptive sweep (sampler = \"adaptive\")")));
        t = analysis::boundary_table(analysis::load_adaptive(db, *pick));
      } else if (o->summary) {
        t = analysis::summary_table(db);
      } else if (!o->feas.empty()) {
        const std::int64_t sweep = o->sweep >= 0 ? o->sweep : analysis::latest_sweep_varying(db, o->feas[0], o->feas[1]);
        const auto f = analysis::feasibility(db, sweep, o->feas[0], o->feas[1]);
        t.columns = {f.x.key, f.y.key, "runs", "successes", "success_rate", "ci95_lo", "ci95_hi"};
        for (const auto& cell : f.cells) {
          auto val = [](const analysis::AxisBinning& b, int bin, const std::string& label) -> runner::SqlValue {
            if (b.exact && (std::holds_alternative<double>(b.values[std::size_t(bin)]) ||
                            std::holds_alternative<std::int64_t>(b.values[std::size_t(bin)])))
              return b.values[std::size_t(bin)];
            return label;
          };
          t.rows.push_back({val(f.x, cell.x_bin, cell.x_label), val(f.y, cell.y_bin, cell.y_label),
                            std::int64_t(cell.runs), std::int64_t(cell.successes),
                            cell.runs ? runner::SqlValue(cell.success_rate) : runner::SqlValue{}, cell.ci95.lo,
                            cell.ci95.hi});
        }
      } else {
        t = analysis::query_table(db, o->sql);
      }
      if (o->csv) analysis::print_csv(t, std::cout);
      else if (o->json) analysis::print_json(t, std::cout);
      else analysis::print_aligned(t, std::cout);
      exit_code = 0;
    });
  }

  // ---------------------------------------------------------------- verify
  {
    struct Opts {
      std::string db, base_dir;
      std::int64_t sample = -1, sweep = -1;
      std::uint64_t sample_seed = 0;
      int threads = default_threads();
      bool redesign = false;
    };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("verify", "re-simulate stored runs and compare every stored metric bit for bit");
    c->add_option("--db", o->db, "result database")->required();
    c->add_option("--sample", o->sample, "re-simulate a random sample of N runs (default: all)")->check(CLI::PositiveNumber);
    c->add_option("--sample-seed", o->sample_seed, "seed choosing the sample (default 0)");
    c->add_option("--sweep", o->sweep, "only runs of this sweep id");
    c->add_option("-j,--jobs", o->threads, "runs in parallel (default: all cores)")->check(CLI::PositiveNumber);
    c->add_option("--base-dir", o->base_dir, "directory the sweep file was in, if the stored one is not valid here");
    c->add_flag("--redesign", o->redesign, "also re-derive every stored design (table designs) from its inputs and compare "
                                          "it (its search is run again: the time of each is printed)");
    c->callback([o, &exit_code] {
      runner::Db db = runner::open_store_read_only(o->db);
      db.require_intact();  // verify reads every page: a damaged file is named first
      bool designs_ok = true;
      if (o->redesign) {
        const auto rs = runner::redesign_stored(db, o->base_dir, o->threads, std::cerr);
        analysis::Table t{{"design", "result", "evaluations", "wall_s"}, {}};
        for (const auto& r : rs) {
          const bool ok = r.note.empty() && r.same;
          designs_ok = designs_ok && ok;
          t.rows.push_back({r.digest, r.note.empty() ? (r.same ? std::string("same") : "DIFFERS") : "not re-derived: " + r.note,
                            std::int64_t(r.evaluations), r.wall_s});
        }
        analysis::print_aligned(t, std::cout);
        for (const auto& r : rs)
          if (r.note.empty() && !r.same)
            std::cout << "design " << r.digest << ":\n  stored     " << r.stored << "\n  recomputed " << r.recomputed << "\n";
        double total = 0;
        for (const auto& r : rs) total += r.wall_s;
        std::cout << "verify --redesign: " << rs.size() << " design(s) re-derived in " << std::fixed << std::setprecision(1)
                  << total << " s, " << (designs_ok ? "all equal the stored ones" : "NOT all equal the stored ones")
                  << "\n" << std::defaultfloat;
      }
      auto keys = runner::verifiable_keys(db, o->sweep >= 0 ? std::optional<std::int64_t>(o->sweep) : std::nullopt);
      if (o->sample > 0) keys = runner::sample_keys(keys, std::size_t(o->sample), o->sample_seed);
      const auto out = runner::verify_runs(db, runner::real_engine(), runner::this_code_version(), keys, o->threads, o->base_dir);
      for (const auto& n : out.notes) std::cout << "note: " << n << "\n";
      if (out.mismatches.empty()) {
        std::cout << "verify: " << out.checked << " run(s) re-simulated, all stored metrics and digests match\n";
        exit_code = designs_ok ? 0 : 1;
        return;
      }
      std::set<std::string> bad;
      for (const auto& m : out.mismatches) bad.insert(m.key);
      print_mismatches(out.mismatches, std::cout);
      std::cout << "verify: " << bad.size() << " of " << out.checked << " run(s) do not reproduce ("
                << out.mismatches.size() << " mismatching value(s))\n";
      exit_code = 1;
    });
  }

  // ---------------------------------------------------------------- replay
  {
    struct Opts {
      std::string db, run, trace, base_dir;
      bool json = false;
      std::string view;  // --view FILE.html (cli/view_commands.cpp)
      double view_hz = analysis::kDefaultViewHz;
      bool check = false;
    };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("replay", "re-run one stored run with full tracing, for triage");
    c->add_option("--db", o->db, "result database")->required();
    c->add_option("--run", o->run, "run key (or a unique prefix of it)")->required();
    c->add_option("--trace", o->trace, "write the time series to this CSV file");
    c->add_flag("--json", o->json, "print the full result JSON");
    c->add_option("--base-dir", o->base_dir, "directory the sweep file was in, if the stored one is not valid here");
    c->add_option("--view", o->view, "write a self-contained 3-D replay of the re-simulated run to this HTML file");
    c->add_option("--view-hz", o->view_hz, "--view: the rate of the steps it chooses its frames from (default 1000: every step at sim.dt_s >= 1 ms)");
    c->add_flag("--check", o->check, "check every page of the database first (PRAGMA quick_check; reads the whole file)");
    c->callback([o, &exit_code] {
      if (!o->view.empty()) analysis::check_view_path(o->view);
      runner::Db db = runner::open_store_read_only(o->db);  // checks the file's header and size
      if (o->check) db.require_intact();
      const std::string key = runner::resolve_key(db, o->run);
      const auto r = runner::reconstruct(db, key, o->base_dir);
      auto capture = std::make_shared<FrameCapture>();
      const auto engine = o->view.empty() ? runner::real_engine() : frame_capturing_engine(capture);
      std::cout << "run        " << key << " (sweep '" << r.sweep.name << "', run " << r.run.run_index << ", point "
                << r.run.point << ", replicate " << r.run.replicate << ")\n"
                << "scenario   " << r.scenario_path << ", seed " << r.run.seed << "\n";
      std::string cmd = "hexclimb sim " + shell_quote(r.scenario_path) + " --seed " + std::to_string(r.run.seed);
      for (const auto& ov : r.run.overrides) cmd += " --set " + shell_quote(ov);
      std::cout << "same as    " << cmd << "\n";
      const auto rec = runner::execute_run(engine, r.scenario_path, runner::sql_text(r.stored.columns.at("scenario")), r.run, 0,
                                           o->trace);
      std::cout << "status     " << runner::to_string(rec.status) << ", "
                << (rec.success ? std::string("success") : "failure: " + rec.failure_mode) << "\n";
      for (const auto& col : rec.columns)
        if (col.name == "error" && !std::holds_alternative<std::monostate>(col.value))
          std::cout << "error      " << runner::sql_text(col.value) << "\n";
      const auto ms = runner::compare(r.stored, rec);
      if (ms.empty()) std::cout << "reproduces the stored run bit for bit (digest " << runner::sql_text(r.stored.columns.at("digest")) << ")\n";
      else {
        std::cout << "does NOT reproduce the stored run:\n";
        print_mismatches(ms, std::cout);
      }
      if (!o->trace.empty()) std::cout << "trace      " << o->trace << "\n";
      if (!o->view.empty()) write_replay_view(*capture, key, ms, r, o->view, o->view_hz);
      if (o->json)
        for (const auto& col : rec.columns)
          if (col.name == "result_json") std::cout << runner::sql_text(col.value) << "\n";
      exit_code = ms.empty() ? 0 : 1;
    });
  }

  // ---------------------------------------------------------------- merge
  {
    struct Opts {
      std::string out;
      std::vector<std::string> shards;
    };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("merge", "merge the shard databases of one sweep, de-duplicating by run key");
    c->add_option("out", o->out, "output database (created if missing)")->required();
    c->add_option("shards", o->shards, "shard databases")->required();
    c->callback([o, &exit_code] {
      const auto r = runner::merge_databases(o->out, o->shards);
      std::cout << "merge: " << r.inputs << " database(s) into " << o->out << ": " << r.runs_added << " run(s) added, "
                << r.duplicates << " duplicate(s) skipped; integrity ok\n";
      if (r.digest_conflicts) {
        std::cout << "merge: WARNING: " << r.digest_conflicts
                  << " duplicate key(s) with differing digests (kept the first); run hexclimb verify\n";
        exit_code = 1;
        return;
      }
      exit_code = 0;
    });
  }
}

}  // namespace hexclimb::cli
