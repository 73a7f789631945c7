#include "core/statics/stance_press.hpp"
#include "experiments/scenario.hpp"

#include "core/sim/step_bound.hpp"
#include "experiments/design/design_space.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

namespace hexclimb {

namespace fs = std::filesystem;

void declare_walk(ParamSet&);
void build_walk(const ParamSet&, Model*);
void declare_pole_climb(ParamSet&);
void build_pole_climb(const ParamSet&, Model*);
void declare_pole_ledge(ParamSet&);
void build_pole_ledge(const ParamSet&, Model*);
void resolve_pole_ledge(ParamSet&);
void declare_corner(ParamSet&);
void build_corner(const ParamSet&, Model*);
void declare_beam(ParamSet&);
void build_beam(const ParamSet&, Model*);

const std::vector<ManoeuvreDef>& manoeuvres() {
  static const std::vector<ManoeuvreDef> all = {
      {"walk", &declare_walk, &build_walk},
      {"pole_climb", &declare_pole_climb, &build_pole_climb},
      {"pole_ledge", &declare_pole_ledge, &build_pole_ledge, &resolve_pole_ledge},
      {"corner", &declare_corner, &build_corner},
      {"beam", &declare_beam, &build_beam},
  };
  return all;
}

namespace {

std::vector<std::string> obstacle_names(const toml::table& t) {
  std::vector<std::string> names;
  if (auto obs = t["obstacles"].as_table())
    for (const auto& [k, v] : *obs) names.emplace_back(k.str());
  return names;
}

void declare_obstacle(ParamSet& p, const std::string& name) {
  const std::string k = "obstacles." + name + ".";
  p.declare({k + "kind", ParamType::String, std::string("box"), "-", 0, 0, "shape: box, cylinder or corner", false,
             {"box", "cylinder", "corner"}});
  p.declare({k + "centre", ParamType::Vec3, Vec3Value{0, 0, 0}, "m", -1e4, 1e4,
             "box: centre; cylinder: base centre; corner: foot of the edge", false, {}});
  p.declare({k + "size", ParamType::Vec3, Vec3Value{1, 1, 1}, "m", 0, 1e4,
             "box: lengths; cylinder: (radius, -, height); corner: (-, -, height)", false, {}});
  p.declare({k + "heading_deg", ParamType::Real, 0.0, "deg", -360, 360, "corner: direction its edge points to", false, {}});
  p.declare({k + "friction_top", ParamType::Real, 1.0, "-", 0, 10, "Coulomb friction on its top", false, {}});
  p.declare({k + "friction_side", ParamType::Real, 1.0, "-", 0, 10, "Coulomb friction on its sides", false, {}});
}

/// `pole.top_plan_file`: the onto-top plan in its own file, a path relative to the scenario file.  Its
/// content, not its path, enters the run's parameters (pole.top_plan; the file key is left empty), and so
/// its digest: `verify` and `replay` rebuild the same run from the stored parameters, and a changed file
/// is a changed run.  Called once for the scenario file's own keys and once after the overrides, where a
/// file named by --set replaces the scenario's plan and an inline --set pole.top_plan its file.
void resolve_plan_file(ParamSet& p, const std::string& scenario_path, const std::string& plan_before) {
  const std::string key = "pole.top_plan_file", plan_key = "pole.top_plan";
  if (!p.has(key) || !p.has(plan_key) || p.string(key).empty()) return;
  const std::string rel = p.string(key);
  if (p.string(plan_key) != plan_before)
    throw InputError(scenario_path + ": keys '" + key + "' = \"" + rel + "\" and '" + plan_key +
                     "' are both given (expected one: the plan in its file or inline)");
  const fs::path file = fs::path(rel).is_absolute() ? fs::path(rel) : fs::path(scenario_path).parent_path() / rel;
  std::ifstream in(file);
  if (!fs::is_regular_file(file) || !in)
    throw InputError(scenario_path + ": key '" + key + "' = \"" + rel + "\": plan file " + file.string() +
                     " not found (a path relative to the scenario file)");
  std::stringstream text;
  text << in.rdbuf();
  p.set(plan_key, text.str(), key);
  p.set(key, std::string(), key);
}

}  // namespace

void add_declared_obstacles(const ParamSet& p, std::vector<Obstacle>* out) {
  for (const ParamDecl& d : p.all()) {
    const std::string suffix = ".kind";
    if (d.key.rfind("obstacles.", 0) != 0 || d.key.size() < suffix.size() ||
        d.key.compare(d.key.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string base = d.key.substr(0, d.key.size() - suffix.size());
    const std::string name = base.substr(std::string("obstacles.").size());
    const std::string kind = p.string(d.key);
    const Vec3Value c = p.vec3(base + ".centre"), sz = p.vec3(base + ".size");
    Obstacle o;
    o.name = name;
    o.kind = kind == "box" ? ShapeKind::Box : kind == "cylinder" ? ShapeKind::Cylinder : ShapeKind::Corner;
    o.centre = Eigen::Vector3d(c[0], c[1], c[2]);
    o.size = Eigen::Vector3d(sz[0], sz[1], sz[2]);
    o.heading_rad = p.real(base + ".heading_deg") * M_PI / 180;
    o.friction_top = p.real(base + ".friction_top");
    o.friction_side = p.real(base + ".friction_side");
    out->push_back(o);
  }
}

namespace {
struct ScenarioParams {
  const ManoeuvreDef* def = nullptr;
  ParamSet params;
};

ScenarioParams scenario_params(const std::string& path, const std::vector<std::string>& overrides) {
  ScenarioParams out;
  if (!fs::exists(path)) throw InputError(path + ": scenario file not found");
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(path + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": malformed TOML: " + std::string(e.description()));
  }
  auto man = t["manoeuvre"].value<std::string>();
  if (!man) throw InputError(path + ": key 'manoeuvre' is missing (expected a string such as \"walk\")");
  const ManoeuvreDef* def = nullptr;
  for (const auto& m : manoeuvres())
    if (m.name == *man) def = &m;
  if (!def) {
    std::string known;
    for (const auto& m : manoeuvres()) known += (known.empty() ? "" : ", ") + m.name;
    throw InputError(path + ": key 'manoeuvre' = \"" + *man + "\" is not known (expected one of: " + known + ")");
  }
  out.def = def;
  std::string robot_file = t["robot_file"].value_or(std::string("../robot.toml"));
  const fs::path robot_path = fs::path(path).parent_path() / robot_file;

  ParamSet& p = out.params;
  declare_fields(p, RobotParams{});
  declare_fields(p, DriveSet{});
  declare_fields(p, ContactParams{});
  p.declare({"contact.friction", ParamType::Real, std::monostate{}, "-", 0, 10,
             "Coulomb friction of every surface at once (overrides the per-surface keys)", true, {}});
  declare_fields(p, SimParams{});
  declare_fields(p, OutcomeParams{});
  declare_fields(p, PerturbParams{});
  def->declare(p);
  if (design_space(def->name)) declare_design_keys(p);
  for (const auto& name : obstacle_names(t)) declare_obstacle(p, name);

  if (!fs::exists(robot_path))
    throw InputError(path + ": key 'robot_file': robot parameter file " + robot_path.string() + " not found");
  apply_toml_file(p, robot_path.string());
  apply_toml_file(p, path, {"manoeuvre", "robot_file"});
  const std::string no_plan;
  resolve_plan_file(p, path, no_plan);  // the declared default: the scenario gives one of the two
  const std::string plan = p.has("pole.top_plan") ? p.string("pole.top_plan") : no_plan;
  for (const auto& o : overrides) p.set_from_text(o, "--set");
  resolve_plan_file(p, path, plan);
  if (def->resolve) def->resolve(p);
  if (p.is_set("contact.friction")) {
    const double kf = p.real("contact.friction");
    std::vector<std::string> keys;
    for (const auto& d : p.all())
      if (d.key.rfind("contact.friction_", 0) == 0 ||
          (d.key.rfind("obstacles.", 0) == 0 && d.key.find(".friction_") != std::string::npos))
        keys.push_back(d.key);
    for (const auto& k : keys) p.set(k, kf, "contact.friction");
  }
  return out;
}
}  // namespace

ScenarioKeys load_params(const std::string& path, const std::vector<std::string>& overrides) {
  ScenarioParams sp = scenario_params(path, overrides);
  return {sp.def->name, std::move(sp.params)};
}

LoadedScenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  LoadedScenario out;
  out.path = path;
  ScenarioParams sp = scenario_params(path, overrides);
  const ManoeuvreDef* def = sp.def;
  out.manoeuvre = def->name;
  out.params = std::move(sp.params);
  const ParamSet& p = out.params;

  Model& m = out.model;
  m.manoeuvre = def->name;
  m.robot = RobotModel(read_fields<RobotParams>(p));
  m.drives = read_fields<DriveSet>(p);
  m.contact = read_fields<ContactParams>(p);
  m.sim = read_fields<SimParams>(p);
  m.outcome = read_fields<OutcomeParams>(p);
  m.perturb = read_fields<PerturbParams>(p);
  const bool no_design = p.has("design.unbuildable") && !p.string("design.unbuildable").empty();
  try {
    def->build(p, &m);
  } catch (const InputError&) {
    // A geometry with no clean design (its design's overlay sets design.unbuildable): the keys of
    // the search's closest candidate may not even build; the run is unreachable at stage design.
    if (!no_design) throw;
  }
  if (no_design) m.unbuildable = Unbuildable{"design", p.string("design.unbuildable")};
  if (m.sim.stance_press == "statics") design_stance_presses(m, m.sim.stance_press_share, m.sim.stance_press_blend_s, m.sim.stance_press_at == "ends");
  if (!m.perturb.push_stage.empty()) {
    bool found = false;
    std::string names;
    for (const Stage& st : m.programme.stages) {
      found |= st.name == m.perturb.push_stage;
      if (names.size() < 400) names += (names.empty() ? "" : ", ") + st.name;
    }
    if (!found)
      throw InputError("perturb.push.stage = \"" + m.perturb.push_stage + "\": the programme has no stage of that name (its stages: " +
                       names + ")");
  }
  add_declared_obstacles(p, &m.obstacles);
  check_step_size(m);
  return out;
}

}  // namespace hexclimb
