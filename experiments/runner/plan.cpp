#include "experiments/runner/plan.hpp"

#include <algorithm>
#include <cmath>

#include <charconv>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "experiments/runner/adaptive.hpp"
#include "experiments/runner/hash.hpp"
#include "experiments/runner/samplers.hpp"
#include "experiments/runner/synthetic_engine.hpp"

namespace hexclimb::runner {

// A scenario with engine = "synthetic" is the test engine's (synthetic_engine.hpp), not physics.
Engine real_engine() {
  Engine e;
  e.run = [](const RunRequest& r) { return is_synthetic_scenario(r.scenario_path) ? synthetic_run(r) : run_scenario(r); };
  e.resolve = [](const std::string& path, const std::vector<std::string>& overrides) {
    return is_synthetic_scenario(path) ? synthetic_params(path, overrides) : list_params(path, overrides);
  };
  e.resolve_keys = [](const std::string& path, const std::vector<std::string>& overrides) {
    return is_synthetic_scenario(path) ? synthetic_params(path, overrides) : list_param_keys(path, overrides);
  };
  e.design_digest = [](const std::string& path, const std::vector<std::string>& overrides) {
    return design_digest(path, overrides);
  };
  e.find_design = [](const std::string& path, const std::string& digest, std::string* file) {
    return hexclimb::find_design(path, digest, file);
  };
  e.design = [](const std::string& path, const std::vector<std::string>& overrides, const DesignOptions& o) {
    return design_programme(path, overrides, o);
  };
  return e;
}

std::string scenario_path_of(const SweepSpec& spec) {
  std::filesystem::path p(spec.scenario);
  if (p.is_absolute()) return p.string();
  return (std::filesystem::path(spec.source).parent_path() / p).lexically_normal().string();
}

std::vector<std::vector<double>> unit_samples_of(const SweepSpec& spec) {
  if (spec.sampler == SamplerKind::None || spec.sampler == SamplerKind::Adaptive) return {};
  return sample_unit_cube(spec.sampler, spec.seed, spec.ranges.size(), std::uint64_t(spec.sample_count));
}

PlannedRun plan_run(const SweepSpec& spec, const std::vector<std::vector<double>>& unit_samples, std::uint64_t run_index) {
  PlannedRun r;
  r.run_index = run_index;
  r.point = run_index / std::uint64_t(spec.replicates);
  r.replicate = run_index % std::uint64_t(spec.replicates);
  r.seed = derive_run_seed(spec.seed, r.point, r.replicate);
  const auto keys = spec.varied_keys();
  const auto values = point_values(spec, unit_samples, r.point);
  r.overrides = spec.fixed_overrides;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    r.varied.emplace_back(keys[i], values[i]);
    r.overrides.push_back(keys[i] + "=" + to_text(values[i]));
  }
  return r;
}

PlannedRun plan_design_run(const SweepSpec& spec, const DesignRun& d) {
  PlannedRun r;
  r.run_index = d.run_index;
  r.point = d.point;
  r.replicate = d.replicate;
  r.seed = derive_run_seed(spec.seed, r.point, r.replicate);
  r.adaptive_round = d.round;
  const auto keys = spec.varied_keys();
  const auto values = design_values(spec, d);
  r.overrides = spec.fixed_overrides;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    r.varied.emplace_back(keys[i], values[i]);
    r.overrides.push_back(keys[i] + "=" + to_text(ParamValue(values[i])));
  }
  return r;
}

std::string run_key(const std::string& code_version, const std::string& scenario_sha1,
                    const std::vector<ParamRow>& resolved, std::uint64_t seed) {
  std::string s = "hexclimb-run-key/1\ncode=" + code_version + "\nscenario-sha1=" + scenario_sha1 + "\n";
  for (const auto& p : resolved) s += p.key + "=" + p.value + "\n";
  s += "seed=" + std::to_string(seed) + "\n";
  return sha1_hex(s);
}

Shard parse_shard(const std::string& text) {
  auto bad = [&] {
    throw InputError("--shard: expected K/N with 0 <= K < N (K counted from 0, as SLURM_ARRAY_TASK_ID), got '" + text + "'");
  };
  auto slash = text.find('/');
  if (slash == std::string::npos) bad();
  Shard s;
  auto parse = [&](const std::string& part, std::uint64_t& out) {
    auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), out);
    if (ec != std::errc() || p != part.data() + part.size() || part.empty()) bad();
  };
  parse(text.substr(0, slash), s.index);
  parse(text.substr(slash + 1), s.count);
  if (s.count == 0 || s.index >= s.count) bad();
  return s;
}

std::vector<std::uint64_t> select_runs(std::uint64_t total_runs, std::optional<std::uint64_t> max_runs, Shard shard) {
  const std::uint64_t n = max_runs ? std::min(*max_runs, total_runs) : total_runs;
  std::vector<std::uint64_t> out;
  for (std::uint64_t i = shard.index; i < n; i += shard.count) out.push_back(i);
  return out;
}

namespace {
std::string read_file(const std::string& path, const std::string& source) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source + ": key 'scenario': cannot read scenario file '" + path + "'");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
}  // namespace

