// Every shipped scenario succeeds on its own defaults: a newcomer's first `hexclimb sim
// configs/scenarios/X.toml` is a success, at the scenario's documented success friction.  Each
// case names the friction it runs at, and checks that the scenario still sets it on every surface.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "experiments/run.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb {
namespace {

struct ShippedDefault {
  const char* name;     ///< configs/scenarios/<name>.toml
  double friction;      ///< its documented success friction, on every surface
};

// The pole climb's 1.35 is its threshold (1.25) + 0.1; the paper's 1.0 is a named comparison in the
// scenario's comments (there the climb slips in onto_top.113).
const ShippedDefault kShipped[] = {
    {"walk", 1.0}, {"pole_climb", 1.35}, {"pole_ledge", 1.0}, {"corner", 1.5}, {"beam", 1.0},
};

std::string case_name(const ::testing::TestParamInfo<ShippedDefault>& i) {
  std::string f = std::to_string(i.param.friction);
  f = f.substr(0, f.find_last_not_of('0') + 1);
  if (f.back() == '.') f += '0';
  for (char& c : f)
    if (c == '.') c = '_';
  return std::string(i.param.name) + "_at_kf_" + f;
}

class ShippedScenario : public ::testing::TestWithParam<ShippedDefault> {};

TEST_P(ShippedScenario, SucceedsOnItsOwnDefaultsAtTheFrictionItNames) {
  const std::string path = std::string("configs/scenarios/") + GetParam().name + ".toml";
  const LoadedScenario s = load_scenario(path, {});
  int surfaces = 0;
  for (const ParamDecl& d : s.params.all())
    if (d.key.rfind("contact.friction_", 0) == 0) {
      EXPECT_EQ(s.params.real(d.key), GetParam().friction) << path << ": " << d.key;
      ++surfaces;
    }
  EXPECT_GT(surfaces, 0) << path;
  const RunJson r = run_scenario({path, {}, 0, "", 0});
  EXPECT_TRUE(r["success"].get<bool>()) << path << " at k_f " << GetParam().friction << ": " << r["failure_mode"] << " in "
                                        << r["failure_stage"] << " at " << r["failure_time_s"] << " s";
}

INSTANTIATE_TEST_SUITE_P(Defaults, ShippedScenario, ::testing::ValuesIn(kShipped), case_name);

TEST(ShippedScenario, TheListHoldsEveryScenarioInConfigs) {
  std::set<std::string> listed, shipped;
  for (const ShippedDefault& d : kShipped) listed.insert(d.name);
  for (const auto& e : std::filesystem::directory_iterator("configs/scenarios"))
    if (e.path().extension() == ".toml") shipped.insert(e.path().stem().string());
  EXPECT_EQ(listed, shipped);
}

}  // namespace
}  // namespace hexclimb
