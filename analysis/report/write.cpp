// Writing the report: its directory, the pre-rendered views (re-simulated as `replay
// --view` does), index.html replaced atomically, all read in one snapshot of the database;
// and the comparison page.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cctype>
#include <chrono>
#include <cstring>
#include <fstream>
#include <set>

#include "analysis/margin_report.hpp"
#include "analysis/report/internal.hpp"
#include "experiments/runner/code_version.hpp"
#include "experiments/runner/record.hpp"
#include "analysis/view_replay.hpp"

namespace hexclimb::analysis {

using namespace report_detail;

namespace {

std::string generator_text() {
  const runner::CodeVersion v = runner::this_code_version();
  return "hexclimb report " + v.hexclimb_version + " (code version " + v.id() + ")";
}

// index.html is replaced atomically: the page is written to a temporary file of this
// process (index.html.tmp.<host>.<pid>), synced, then renamed over index.html, so a report
// killed part-way (or two reports into one directory) never leaves a half-written page in
// place.  Temporary files left by killed reports of this host are removed.
void write_file(const fs::path& dir, const std::string& html, fs::path* out) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the output directory (" + ec.message() + ")");
  const std::string host = runner::host_name(), prefix = "index.html.tmp." + host + ".";
  const fs::path file = dir / "index.html", tmp = dir / (prefix + std::to_string(::getpid()));
  {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) throw InputError(tmp.string() + ": cannot write the report (" + std::strerror(errno) + ")");
    std::size_t at = 0;
    while (at < html.size()) {
      const ssize_t n = ::write(fd, html.data() + at, std::min<std::size_t>(html.size() - at, 1 << 16));
      if (n <= 0) {
        const int err = errno;
        ::close(fd);
        fs::remove(tmp, ec);
        throw InputError(tmp.string() + ": write failed (" + std::strerror(err) + "); " + file.string() +
                         " is left as it was");
      }
      at += std::size_t(n);
    }
    const bool synced = ::fsync(fd) == 0;
    const int err = errno;
    ::close(fd);
    if (!synced) {
      fs::remove(tmp, ec);
      throw InputError(tmp.string() + ": write failed (" + std::strerror(err) + "); " + file.string() + " is left as it was");
    }
  }
  fs::rename(tmp, file, ec);
  if (ec) throw InputError(file.string() + ": cannot write the report (" + ec.message() + ")");
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
    if (pid > 0 && end && *end == 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove(e.path(), ec);
  }
  *out = file;
}

/// One read transaction: every query of a report sees the same snapshot of the
/// database, also while a sweep is writing it (WAL), so the map's counts and the
/// per-cell aggregates agree.
class ReadSnapshot {
 public:
  explicit ReadSnapshot(runner::Db& db) : db_(db) { db_.exec("BEGIN"); }
  ~ReadSnapshot() {
    try {
      db_.exec("COMMIT");
    } catch (...) {
    }
  }
  ReadSnapshot(const ReadSnapshot&) = delete;
  ReadSnapshot& operator=(const ReadSnapshot&) = delete;

 private:
  runner::Db& db_;
};

FeasibilityTable table_for(runner::Db& db, const SweepData& d, const std::string& x, const std::string& y) {
  if (x == y) throw InputError("report: --x and --y are the same key '" + x + "'");
  return feasibility(db, d.sweep.id, x, y);
}

std::pair<std::string, std::string> axes_for(const SweepData& d, const std::string& x, const std::string& y) {
  if (x.empty() != y.empty()) throw InputError("report: give both --x and --y, or neither");
  if (!x.empty()) return {x, y};
  auto def = default_axes(d.varied);
  if (!def) return {"", ""};
  return *def;
}

}  // namespace

