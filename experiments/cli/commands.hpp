#pragma once
// Each group of subcommands registers itself on the application.
// A subcommand's callback stores its exit status in `exit_code`.
#include <CLI/CLI.hpp>

namespace hexclimb::cli {

void register_sim_commands(CLI::App& app, int& exit_code);     // sim, params (sim_commands.cpp)
void register_runner_commands(CLI::App& app, int& exit_code);  // sweep, query, verify, replay, merge (runner_commands.cpp)
void register_report_commands(CLI::App& app, int& exit_code);  // report (report_commands.cpp)

}  // namespace hexclimb::cli
