#include "experiments/cli/commands.hpp"

namespace hexclimb::cli {
// The sweep runner's commands (sweep, query, verify, replay, merge) register here.
void register_runner_commands(CLI::App&, int&) {}
}  // namespace hexclimb::cli
