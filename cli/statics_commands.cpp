// hexclimb statics
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "experiments/run.hpp"

namespace hexclimb::cli {

std::string friction_text(double mu) {
  if (std::isnan(mu)) return "-";
  if (std::isinf(mu)) return "inf";
  std::ostringstream o;
  o << std::fixed << std::setprecision(4) << mu;
  return o.str();
}

const char* statics_meaning() {
  return "mu* = the least friction at which a programmed stance can stand still, with the best force distribution\n"
         "the LP can pick (the servo does not get to choose one): a LOWER BOUND on the friction the robot needs.\n"
         "Friction pyramid of 32 sides inscribed in the cone (overstates mu* by at most 0.48 %), mu* on a 1e-4 lattice;\n"
         "drive torques within their U_max (derated drives included); no dynamics.\n";
}

void register_statics_commands(CLI::App& app, int& exit_code) {
  struct Opts {
    std::string scenario;
    std::vector<std::string> sets;
    double sample_s = 0.01;
    std::string csv;
    double torque_share = 1.0;
  };
  auto opts = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "statics",
      "the least friction each programmed stance needs (SPEC §9): per stage the largest mu*, when, the standing feet "
      "and the binding constraints (no dynamics)");
  cmd->add_option("scenario", opts->scenario, "scenario TOML file")->required();
  cmd->add_option("--set", opts->sets, "override a parameter: key=value (repeatable)");
  cmd->add_option("--sample-s", opts->sample_s, "sampling period of the programme [s]");
  cmd->add_option("--torque-share", opts->torque_share,
                  "every drive's U_max scaled by this share (0, 1]: what stance presses designed at "
                  "control.stance_press_share leave to the force distribution");
  cmd->add_option("--csv", opts->csv, "write mu* of every sample (t_s, stage, min_friction, standing, reason) to this CSV");
  cmd->callback([opts, &exit_code] {
    const ProgrammeStatics st = statics_scenario(opts->scenario, opts->sets, opts->sample_s, opts->csv, opts->torque_share);
    std::cout << statics_meaning();
    if (opts->torque_share != 1.0) std::cout << "Every U_max scaled by --torque-share " << format_double(opts->torque_share) << ".\n";
    std::cout << "\n";
    std::size_t wname = 5;
    for (const auto& s : st.stages) wname = std::max(wname, s.name.size());
    std::cout << std::left << std::setw(4) << "#" << std::setw(wname + 2) << "stage" << std::right << std::setw(8) << "t0"
              << std::setw(8) << "t1" << std::setw(9) << "samples" << std::setw(9) << "mu*" << std::setw(9) << "at"
              << "  " << std::left << std::setw(13) << "standing" << "binding\n";
    for (std::size_t k = 0; k < st.stages.size(); ++k) {
      const StageStatics& s = st.stages[k];
      std::cout << std::left << std::setw(4) << k << std::setw(wname + 2) << s.name << std::right << std::fixed
                << std::setprecision(2) << std::setw(8) << s.t0 << std::setw(8) << s.t1 << std::setw(9) << s.samples
                << std::setw(9) << friction_text(s.min_friction) << std::setw(9)
                << (std::isfinite(s.time_s) ? [&] { std::ostringstream o; o << std::fixed << std::setprecision(2) << s.time_s; return o.str(); }() : std::string("-"))
                << "  " << std::left << std::setw(13) << s.standing << s.binding << std::defaultfloat << "\n";
    }
    std::cout << "\nstatic bound of the programme: mu* = " << friction_text(st.min_friction) << "  (" << st.reason << ")\n"
              << "(" << st.lps << " LPs by Clp, " << st.certified << " answered by the previous basis)\n";
    exit_code = 0;
  });
}

}  // namespace hexclimb::cli
