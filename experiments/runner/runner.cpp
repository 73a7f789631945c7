#include "experiments/runner/runner.hpp"

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>
#include <time.h>

#include "experiments/design/design.hpp"
#include "experiments/runner/adaptive.hpp"
#include "experiments/runner/hash.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/runner/writer_lock.hpp"

namespace hexclimb::runner {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// CPU time of the calling thread (s).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = bool(std::getline(sa, la)), gb = bool(std::getline(sb, lb));
    if (!ga && !gb) return "the texts differ only in line endings";
    if (!ga) la = "<end of file>";
    if (!gb) lb = "<end of file>";
    if (la != lb || !ga || !gb)
      return "line " + std::to_string(line) + " was \"" + la + "\" and is now \"" + lb + "\"";
  }
}

void check_resume(const SweepRow& stored, const SweepPlan& plan, const CodeVersion& code) {
  std::vector<std::string> diffs;
  if (stored.sweep_hash != sha1_hex(plan.spec.text))
    diffs.push_back("the sweep file changed: " + first_difference(stored.sweep_text, plan.spec.text));
  if (stored.code_version != code.id())
    diffs.push_back("the code version changed: the sweep was run with " + stored.code_version + ", this binary is " +
                    code.id());
  if (stored.scenario_hash != plan.scenario_sha1)
    diffs.push_back("the scenario file " + plan.scenario_path + " changed (sha1 " + stored.scenario_hash.substr(0, 12) +
                    " then, " + plan.scenario_sha1.substr(0, 12) + " now)");
  if (diffs.empty()) return;
  std::string msg = "refusing to resume sweep '" + stored.name + "' (id " + std::to_string(stored.id) + ", created " +
                    stored.created_at + "):";
  for (const auto& d : diffs) msg += "\n  - " + d;
  msg += "\n  pass --force-new to start a new sweep in the same database, or use another --db";
  throw InputError(msg);
}

/// Run keys computed otherwise (by another hexclimb of the same code version id: grid values rounded
/// otherwise, another parameter listing): a planned run whose place in the sweep (sweep_runs: sweep,
/// run_index) holds a stored run of another key, while its own key is not stored.  Each is that
/// stored run if their parameters (overrides, seed) agree within kSameParameterTolerance: its key
/// becomes the stored one (the result is of the stored parameters; it is not run again, nor stored
/// twice), said on `progress`.  Otherwise the resume is refused, naming the runs and what differs.
void adopt_rekeyed_runs(Db& db, const SweepRow& sweep, std::vector<PlannedRun>& runs, std::ostream& progress) {
  Stmt member = db.prepare("SELECT r.key, r.overrides, r.seed FROM sweep_runs m JOIN runs r ON r.key = m.key "
                           "WHERE m.sweep = ?1 AND m.run_index = ?2");
  Stmt stored = db.prepare("SELECT 1 FROM runs WHERE key = ?1");
  std::vector<std::string> refused;
  std::size_t adopted = 0;
  std::string example;
  for (auto& run : runs) {
    member.bind(1, sweep.id).bind(2, std::int64_t(run.run_index));
    if (!member.step()) {
      member.reset();
      continue;
    }
    const std::string key = member.column_str(0), overrides_text = member.column_str(1);
    const auto seed = std::uint64_t(member.column_int(2));
    member.reset();
    if (key == run.key) continue;
    stored.bind(1, run.key);
    const bool own = stored.step();
    stored.reset();
    if (own) continue;
    std::vector<std::string> overrides;
    try {
      overrides = RunJson::parse(overrides_text).get<std::vector<std::string>>();
    } catch (const std::exception& e) {
      throw InputError(db.path() + ": run " + key + ": column overrides is not a JSON array of strings (" + e.what() + ")");
    }
    std::string changed;
    const std::string diff = parameter_difference(overrides, seed, run.overrides, run.seed, changed);
    const std::string which = "run " + std::to_string(run.run_index) + " (point " + std::to_string(run.point) +
                              ", replicate " + std::to_string(run.replicate) + ") is stored as key " + key.substr(0, 12) +
                              ", this hexclimb keys it " + run.key.substr(0, 12);
    if (!diff.empty()) {
      refused.push_back(which + ": " + diff);
      continue;
    }
    if (example.empty()) example = which + (changed.empty() ? "" : " (" + changed + ")");
    run.key = key;
    ++adopted;
  }
  if (!refused.empty()) {
    std::string msg = "refusing to resume sweep '" + sweep.name + "' (id " + std::to_string(sweep.id) + ", created " +
                      sweep.created_at + "): the run keys changed: " + std::to_string(refused.size()) +
                      " stored run(s) were keyed otherwise (by a hexclimb that computed the runs' parameters otherwise: "
                      "grid values rounded otherwise, another parameter listing), and their parameters differ from "
                      "this sweep's by more than 1e-9:";
    for (std::size_t i = 0; i < refused.size() && i < 5; ++i) msg += "\n  - " + refused[i];
    if (refused.size() > 5) msg += "\n  - … " + std::to_string(refused.size() - 5) + " more";
    msg += "\n  pass --force-new to start a new sweep in the same database, or use another --db";
    throw InputError(msg);
  }
  if (adopted)
    progress << "sweep " << sweep.name << ": " << adopted << " stored run(s) were keyed otherwise (the run keys changed: "
             << "their parameters were computed otherwise), with the same parameters within 1e-9: each is taken as "
             << "stored under its key, not run again; e.g. " << example << "\n" << std::flush;
}

