#pragma once
// Scenario loading: TOML file + overrides → resolved ParamSet → immutable Model.
//
// Order of application: the robot file (`robot_file`, default "../robot.toml"
// relative to the scenario), then the scenario file, then `--set` overrides.
// `contact.friction`, when set, overrides every per-surface friction
// (`contact.friction_<surface>` and `obstacles.<name>.friction_*`).
#include <string>
#include <vector>

#include "core/sim/model.hpp"
#include "core/sim/params.hpp"

namespace hexclimb {

struct ManoeuvreDef {
  std::string name;
  void (*declare)(ParamSet&);                   ///< its own keys (incl. per-surface friction)
  void (*build)(const ParamSet&, Model*);       ///< obstacles, programme, goal
  /// After the files and the overrides, before the model is read: defaults that depend on other
  /// keys, set where neither file nor override gave the key (a ledge variant's step), so that the
  /// run's stored parameters hold the values it ran with.  May be null.
  void (*resolve)(ParamSet&) = nullptr;
};

/// All manoeuvres known to this build.
const std::vector<ManoeuvreDef>& manoeuvres();

struct LoadedScenario {
  std::string path;
  std::string manoeuvre;
  ParamSet params;
  Model model;
};

/// @throws InputError naming the file and key for any bad input.
LoadedScenario load_scenario(const std::string& path, const std::vector<std::string>& overrides);

/// The resolved parameters alone (files, overrides, derived defaults), without building the
/// model: what a run's keys are, cheaply.  @throws InputError as load_scenario.
struct ScenarioKeys {
  std::string manoeuvre;
  ParamSet params;
};
ScenarioKeys load_params(const std::string& path, const std::vector<std::string>& overrides);

/// Extra obstacles declared by [obstacles.NAME] tables, appended to the model.
void add_declared_obstacles(const ParamSet& p, std::vector<Obstacle>* out);

}  // namespace hexclimb