SweepPlan make_plan(const SweepSpec& spec, const std::string& code_version, const Engine& engine,
                    const std::vector<std::uint64_t>& selected, int threads, bool with_keys) {
  SweepPlan plan;
  plan.spec = spec;
  plan.scenario_path = scenario_path_of(spec);
  plan.scenario_sha1 = sha1_hex(read_file(plan.scenario_path, spec.source));
  plan.code_version = code_version;

  // A sweep with design = true: the parameters alone (a geometry may build only with its design).
  const auto& resolve = spec.design && engine.resolve_keys ? engine.resolve_keys : engine.resolve;
  auto check = [&](const std::string& where, std::vector<std::string> overrides) {
    try {
      return resolve(plan.scenario_path, overrides);
    } catch (const InputError& e) {
      throw InputError(spec.source + ": key '" + where + "': " + e.what());
    }
  };
  // The fixed overrides, one at a time so that the message names the right key.
  {
    std::vector<std::string> prefix;
    for (const auto& o : spec.fixed_overrides) {
      prefix.push_back(o);
      check("set." + o.substr(0, o.find('=')), prefix);
    }
    plan.base_params = check("scenario", prefix);
  }
  for (const auto& ax : spec.grid)
    for (const auto& v : ax.values) {
      auto o = spec.fixed_overrides;
      o.push_back(ax.key + "=" + to_text(v));
      check("grid." + ax.key, o);
    }
  const std::string ranges = spec.sampler == SamplerKind::Adaptive ? "adaptive.ranges." : "sample.ranges.";
  for (const auto& r : spec.ranges)
    for (double v : {r.lo, r.hi}) {
      auto o = spec.fixed_overrides;
      o.push_back(r.key + "=" + to_text(v));
      check(ranges + r.key, o);
    }

  const auto unit = unit_samples_of(spec);
  for (std::uint64_t i : selected) {
    try {
      plan.runs.push_back(plan_run(spec, unit, i));
    } catch (const std::exception& e) {
      throw InputError(spec.source + ": run " + std::to_string(i) + " (point " +
                       std::to_string(i / std::uint64_t(spec.replicates)) + "): " + e.what());
    }
  }
  if (with_keys) key_runs(plan, engine, plan.runs, threads);
  return plan;
}

void key_runs(const SweepPlan& plan, const Engine& engine, std::vector<PlannedRun>& runs, int threads) {
  std::vector<std::string> errors(runs.size());
  const long n = long(runs.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 16)
  for (long i = 0; i < n; ++i) {
    try {
      PlannedRun& r = runs[std::size_t(i)];
      r.key = run_key(plan.code_version, plan.scenario_sha1, engine.resolve(plan.scenario_path, r.overrides), r.seed);
    } catch (const std::exception& e) {
      errors[std::size_t(i)] = e.what();
    }
  }
  for (std::size_t i = 0; i < errors.size(); ++i)
    if (!errors[i].empty())
      throw InputError(plan.spec.source + ": run " + std::to_string(runs[i].run_index) + " (point " +
                       std::to_string(runs[i].point) + "): " + errors[i]);
}

namespace {

/// Whether two override values are the same parameter: the same text, or two numbers within 1e-9
/// (relative to the larger, or absolute below 1).
bool same_override_value(const std::string& a, const std::string& b) {
  if (a == b) return true;
  double x = 0, y = 0;
  const auto px = std::from_chars(a.data(), a.data() + a.size(), x), py = std::from_chars(b.data(), b.data() + b.size(), y);
  if (px.ec != std::errc() || px.ptr != a.data() + a.size() || py.ec != std::errc() || py.ptr != b.data() + b.size())
    return false;
  return std::fabs(x - y) <= kSameParameterTolerance * std::max({1.0, std::fabs(x), std::fabs(y)});
}

}  // namespace

std::string parameter_difference(const std::vector<std::string>& a, std::uint64_t seed_a, const std::vector<std::string>& b,
                                 std::uint64_t seed_b, std::string& changed, const std::string& as_a,
                                 const std::string& as_b) {
  auto both = [&](const std::string& x, const std::string& y) { return x + " " + as_a + ", " + y + " " + as_b; };
  if (seed_a != seed_b) return "seed " + both(std::to_string(seed_a), std::to_string(seed_b));
  if (a.size() != b.size()) return "overrides: " + both(std::to_string(a.size()), std::to_string(b.size()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto ea = a[i].find('='), eb = b[i].find('=');
    const std::string ka = a[i].substr(0, ea), kb = b[i].substr(0, eb);
    const std::string va = ea == std::string::npos ? "" : a[i].substr(ea + 1);
    const std::string vb = eb == std::string::npos ? "" : b[i].substr(eb + 1);
    if (ka != kb) return "override " + std::to_string(i + 1) + ": " + both(ka, kb);
    if (!same_override_value(va, vb)) return ka + " " + both(va, vb);
    if (va != vb && changed.empty()) changed = ka + " " + both(va, vb);
  }
  return "";
}

}  // namespace hexclimb::runner