struct StoredOutcome {
  std::string status, failure_mode;
  bool success = false;
};

std::unordered_map<std::string, StoredOutcome> stored_outcomes(Db& db) {
  std::unordered_map<std::string, StoredOutcome> out;
  Stmt s = db.prepare("SELECT key, status, coalesce(success, 0), coalesce(failure_mode, '') FROM runs");
  while (s.step()) out[s.column_str(0)] = {s.column_str(1), s.column_str(3), s.column_int(2) != 0};
  return out;
}

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e8) return "?";
  const long t = long(s + 0.5);
  std::ostringstream os;
  if (t >= 3600) os << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << "m";
  else if (t >= 60) os << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else os << t << "s";
  return os.str();
}

/// The runs of the next round given the database (committed runs so far); empty: the sweep is at its end.
/// A plain sweep has one round (its planned runs); an adaptive one a round per call (adaptive.hpp).
/// `finished` is set when the sweep reached its end (rather than a --max-runs / --shard slice).
/// `adopt` maps the keyed runs of a round to the stored runs they are (adopt_rekeyed_runs()) before
/// the round uses their keys.
using AdoptKeys = std::function<void(Db& db, std::vector<PlannedRun>& runs)>;
using NextRound = std::function<std::vector<PlannedRun>(Db& db, bool& finished, const AdoptKeys& adopt)>;

void sweep_into(const SweepOptions& opts, const Engine& engine, const CodeVersion& code, const std::atomic<int>& stop,
                std::ostream& progress, const SweepSpec& spec, SweepPlan& plan, const std::vector<std::string>& digests,
                Db& db, WriterLock& lock, SweepOutcome& out, const NextRound& next_round);

/// design = true: the design digest of each planned run's geometry (before the database is opened:
/// a scenario without a design space is bad input).  @throws InputError naming the sweep file and run
std::vector<std::string> design_digests(const SweepPlan& plan, const Engine& engine, int threads) {
  if (!engine.design_digest || !engine.find_design || !engine.design)
    throw std::logic_error("the engine has no designer (Engine::design_digest, find_design, design)");
  std::vector<std::string> digests(plan.runs.size()), errors(plan.runs.size());
  const long n = long(plan.runs.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 16)
  for (long i = 0; i < n; ++i) {
    try {
      digests[std::size_t(i)] = engine.design_digest(plan.scenario_path, plan.runs[std::size_t(i)].overrides);
    } catch (const std::exception& e) {
      errors[std::size_t(i)] = e.what();
    }
  }
  for (std::size_t i = 0; i < errors.size(); ++i)
    if (!errors[i].empty())
      throw InputError(plan.spec.source + ": key 'design': run " + std::to_string(plan.runs[i].run_index) + " (point " +
                       std::to_string(plan.runs[i].point) + ") cannot be designed: " + errors[i]);
  return digests;
}

std::string seconds_text(double s) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << s << " s";
  return os.str();
}