namespace {

bool is_view_file_name(const std::string& name) {  // KEY.html, KEY a run key (40 hex digits)
  if (name.size() != 45 || name.compare(40, 5, ".html") != 0) return false;
  return std::all_of(name.begin(), name.begin() + 40, [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
}

/// Re-simulates and writes the views of `links.render` into DIR/views (as `replay --view`),
/// recording each in in.views; removes view files of earlier reports that are not linked now.
void write_views(runner::Db& db, const ViewLinks& links, const std::string& base_dir, const fs::path& dir,
                 ReportInput& in, ReportWritten& w) {
  const fs::path vdir = dir / "views";
  std::set<std::string> keep;
  const auto t0 = std::chrono::steady_clock::now();
  if (!links.render.empty()) {
    std::error_code ec;
    fs::create_directories(vdir, ec);
    if (ec) throw InputError(vdir.string() + ": cannot create the views directory (" + ec.message() + ")");
    // One copy of three.js that every view of the folder loads (0.85 MB, not once per view).
    const std::string libs = analysis::shared_view_script();
    const fs::path lib = vdir / analysis::kSharedViewScript, tmp = lib.string() + ".tmp";
    {
      std::ofstream f(tmp, std::ios::binary);
      f << libs;
      if (!f) throw InputError(lib.string() + ": cannot write the views' shared three.js");
    }
    fs::rename(tmp, lib, ec);
    if (ec) throw InputError(lib.string() + ": cannot write the views' shared three.js (" + ec.message() + ")");
    w.view_bytes += libs.size();
  }
  for (int i : links.render) {
    const std::string& key = in.data.runs[std::size_t(i)].key;
    const std::string name = key + ".html";
    RenderedView v;
    try {
      const StoredRunView sv =
          write_stored_run_view(db, key, base_dir, vdir / name, analysis::kDefaultViewHz, analysis::kSharedViewScript);
      v.file = "views/" + name;
      v.bytes = sv.written.bytes;
      v.reproduces = sv.mismatches.empty();
      v.note = mismatch_warning(key, sv.mismatches);
      keep.insert(name);
      ++w.views;
      w.view_bytes += v.bytes;
      if (!v.reproduces) ++w.views_not_reproduced;
    } catch (const InputError& e) {
      v.note = std::string("could not be re-simulated here: ") + e.what();
      ++w.views_failed;
    }
    in.views[key] = std::move(v);
  }
  std::error_code ec;
  if (fs::is_directory(vdir, ec))
    for (const auto& e : fs::directory_iterator(vdir, ec)) {
      const std::string name = e.path().filename().string();
      if (is_view_file_name(name) && !keep.count(name)) fs::remove(e.path(), ec);
    }
  if (keep.empty()) fs::remove(vdir / analysis::kSharedViewScript, ec);  // no view left to share it
  w.view_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

fs::path write_report(const ReportOptions& opt, ReportWritten* written) {
  if (opt.min_runs < 1) throw InputError("report: --min-runs must be at least 1 (got " + std::to_string(opt.min_runs) + ")");
  if (opt.views < 0) throw InputError("report: --views must be 0 or more (got " + std::to_string(opt.views) + ")");
  runner::Db db = runner::open_store_read_only(opt.db_path);  // checks the file's header and size
  if (opt.check) db.require_intact();
  std::optional<ReadSnapshot> snapshot(std::in_place, db);
  const runner::SweepRow sweep = select_sweep(db, opt.sweep);
  ReportInput in;
  in.data = load_sweep_data(db, sweep);
  const auto [x, y] = axes_for(in.data, opt.x_key, opt.y_key);
  if (!x.empty()) in.table = table_for(db, in.data, x, y);
  in.view_limit = opt.views;
  const ViewLinks links = choose_view_links(in.data, in.table, in.view_limit);
  // The per-stage chart: the boundary run, else the first run with per-stage statics.
  if (links.boundary >= 0) {
    in.stage_statics_key = in.data.runs[std::size_t(links.boundary)].key;
    in.stage_statics = load_stage_statics(db, in.stage_statics_key);
  }
  if (in.stage_statics.empty() &&
      !db.rows("SELECT 1 FROM sqlite_master WHERE type IN ('table', 'view') AND name = 'stage_statics'").empty()) {
    const auto first = db.rows("SELECT m.key FROM sweep_runs m WHERE m.sweep = ?1 AND EXISTS (SELECT 1 FROM "
                               "stage_statics s WHERE s.key = m.key) ORDER BY m.run_index LIMIT 1",
                               {sweep.id});
    in.stage_statics_key = first.empty() ? "" : as_text(first[0][0]);
    if (!first.empty()) in.stage_statics = load_stage_statics(db, in.stage_statics_key);
  }
  in.margins_html = margins_section(db, in.data, x, y);
  snapshot.reset();
  in.min_runs = opt.min_runs;
  in.generated_at = runner::utc_now();
  in.generator = generator_text();
  const fs::path dir = opt.out_dir.empty() ? fs::path("results") / sweep.name / "report" : fs::path(opt.out_dir);
  in.views_dir = (dir / "views").string();
  ReportWritten w;
  write_views(db, links, opt.base_dir, dir, in, w);
  write_file(dir, render_report_html(in), &w.index);
  if (written) *written = w;
  return w.index;
}

fs::path write_compare(const CompareOptions& opt) {
  if (opt.min_runs < 1) throw InputError("report: --min-runs must be at least 1 (got " + std::to_string(opt.min_runs) + ")");
  runner::Db da = runner::open_store_read_only(opt.db_a);
  runner::Db db = runner::open_store_read_only(opt.db_b);
  if (opt.check) {
    da.require_intact();
    if (opt.db_b != opt.db_a) db.require_intact();
  }
  ReadSnapshot snap_a(da), snap_b(db);
  CompareInput in;
  in.a = load_sweep_data(da, select_sweep(da, opt.sweep_a));
  in.b = load_sweep_data(db, select_sweep(db, opt.sweep_b));
  if (opt.db_a == opt.db_b && in.a.sweep.id == in.b.sweep.id)
    throw InputError("report --compare: A and B are the same sweep '" + in.a.sweep.name + "' of " + opt.db_a +
                     " (choose two with --sweep and --sweep-b)");
  const auto [x, y] = axes_for(in.a, opt.x_key, opt.y_key);
  if (x.empty())
    throw InputError("report --compare: sweep '" + in.a.sweep.name + "' varies fewer than two keys; nothing to map");
  in.ta = table_for(da, in.a, x, y);
  in.tb = table_for(db, in.b, x, y);
  in.min_runs = opt.min_runs;
  in.generated_at = runner::utc_now();
  in.generator = generator_text();
  const std::string html = render_compare_html(in);
  const fs::path dir = opt.out_dir.empty()
                           ? fs::path("results") / ("compare_" + in.a.sweep.name + "_vs_" + in.b.sweep.name) / "report"
                           : fs::path(opt.out_dir);
  fs::path out;
  write_file(dir, html, &out);
  return out;
}

}  // namespace hexclimb::analysis
