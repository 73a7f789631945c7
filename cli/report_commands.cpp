// hexclimb report
#include <iomanip>
#include <iostream>

#include "analysis/report.hpp"
#include "core/sim/params.hpp"
#include "cli/commands.hpp"
#include "experiments/runner/store.hpp"

namespace hexclimb::cli {

void register_report_commands(CLI::App& app, int& exit_code) {
  struct Opts {
    std::string db, sweep, sweep_b, x, y, out, base_dir;
    std::vector<std::string> compare;
    int min_runs = analysis::kDefaultMinRuns;
    int views = analysis::kDefaultViews;
    bool check = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("report",
                               "write an offline HTML feasibility report (DIR/index.html) of a sweep, or compare two");
  c->add_option("--db", o->db, "result database written by `hexclimb sweep`");
  c->add_option("--sweep", o->sweep, "sweep name or id (default: the latest sweep); with --compare: sweep of A");
  c->add_option("--sweep-b", o->sweep_b, "with --compare: sweep name or id in B (default: the latest)");
  c->add_option("--x", o->x, "parameter key of the map's x axis (default: the first varied key)");
  c->add_option("--y", o->y, "parameter key of the map's y axis (default: the second varied key)");
  c->add_option("--out", o->out, "output directory (default: results/<sweep>/report)");
  c->add_option("--min-runs", o->min_runs, "cells with fewer counted runs are hatched (default 3)");
  c->add_option("--views", o->views, "pre-render up to N linked runs' 3-D views into DIR/views (default " +
                                         std::to_string(analysis::kDefaultViews) + "; 0: none, the page gives the "
                                         "replay --view commands)");
  c->add_option("--base-dir", o->base_dir, "directory the sweep file was in, if the stored one is not valid here "
                                           "(to re-simulate the views)");
  c->add_option("--compare", o->compare, "A.sqlite B.sqlite: difference of success rates B − A per cell "
                                         "(the same file twice with --sweep/--sweep-b compares two sweeps in it)")
      ->expected(2);
  c->add_flag("--check", o->check, "check every page of the database(s) first (PRAGMA quick_check; reads the whole file)");
  c->callback([o, &exit_code] {
    std::filesystem::path out;
    if (!o->compare.empty()) {
      if (!o->db.empty()) throw InputError("report: give either --db FILE or --compare A.sqlite B.sqlite, not both");
      analysis::CompareOptions opt{o->compare[0], o->compare[1], o->sweep, o->sweep_b, o->x, o->y, o->out, o->min_runs};
      opt.check = o->check;
      out = analysis::write_compare(opt);
    } else {
      if (o->db.empty()) throw InputError("report: --db FILE is required (or --compare A.sqlite B.sqlite)");
      if (!o->sweep_b.empty()) throw InputError("report: --sweep-b only applies with --compare");
      {
        runner::Db db = runner::open_store_read_only(o->db);
        for (const auto& n : runner::stale_executions(db)) std::cerr << "note: " << n << "\n";
      }
      analysis::ReportOptions opt{o->db, o->sweep, o->x, o->y, o->out, o->min_runs, o->views, o->base_dir};
      opt.check = o->check;
      analysis::ReportWritten w;
      out = analysis::write_report(opt, &w);
      std::cerr << "report: " << w.views << " view(s) in " << (out.parent_path() / "views").string() << " ("
                << std::fixed << std::setprecision(2) << double(w.view_bytes) / 1e6 << " MB, re-simulated and written in "
                << std::setprecision(1) << w.view_s << " s)";
      if (w.views_not_reproduced) std::cerr << "; " << w.views_not_reproduced << " do NOT reproduce the stored run";
      if (w.views_failed) std::cerr << "; " << w.views_failed << " could not be re-simulated";
      std::cerr << "\n";
    }
    std::cout << "report: " << out.string() << "\n";
    exit_code = 0;
  });
}

}  // namespace hexclimb::cli