/// design = true (docs/design-sweeps.md): each distinct geometry of the planned runs, in order of
/// first appearance, taken from the database's `designs` table, else from the shipped designs or
/// the cache (and stored in the table), else designed with every thread and stored; then each run
/// applies its design's overlay before its own overrides, and the runs are keyed.  Returns false
/// when `stop` ended it: the design in progress is not stored (its journal, DB.design-DIGEST.journal,
/// lets the same command resume it) and no run is keyed.
bool design_runs(const SweepOptions& opts, const Engine& engine, const std::atomic<int>& stop, std::ostream& progress,
                 SweepPlan& plan, const std::vector<std::string>& digests, Db& db, WriterLock& lock,
                 std::int64_t sweep_id) {
  const SweepSpec& spec = plan.spec;
  std::vector<std::string> order;                     // distinct digests, in order of first appearance
  std::unordered_map<std::string, std::size_t> first;  // digest → first planned run of that geometry
  for (std::size_t i = 0; i < digests.size(); ++i)
    if (first.emplace(digests[i], i).second) order.push_back(digests[i]);
  std::unordered_map<std::string, Design> designs;
  const std::string shipped = shipped_design_dir(plan.scenario_path);
  int stored = 0, found = 0, made = 0;
  double design_s = 0;
  for (std::size_t g = 0; g < order.size(); ++g) {
    const std::string& digest = order[g];
    const PlannedRun& run = plan.runs[first.at(digest)];
    std::ostringstream head;
    head << "design " << g + 1 << "/" << order.size() << " " << digest << " (";
    for (std::size_t k = 0; k < run.varied.size(); ++k)
      head << (k ? ", " : "") << run.varied[k].first << " = " << to_text(run.varied[k].second);
    head << ")";
    if (auto d = load_design(db, digest)) {
      progress << head.str() << ": stored in the database (" << d->design.status << ")\n" << std::flush;
      designs.emplace(digest, std::move(d->design));
      ++stored;
      continue;
    }
    std::string path;
    std::optional<Design> d = engine.find_design(plan.scenario_path, digest, &path);
    std::string origin;
    if (d) {
      origin = (path.rfind(shipped, 0) == 0 ? "shipped: " : "cache: ") + path;
      progress << head.str() << ": " << origin << " (" << d->status << ")\n" << std::flush;
      ++found;
    } else {
      if (stop.load() != 0) {
        progress << head.str() << ": not started (the sweep was stopped by a signal)\n" << std::flush;
        return false;
      }
      progress << head.str() << ": designing (budget " << spec.design_budget << ", seed " << spec.design_seed << ", "
               << std::max(1, opts.threads) << " threads)\n" << std::flush;
      DesignOptions o;
      o.budget = int(spec.design_budget);
      o.seed = spec.design_seed;
      o.threads = std::max(1, opts.threads);
      o.progress = opts.design_progress;
      o.journal = opts.db_path + ".design-" + digest + ".journal";
      // The sweep's stop (a signal number) as the design's flag, polled while it searches.
      std::atomic<bool> stop_design{false}, searching{true};
      std::thread watch([&] {
        while (searching.load()) {
          if (stop.load() != 0) stop_design = true;
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      });
      o.stop = &stop_design;
      try {
        d = engine.design(plan.scenario_path, run.overrides, o);
      } catch (...) {
        searching = false;
        watch.join();
        throw;
      }
      searching = false;
      watch.join();
      if (d->status == "interrupted") {
        progress << head.str() << ": interrupted after " << d->evaluations << " of " << o.budget
                 << " candidates (not stored; the same command resumes it from " << o.journal << ")\n" << std::flush;
        return false;
      }
      if (d->digest != digest)
        throw std::logic_error("design " + digest + ": the search returned a design of digest " + d->digest);
      origin = "designed";
      design_s += d->wall_s;
      ++made;
      progress << head.str() << ": " << d->status
               << (d->status == "clean" ? ", mu* " + format_double(d->figures.mu_star) : ": " + d->binding) << ", "
               << d->evaluations << " candidates in " << seconds_text(d->wall_s) << "\n" << std::flush;
    }
    lock.check();  // a writer whose lock was taken over stores nothing more
    Db::Tx tx(db);
    insert_design(db, *d, origin, sweep_id, run.overrides);
    tx.commit();
    designs.emplace(digest, std::move(*d));
  }
  progress << "designs: " << order.size() << " geometr" << (order.size() == 1 ? "y" : "ies") << ", " << stored
           << " stored in the database, " << found << " from design files, " << made << " designed"
           << (made ? " in " + seconds_text(design_s) : std::string()) << "\n" << std::flush;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    std::vector<std::string> ov = designs.at(digests[i]).overlay();
    ov.insert(ov.end(), plan.runs[i].overrides.begin(), plan.runs[i].overrides.end());
    plan.runs[i].overrides = std::move(ov);
  }
  key_runs(plan, engine, plan.runs, std::max(1, opts.threads));
  return true;
}

