#include "experiments/cli/commands.hpp"

namespace hexclimb::cli {
// `hexclimb report` registers here.
void register_report_commands(CLI::App&, int&) {}
}  // namespace hexclimb::cli
