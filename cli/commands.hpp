#pragma once
// Each group of subcommands registers itself on the application.
// A subcommand's callback stores its exit status in `exit_code`.
#include <CLI/CLI.hpp>

namespace hexclimb::cli {

void register_sim_commands(CLI::App& app, int& exit_code);     // sim, params (sim_commands.cpp)
void register_runner_commands(CLI::App& app, int& exit_code);  // sweep, query, verify, replay, merge (runner_commands.cpp)
void register_report_commands(CLI::App& app, int& exit_code);  // report (report_commands.cpp)
void register_statics_commands(CLI::App& app, int& exit_code); // statics (statics_commands.cpp)
void register_margin_commands(CLI::App& app, int& exit_code);  // margin (margin_commands.cpp)
void register_design_commands(CLI::App& app, int& exit_code);  // design (design_commands.cpp)
void register_balance_commands(CLI::App& app, int& exit_code); // balance (balance_commands.cpp)

/// μ* as text: 4 decimals, "inf", or "-" (no stance).
std::string friction_text(double mu);
/// What μ* means, for every place it is shown.
const char* statics_meaning();

}  // namespace hexclimb::cli
