// hexclimb margin
#include <iostream>
#include <memory>
#include <thread>

#include "analysis/table.hpp"
#include "cli/commands.hpp"
#include "experiments/margin/margin.hpp"

namespace hexclimb::cli {

void register_margin_commands(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<margin::MarginOptions>();
  o->threads = int(std::max(1u, std::thread::hardware_concurrency()));
  auto* c = app.add_subcommand("margin", "robustness margins: the smallest perturbation that makes each successful "
                                         "run of a sweep fail (bisection; every evaluation a stored run)");
  c->add_option("--db", o->db_path, "result database")->required();
  c->add_option("--sweep", o->sweep, "sweep name or id whose successful runs are measured (default: the latest sweep)");
  c->add_option("--run", o->run, "one run key (or unique prefix) instead");
  c->add_option("--kind", o->kind, "friction | push | umax | noise")
      ->required()
      ->check(CLI::IsMember({"friction", "push", "umax", "noise"}));
  c->add_option("--stage", o->stage, "push: only this stage (default: every stage; a repeated name is NAME#2, NAME#3, …)");
  c->add_option("--duration", o->duration_s, "push duration in s (default 0.5), centred on the middle of the stage");
  c->add_option("--directions", o->directions, "push: 4 or 8 horizontal directions; the margin is the worst (default 4)");
  c->add_option("--class", o->drive_class, "umax: derate only the alpha, beta or gamma drives (default: every drive)");
  c->add_option("--tol", o->tol, "half-width of the final bracket (default: friction, umax 0.01 of the factor; push "
                                 "0.01 m*g; noise 0.0005 rad)")->check(CLI::PositiveNumber);
  c->add_option("--budget", o->budget, "runs per margin at most (default " + std::to_string(margin::kDefaultBudget) + ")")
      ->check(CLI::PositiveNumber);
  c->add_option("--checks", o->checks, "interior points of the final bracket evaluated to check monotonicity (default 3)");
  c->add_option("-j,--jobs", o->threads, "margins in parallel (OpenMP threads; default: all cores)")->check(CLI::PositiveNumber);
  c->add_option("--base-dir", o->base_dir, "directory the sweep file was in, if the stored one is not valid here");
  c->callback([o, &exit_code] {
    std::string cmd = "hexclimb margin --db " + o->db_path + " --kind " + o->kind;
    if (!o->sweep.empty()) cmd += " --sweep " + o->sweep;
    if (!o->run.empty()) cmd += " --run " + o->run;
    if (!o->stage.empty()) cmd += " --stage " + o->stage;
    o->command_line = cmd;
    const auto out = margin::run_margins(*o, runner::real_engine(), runner::this_code_version(), std::cerr);
    for (const auto& n : out.notes) std::cerr << "note: " << n << "\n";
    analysis::Table t{{"run", "kind", "stage", "status", "value", "tolerance", "unit", "failure", "direction_deg", "runs"}, {}};
    auto opt = [](const std::optional<double>& v) { return v ? runner::SqlValue{*v} : runner::SqlValue{}; };
    for (const auto& m : out.rows)
      t.rows.push_back({m.key.substr(0, 12), m.kind, m.stage, m.status, opt(m.value), opt(m.tolerance), m.unit,
                        m.failure_mode.empty() ? "" : m.failure_mode + " in " + m.failure_stage, opt(m.direction_deg),
                        std::int64_t(m.evaluations)});
    analysis::print_aligned(t, std::cout);
    std::cerr << "margin: sweep " << out.margin_sweep << ": " << out.margins << " margin(s), " << out.already
              << " already stored; " << out.evaluated << " run(s) simulated, " << out.reused << " found stored; "
              << out.wall_s << " s\n";
    exit_code = 0;
  });
}

}  // namespace hexclimb::cli
