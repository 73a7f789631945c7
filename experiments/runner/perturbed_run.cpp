#include "experiments/runner/perturbed_run.hpp"

namespace hexclimb::runner {

namespace {
ParamType type_of(const ParamValue& v) {
  if (std::holds_alternative<std::int64_t>(v)) return ParamType::Int;
  if (std::holds_alternative<bool>(v)) return ParamType::Bool;
  if (std::holds_alternative<std::string>(v)) return ParamType::String;
  if (std::holds_alternative<Vec3Value>(v)) return ParamType::Vec3;
  return ParamType::Real;
}
}  // namespace

PlannedRun with_extra_overrides(const PlannedRun& run, const std::vector<std::string>& extra) {
  PlannedRun out = run;
  for (const auto& a : extra) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("override '" + a + "': expected key=value");
    const std::string key = a.substr(0, eq);
    for (auto& [k, v] : out.varied)
      if (k == key) {
        // Parsed by the parameter set's own reader, as `--set` would be.
        ParamSet one;
        one.declare({key, type_of(v), v, "", -1e300, 1e300, "", false, {}});
        one.set_from_text(a, "margin override");
        v = one.decl(key).value;
      }
    out.overrides.push_back(a);
  }
  return out;
}

}  // namespace hexclimb::runner