/// The rounds of an adaptive sweep: round 0 (the initial design, sliced by --max-runs / --shard),
/// then, on one machine, each round from the outcomes stored so far, until target or budget.
NextRound adaptive_rounds(const SweepOptions& opts, const Engine& engine, const SweepPlan& plan, std::ostream& progress) {
  struct State {
    std::vector<DesignRun> design;
    std::vector<std::string> keys;
    std::int64_t round = -1;
  };
  auto st = std::make_shared<State>();
  return [st, &opts, &engine, &plan, &progress](Db& db, bool& finished, const AdoptKeys& adopt) -> std::vector<PlannedRun> {
    const SweepSpec& spec = plan.spec;
    const std::uint64_t limit = opts.max_runs ? *opts.max_runs : std::numeric_limits<std::uint64_t>::max();
    std::vector<DesignRun> fresh;
    if (st->round < 0) {
      fresh = initial_design(spec);
      st->round = 0;
    } else {
      if (opts.shard.count > 1) return {};  // shards run the initial design only; refine on one machine
      // Outcomes of every run so far, in run-index order, from the database (resumed and new alike).
      std::vector<Outcome> outcomes(st->design.size(), -1);
      {
        std::unordered_map<std::string, std::size_t> at;
        for (std::size_t i = 0; i < st->keys.size(); ++i) at[st->keys[i]] = i;
        Stmt s = db.prepare("SELECT key, status, coalesce(success, 0) FROM runs");
        while (s.step()) {
          auto it = at.find(s.column_str(0));
          if (it != at.end() && s.column_str(1) == "done") outcomes[it->second] = s.column_int(2) != 0 ? 1 : 0;
        }
      }
      const BoundaryEstimate e = estimate_boundary(spec, st->design, outcomes);
      int done = 0;
      for (const auto& sl : e.slices) done += sl.done;
      std::ostringstream os;
      os << "adaptive round " << st->round << ": " << st->design.size() << " of " << spec.adaptive.budget
         << " runs, slices at target " << done << "/" << e.slices.size() << ", widest band +-"
         << format_double(e.worst_half_width);
      if (spec.adaptive.wilson_half_width > 0) os << ", worst Wilson +-" << format_double(e.worst_wilson);
      progress << os.str() << "\n" << std::flush;
      if (e.target_met) {
        finished = true;
        return {};
      }
      if (st->design.size() >= limit) return {};
      fresh = next_round(spec, st->design, outcomes, st->round + 1);
      if (fresh.empty()) {
        finished = true;  // the budget is spent
        return {};
      }
      ++st->round;
    }
    std::vector<PlannedRun> runs;
    for (const auto& d : fresh) {
      st->design.push_back(d);
      runs.push_back(plan_design_run(spec, d));
    }
    key_runs(plan, engine, runs, std::max(1, opts.threads));
    adopt(db, runs);
    for (const auto& r : runs) st->keys.push_back(r.key);
    // This invocation's slice: --max-runs caps the design's run index; --shard slices round 0.
    std::vector<PlannedRun> mine;
    for (auto& r : runs) {
      if (r.run_index >= limit) continue;
      if (st->round == 0 && r.run_index % opts.shard.count != opts.shard.index) continue;
      mine.push_back(std::move(r));
    }
    return mine;
  };
}

}  // namespace

