// hexclimb — batch experiments with a six-legged robot climbing by dry friction.
#include <exception>
#include <iostream>

#include "core/sim/params.hpp"
#include "cli/commands.hpp"
#include "hexclimb/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hexclimb: dynamic simulation, sweeps and feasibility reports for a climbing hexapod"};
  app.set_version_flag("--version", std::string("hexclimb ") + hexclimb::build::version + " (" +
                                        hexclimb::build::git_commit + ")");
  app.require_subcommand(1);
  int exit_code = 0;
  hexclimb::cli::register_sim_commands(app, exit_code);
  hexclimb::cli::register_runner_commands(app, exit_code);
  hexclimb::cli::register_report_commands(app, exit_code);
  hexclimb::cli::register_statics_commands(app, exit_code);
  hexclimb::cli::register_margin_commands(app, exit_code);
  hexclimb::cli::register_design_commands(app, exit_code);
  hexclimb::cli::register_balance_commands(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const hexclimb::InputError& e) {
    std::cerr << "hexclimb: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hexclimb: internal error: " << e.what() << "\n";
    return 3;
  }
  return exit_code;
}
