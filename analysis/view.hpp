#pragma once
// `--view FILE.html`: one self-contained HTML page (three.js, the viewer script and the
// run's frames inlined; no network request) replaying a run in 3-D — body box, hip
// housings, thigh and shank collision capsules, feet, the scenario's obstacles, contact
// forces coloured by friction utilisation, slipping feet, the programmed body as a ghost.
// The page's self-test runs with `?selftest` (see analysis/view/viewer.js).
#include <filesystem>
#include <string>
#include <vector>

#include "core/sim/simulate.hpp"

namespace hexclimb::analysis {

inline constexpr double kDefaultViewHz = 60;  ///< frames per simulated second in a view (50–100)

struct ViewInput {
  std::string title;                 ///< e.g. "pole_climb.toml, seed 0" or "run 3f2a… of sweep s"
  std::vector<std::string> facts;    ///< lines shown under the title (outcome, command, …)
  std::string warning;               ///< shown prominently when not empty (digest mismatch)
  const Model* model = nullptr;      ///< robot and obstacles
  const SimResult* result = nullptr; ///< events, stage names, body_initial, body_final
  const std::vector<Frame>* frames = nullptr;  ///< every step (run_scenario with a ViewRun); resampled at `hz`
  double hz = kDefaultViewHz;
  /// Empty: the page is self-contained (three.js inlined, `sim --view`, `replay --view`).  Else the
  /// file name, beside the page, of the libraries it shares with the other views of a report folder
  /// (write it once with shared_view_script(); the folder stays the unit to copy).
  std::string shared_script;
};

/// The file name a report's views share their libraries under (its views/ folder).
inline constexpr const char* kSharedViewScript = "three.js";

/// three.js and its orbit controls, as one script for a report folder's views to share.
/// @throws InputError when three.js is not installed
std::string shared_view_script();

/// Directory of Debian's libjs-three (release 111): $HEXCLIMB_THREE_DIR, else /usr/share/javascript/three.
std::filesystem::path three_js_dir();

/// The page.  @throws InputError when three.js is not installed (scripts/install-deps.sh installs it)
std::string render_view_html(const ViewInput& in);

/// Writes the page atomically (FILE.tmp, then rename).  @throws InputError when FILE cannot be written
void write_view(const std::filesystem::path& file, const std::string& html);

/// Checks up front (before a long simulation) that FILE can be written: its directory exists
/// and is writable.  @throws InputError otherwise
void check_view_path(const std::filesystem::path& file);

}  // namespace hexclimb::analysis