SweepOutcome run_sweep(const SweepOptions& opts, const Engine& engine, const CodeVersion& code,
                       const std::atomic<int>& stop, std::ostream& progress) {
  // 1. Everything that can be wrong with the input is found here, before any run starts.
  const SweepSpec spec = load_sweep_file(opts.sweep_path);
  const bool adaptive = spec.sampler == SamplerKind::Adaptive;
  const auto selected = adaptive ? std::vector<std::uint64_t>{} : select_runs(spec.run_count(), opts.max_runs, opts.shard);
  // design = true: the runs are keyed once their designs are applied (design_runs()).
  SweepPlan plan = make_plan(spec, code.id(), engine, selected, std::max(1, opts.threads), !spec.design);
  const std::vector<std::string> digests =
      spec.design ? design_digests(plan, engine, std::max(1, opts.threads)) : std::vector<std::string>{};
  NextRound next = adaptive ? adaptive_rounds(opts, engine, plan, progress)
                            : NextRound([&plan, once = std::make_shared<bool>(false)](Db& db, bool& finished,
                                                                                       const AdoptKeys& adopt) {
                                finished = true;
                                if (*once) return std::vector<PlannedRun>{};
                                *once = true;
                                std::vector<PlannedRun> runs = plan.runs;
                                adopt(db, runs);
                                return runs;
                              });
  param_columns(spec);  // two varied keys for one p_* column are refused here

  // One writer at a time: the lock is taken before the database is opened (or created).
  WriterLock lock(opts.db_path, opts.command_line.empty() ? "hexclimb sweep " + opts.sweep_path : opts.command_line,
                  progress);
  Db db = open_store_for_writing(opts.db_path, &progress);
  SweepOutcome out;
  out.planned = plan.runs.size();
  try {
    sweep_into(opts, engine, code, stop, progress, spec, plan, digests, db, lock, out, next);
  } catch (const std::exception& e) {
    const std::string what = e.what();
    // The execution ends as interrupted, with the reason (best effort: the disk may still be
    // full; a row left 'running' is closed as stale by the next writer).
    if (out.execution > 0) {
      const std::string reason = what.find("disk is full") != std::string::npos ? "disk full: " + what.substr(0, 300)
                                 : what.find("lost its lock") != std::string::npos ? "lost the writer lock: " + what.substr(0, 300)
                                 : "error: " + what.substr(0, 300);
      try {
        end_execution(db, out.execution, utc_now(), std::int64_t(out.executed), "interrupted", reason);
      } catch (const std::exception&) {
      }
    }
    // A database failure (disk full, I/O error) part-way: say what is safely stored and how to go on.
    if (!dynamic_cast<const InputError*>(&e) || what.find(": SQLite: ") == std::string::npos) throw;
    const std::uint64_t stored = out.skipped + out.executed - out.aborted;
    std::string msg = what + "\nthe sweep stopped: " + std::to_string(stored) + " of " + std::to_string(out.planned) +
                      " planned runs are safely stored in " + opts.db_path +
                      " (each run is committed whole; the batch being written was rolled back and is run again on "
                      "resume).\n  ";
    msg += what.find("disk is full") != std::string::npos
               ? "Free space on the disk holding " + opts.db_path + " (or move the database), then resume with:\n    "
               : "Fix the cause above, then resume with:\n    ";
    msg += opts.command_line.empty() ? "the same hexclimb sweep command" : opts.command_line;
    throw InputError(msg);
  }
  return out;
}

