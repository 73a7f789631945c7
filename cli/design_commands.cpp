// hexclimb design: a programme designed for the obstacle in the scenario (experiments/design/design.hpp).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli/commands.hpp"
#include "experiments/design/design.hpp"

namespace hexclimb::cli {

void register_design_commands(CLI::App& app, int& exit_code) {
  struct Opts {
    std::string scenario;
    std::vector<std::string> sets;
    DesignOptions design;
    std::string out;
    bool force = false, quiet = false, digest_only = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "design",
      "design the scenario's programme for its obstacle: search the manoeuvre's free keys (footholds, body path) for the "
      "geometry, judged by the dry run (clean: reach, joint stops, 10 mm clearance, feet on their surfaces, no IK jump) "
      "and the least static bound mu* at the presses' torque share; writes a design (a [set] overlay and its figures) "
      "that `sim --design` and sweeps with `design = true` use");
  cmd->add_option("scenario", o->scenario, "scenario TOML file")->required();
  cmd->add_option("--set", o->sets, "override a parameter: key=value (repeatable); a free key given here is pinned, not searched");
  cmd->add_option("--budget", o->design.budget, "candidate evaluations (default 240)");
  cmd->add_option("--seed", o->design.seed, "seed of the search (default 1)");
  cmd->add_option("--torque-share", o->design.torque_share,
                  "every drive's U_max scaled by this in the statics (default: control.stance_press_share)");
  cmd->add_option("-j,--threads", o->design.threads, "threads (default: all cores); the design is the same for any count");
  cmd->add_option("--sample", o->design.sample_s, "dry-run and statics sampling period [s] (default 0.02)");
  cmd->add_option("--out", o->out, "also write the design file here");
  cmd->add_flag("--force", o->force, "design again even if a design of this geometry is stored");
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->add_flag("--digest", o->digest_only, "print the geometry's design digest and whether a design is stored, and stop");
  cmd->callback([o, &exit_code] {
    const std::string digest = design_digest(o->scenario, o->sets, o->design.torque_share);
    std::string path;
    std::optional<Design> stored = find_design(o->scenario, digest, &path);
    if (o->digest_only) {
      std::cout << digest << (stored ? "  stored: " + path + " (" + stored->status + ")" : "  no stored design") << "\n";
      exit_code = 0;
      return;
    }
    Design d;
    if (stored && !o->force) {
      std::cerr << "a design of this geometry is stored: " << path << " (--force designs again)\n";
      d = *stored;
    } else {
      DesignOptions opt = o->design;
      opt.progress = !o->quiet;
      opt.journal = (std::filesystem::path(design_cache_dir()) / (digest + ".journal")).string();
      d = design_programme(o->scenario, o->sets, opt);
      path = store_design(d);
      std::cerr << "designed in " << d.wall_s << " s (" << d.evaluations << " candidates): " << path << "\n";
    }
    if (!o->out.empty()) {
      std::ofstream f(o->out);
      if (!f) throw InputError("--out: cannot write '" + o->out + "'");
      f << d.toml();
    }
    std::cout << d.toml();
    exit_code = 0;
  });
}

}  // namespace hexclimb::cli