namespace {

void sweep_into(const SweepOptions& opts, const Engine& engine, const CodeVersion& code, const std::atomic<int>& stop,
                std::ostream& progress, const SweepSpec& spec, SweepPlan& plan, const std::vector<std::string>& digests,
                Db& db, WriterLock& lock, SweepOutcome& out, const NextRound& next_round) {

  // 2. Which sweep: resume the latest of this name if nothing differs, else refuse (or --force-new).
  std::optional<SweepRow> stored = latest_sweep_named(db, spec.name);
  if (stored && !opts.force_new) check_resume(*stored, plan, code);
  if (stored && !opts.force_new) {
    out.sweep_id = stored->id;
  } else {
    SweepRow row;
    row.name = spec.name;
    row.sweep_path = opts.sweep_path;
    row.base_dir = std::filesystem::absolute(opts.sweep_path).parent_path().lexically_normal().string();
    row.sweep_text = spec.text;
    row.sweep_hash = sha1_hex(spec.text);
    row.scenario = spec.scenario;
    row.scenario_hash = plan.scenario_sha1;
    stamp_code_version(row, code);
    row.host = host_name();
    row.threads = opts.threads;
    row.total_runs = std::int64_t(spec.run_count());
    row.created_at = utc_now();
    Db::Tx tx(db);  // a reader never sees a sweep without its parameter rows and columns
    out.sweep_id = insert_sweep(db, row);
    insert_sweep_params(db, out.sweep_id, sweep_params_of(spec, plan.base_params));
    ensure_param_columns(db, spec);
    tx.commit();
  }

  ExecutionRow ex;
  ex.sweep = out.sweep_id;
  ex.started_at = utc_now();
  ex.host = host_name();
  ex.threads = opts.threads;
  ex.shard = std::to_string(opts.shard.index) + "/" + std::to_string(opts.shard.count);
  ex.max_runs = opts.max_runs ? std::optional<std::int64_t>(std::int64_t(*opts.max_runs)) : std::nullopt;
  ex.planned = std::int64_t(plan.runs.size());
  ex.command = opts.command_line;
  close_stale_executions(db, progress);  // rows left 'running' by a killed writer (this one holds the lock)
  const std::int64_t execution = begin_execution(db, ex);
  out.execution = execution;
  auto signal_name = [&] {
    const int sig = stop.load();
    return sig == SIGINT ? std::string("SIGINT") : sig == SIGTERM ? std::string("SIGTERM") : "signal " + std::to_string(sig);
  };
  // 2b. design = true: the geometries' designs before the first run (no run is keyed before).
  if (spec.design && !design_runs(opts, engine, stop, progress, plan, digests, db, lock, out.sweep_id)) {
    out.interrupted = true;
    end_execution(db, execution, utc_now(), 0, "interrupted", signal_name() + " while designing");
    out.execution = 0;
    return;
  }
  out.planned = 0;
  bool finished = false;
  const auto t0 = Clock::now();

  auto print_progress = [&](bool final_line) {
    const double el = seconds_since(t0);
    const double per_min = el > 0 ? 60.0 * double(out.executed) / el : 0;
    const std::uint64_t done = out.skipped + out.executed;
    const double eta_s = per_min > 0 ? 60.0 * double(out.planned - done) / per_min : -1;
    std::ostringstream os;
    os << "sweep " << spec.name << ": " << done << "/" << out.planned << " runs, " << std::fixed << std::setprecision(1)
       << per_min << " runs/min, ETA " << (done == out.planned ? "0s" : format_duration(eta_s)) << ", success "
       << out.successes;
    if (!out.failures_by_mode.empty()) {
      os << ", failures";
      for (const auto& [m, n] : out.failures_by_mode) os << " " << (m.empty() ? "?" : m) << ":" << n;
    }
    if (out.aborted) os << ", aborted " << out.aborted;
    if (opts.progress_tty) progress << "\r\033[K" << os.str() << (final_line ? "\n" : "") << std::flush;
    else progress << os.str() << "\n" << std::flush;
  };

  for (;;) {  // one round per pass (a plain sweep: one)
  // 3. Resume: the round's runs that are stored (a stored run keyed otherwise taken as the planned
  // run of the same parameters: adopt_rekeyed_runs()) ...
  const std::vector<PlannedRun> round_runs = next_round(db, finished, [&](Db& d, std::vector<PlannedRun>& runs) {
    if (stored && !opts.force_new) adopt_rekeyed_runs(d, *stored, runs, progress);
  });
  if (round_runs.empty()) break;
  out.planned += round_runs.size();
  // ... as done (or error, unless --retry-errors) are skipped.
  const auto outcomes = stored_outcomes(db);
  std::vector<std::size_t> pending;
  std::vector<std::pair<std::uint64_t, std::string>> kept;
  for (std::size_t i = 0; i < round_runs.size(); ++i) {
    auto it = outcomes.find(round_runs[i].key);
    const bool keep = it != outcomes.end() &&
                      (it->second.status == "done" || (it->second.status == "error" && !opts.retry_errors));
    if (!keep) {
      pending.push_back(i);
      continue;
    }
    kept.emplace_back(round_runs[i].run_index, round_runs[i].key);
    ++out.skipped;
    if (it->second.success) ++out.successes;
    else ++out.failures_by_mode[it->second.failure_mode];
    if (it->second.status == "error") ++out.errors;
  }
  add_memberships(db, out.sweep_id, kept);

  // 4. Workers (OpenMP) produce records; one writer thread commits them in batches.
  std::mutex mu;
  std::condition_variable cv;
  std::deque<RunRecord> queue;
  bool workers_done = false;
  std::atomic<bool> writer_failed{false};
  std::exception_ptr writer_error;

  std::thread writer([&] {
    try {
      // db_write_s: wall time of the writer's database work (its statements are prepared
      // once, here, and the batches' transactions); db_write_cpu_s: the CPU time it used.
      const auto tw0 = Clock::now();
      const double cw0 = thread_cpu_s();
      RunWriter w(db, out.sweep_id);
      out.db_write_s += seconds_since(tw0);
      out.db_write_cpu_s += thread_cpu_s() - cw0;
      auto last_commit = Clock::now();
      auto last_progress = Clock::now();
      const double progress_period_s = opts.progress_tty ? 0.5 : opts.progress_interval_s;
      for (;;) {
        std::vector<RunRecord> batch;
        bool finished;
        {
          std::unique_lock lk(mu);
          cv.wait_for(lk, std::chrono::milliseconds(100),
                      [&] { return workers_done || queue.size() >= opts.batch_rows; });
          finished = workers_done;
          if (finished || queue.size() >= opts.batch_rows || seconds_since(last_commit) >= opts.batch_interval_s) {
            batch.assign(std::make_move_iterator(queue.begin()), std::make_move_iterator(queue.end()));
            queue.clear();
          }
        }
        if (!batch.empty()) {
          const auto tw = Clock::now();
          const double cw = thread_cpu_s();
          lock.check();  // a writer whose lock was taken over commits nothing more
          w.write(batch, utc_now());
          out.db_write_s += seconds_since(tw);
          out.db_write_cpu_s += thread_cpu_s() - cw;
          last_commit = Clock::now();
          for (const auto& r : batch) {
            ++out.executed;
            if (r.status == RunStatus::Aborted) { ++out.aborted; continue; }
            if (r.status == RunStatus::Error) ++out.errors;
            if (r.success) ++out.successes;
            else ++out.failures_by_mode[r.failure_mode];
          }
        }
        if (seconds_since(last_progress) >= progress_period_s) {
          print_progress(false);
          last_progress = Clock::now();
        }
        if (finished && batch.empty()) break;
      }
    } catch (...) {
      writer_error = std::current_exception();
      writer_failed = true;
    }
  });

  const long n = long(pending.size());
  const int threads = std::max(1, opts.threads);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (long i = 0; i < n; ++i) {
    if (stop.load() != 0 || writer_failed.load()) continue;
    const PlannedRun& run = round_runs[pending[std::size_t(i)]];
    RunRecord rec = execute_run(engine, plan.scenario_path, spec.scenario, run, opts.wall_limit_s);
    {
      std::lock_guard lk(mu);
      queue.push_back(std::move(rec));
    }
    cv.notify_one();
  }
  {
    std::lock_guard lk(mu);
    workers_done = true;
  }
  cv.notify_one();
  writer.join();
  out.wall_s = seconds_since(t0);
  if (writer_error) std::rethrow_exception(writer_error);
  out.interrupted = stop.load() != 0 && out.skipped + out.executed < out.planned;
  if (out.interrupted || out.aborted > 0) {  // a later round needs every outcome of this one
    finished = false;
    break;
  }
  if (spec.sampler == SamplerKind::Adaptive) print_progress(false);
  }  // rounds

  out.wall_s = seconds_since(t0);
  print_progress(true);
  const bool complete = !out.interrupted && out.aborted == 0 && finished;
  end_execution(db, execution, utc_now(), std::int64_t(out.executed),
                out.interrupted ? "interrupted" : out.aborted ? "aborted-runs" : "complete",
                out.interrupted ? signal_name()
                : out.aborted   ? std::to_string(out.aborted) + " run(s) over the wall-clock limit"
                                : "");
  out.execution = 0;
  if (complete) mark_sweep_finished(db, out.sweep_id, utc_now());
}

}  // namespace

}  // namespace hexclimb::runner
