#include "experiments/design/design.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "core/sim/programme_check.hpp"
#include "core/sim/rng.hpp"
#include "experiments/run.hpp"
#include "experiments/runner/hash.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb {

namespace fs = std::filesystem;

namespace {

// --- what a candidate must meet (design.hpp) -------------------------------------------------
constexpr double kClearanceM = 0.010;   ///< link clearance in the dry run
constexpr double kSupportGapM = 0.001;  ///< a standing foot from its surface
constexpr double kJumpDeg = 20;         ///< a programmed joint between samples
constexpr double kAxisM = 0.010;        ///< a standing foot's target from its hip's α axis
constexpr int kLambda = 8;              ///< candidates per generation (fixed: determinism)

const DesignSpace& space_of(const ScenarioKeys& k, const std::string& scenario) {
  if (const DesignSpace* s = design_space(k.manoeuvre)) return *s;
  std::string names;
  for (const DesignSpace* s : design_spaces()) names += (names.empty() ? "" : ", ") + s->manoeuvre;
  throw InputError(scenario + ": manoeuvre '" + k.manoeuvre + "' has no design space (hexclimb design designs: " + names + ")");
}

double share_of(const ParamSet& p, double torque_share) {
  const double s = torque_share > 0 ? torque_share : p.real("control.stance_press_share");
  if (!(s > 0 && s <= 1)) throw InputError("--torque-share must lie in (0, 1], got " + format_double(s));
  return s;
}

bool given_by(const std::vector<std::string>& overrides, const std::string& key) {
  return std::any_of(overrides.begin(), overrides.end(),
                     [&](const std::string& o) { return o.rfind(key + "=", 0) == 0; });
}

std::string digest_of(const ParamSet& p, const DesignSpace& s, double share, const std::vector<std::string>& overrides) {
  std::ostringstream text;
  text << "manoeuvre=" << s.manoeuvre << "\nversion=" << s.version << "\ntorque_share=" << format_double(share) << "\n";
  if (s.dynamics_candidates > 0)
    text << "dynamics " << s.dynamics_candidates << " at mu* + " << format_double(s.dynamics_margin) << "\n";
  for (const ParamDecl& d : p.all())
    if (design_depends_on(s, d.key)) text << d.key << "=" << to_text(d.value) << "\n";
  for (const DesignKey& f : s.free) {
    // The searched ranges are part of what a design is: a changed range is a new design.
    text << "free " << f.key << " " << format_double(f.lo) << " " << format_double(f.hi) << "\n";
    if (given_by(overrides, f.key)) text << "pinned " << f.key << "=" << to_text(p.decl(f.key).value) << "\n";
  }
  return runner::sha1_hex(text.str()).substr(0, 16);
}

// The overrides that a design depends on: its dependencies, its free keys and design.* (the run's
// drives, gains, friction and perturbations are left out: they do not enter the digest).
std::vector<std::string> design_relevant(const DesignSpace& s, const std::vector<std::string>& overrides) {
  std::vector<std::string> out;
  for (const std::string& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    const bool free = std::any_of(s.free.begin(), s.free.end(), [&](const DesignKey& f) { return f.key == key; });
    if (free || design_depends_on(s, key)) out.push_back(o);
  }
  return out;
}

std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", m * 1000);
  return b;
}

std::string num(double x, int digits = 4) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

// Which constraints a candidate misses (bit flags), for the summary over a whole search.
enum Miss : unsigned { kBuild = 1, kReach = 2, kStops = 4, kClear = 8, kGap = 16, kJump = 32, kAxis = 64, kStatics = 128 };
const std::vector<std::pair<unsigned, const char*>> kMissNames = {
    {kBuild, "the programme cannot be built"}, {kReach, "a target out of reach"},
    {kStops, "a joint past its stop"},         {kClear, "link clearance below 10 mm"},
    {kGap, "a standing foot off its surface"}, {kJump, "an IK jump of 20 deg or more"},
    {kAxis, "a standing foot within 10 mm of its alpha axis"}, {kStatics, "no friction enough (mu* = inf)"}};

struct Evaluated {
  DesignFigures f;
  unsigned misses = 0;
};

Evaluated evaluate(const std::string& scenario, const std::vector<std::string>& overrides, double share, double sample_s,
                   const DesignSpace& space) {
  Evaluated e;
  DesignFigures& f = e.f;
  std::vector<std::string> ov = overrides;
  ov.insert(ov.end(), space.eval_overrides.begin(), space.eval_overrides.end());
  LoadedScenario sc;
  try {
    sc = load_scenario(scenario, ov);
  } catch (const InputError& err) {
    e.misses = kBuild;
    f.cost = kUncleanCost + 1000;
    f.worst = std::string("cannot be built: ") + err.what();
    return e;
  }
  if (sc.model.unbuildable) {
    e.misses = kBuild;
    f.cost = kUncleanCost + 900;
    f.worst = "cannot be built at " + sc.model.unbuildable->stage + ": " + sc.model.unbuildable->detail;
    return e;
  }
  for (DriveParams& d : sc.model.drives.cls) d.u_max *= share;
  const std::vector<StageCheck> checks = check_programme(sc.model, sample_s);
  f.min_clearance_m = 1e9;
  double axis = 1e9, mu = 0;
  std::string where_reach, where_stop, where_clear, where_gap, where_jump, where_axis, where_mu;
  for (const StageCheck& c : checks) {
    if (c.samples == 0) continue;
    f.samples += c.samples;
    if (c.unreachable > 0 && where_reach.empty()) where_reach = c.name;
    f.unreachable += c.unreachable;
    if (c.joint_limit > 0 && where_stop.empty()) where_stop = c.name + ": " + c.worst_stop;
    f.past_stop += c.joint_limit;
    if (c.min_clearance_m < f.min_clearance_m) {
      f.min_clearance_m = c.min_clearance_m;
      where_clear = c.name + ": " + c.closest;
    }
    if (c.max_support_gap_m > f.max_support_gap_m) {
      f.max_support_gap_m = c.max_support_gap_m;
      where_gap = c.name + ": leg " + std::to_string(c.gap_leg);
    }
    if (c.max_joint_jump_deg > f.max_jump_deg) {
      f.max_jump_deg = c.max_joint_jump_deg;
      where_jump = c.name;
    }
    if (c.min_axis_m < axis) {
      axis = c.min_axis_m;
      where_axis = c.name + ": leg " + std::to_string(c.axis_leg);
    }
    if (!(mu >= c.min_friction)) {  // NaN-aware: a NaN stage (no stance) does not count
      if (!std::isnan(c.min_friction)) {
        mu = c.min_friction;
        where_mu = c.name + " (" + c.friction_binding + ")";
      }
    }
  }
  f.mu_star = mu;
  const double n = std::max(1, f.samples);
  double deficit = 100 * (f.unreachable + f.past_stop) / n;
  std::vector<std::string> worst;  // most serious first
  if (f.unreachable) {
    e.misses |= kReach;
    worst.push_back(std::to_string(f.unreachable) + " samples out of reach (first in " + where_reach + ")");
  }
  if (f.past_stop) {
    e.misses |= kStops;
    worst.push_back(std::to_string(f.past_stop) + " samples past a joint stop (first in " + where_stop + ")");
  }
  if (f.min_clearance_m < kClearanceM) {
    e.misses |= kClear;
    deficit += 10 * (kClearanceM - f.min_clearance_m) / kClearanceM;
    worst.push_back("clearance " + mm(f.min_clearance_m) + " (" + where_clear + ")");
  }
  if (f.max_support_gap_m > kSupportGapM) {
    e.misses |= kGap;
    deficit += std::min(10.0, (f.max_support_gap_m - kSupportGapM) / kSupportGapM);
    worst.push_back("a standing foot " + mm(f.max_support_gap_m) + " off its surface (" + where_gap + ")");
  }
  if (f.max_jump_deg >= kJumpDeg) {
    e.misses |= kJump;
    deficit += std::min(10.0, (f.max_jump_deg - kJumpDeg) / kJumpDeg + 0.1);
    worst.push_back("an IK jump of " + num(f.max_jump_deg, 3) + " deg (" + where_jump + ")");
  }
  if (axis < kAxisM) {
    e.misses |= kAxis;
    deficit += (kAxisM - axis) / kAxisM;
    worst.push_back("a standing foot " + mm(axis) + " from its alpha axis (" + where_axis + ")");
  }
  if (!std::isfinite(mu)) {
    e.misses |= kStatics;
    deficit += 50;
    worst.push_back("mu* = inf in " + where_mu);
  }
  f.clean = e.misses == 0;
  f.cost = f.clean ? mu : kUncleanCost + deficit;
  f.worst = f.clean ? "mu* " + num(mu) + " in " + where_mu : worst.front();
  return e;
}

nlohmann::json figures_json(const DesignFigures& f) {
  auto real = [](double x) -> nlohmann::json { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  return {{"clean", f.clean},          {"cost", real(f.cost)},         {"mu_star", real(f.mu_star)},
          {"samples", f.samples},      {"unreachable", f.unreachable}, {"past_stop", f.past_stop},
          {"min_clearance_m", real(f.min_clearance_m)}, {"max_jump_deg", f.max_jump_deg},
          {"max_support_gap_m", f.max_support_gap_m},   {"worst", f.worst}};
}

DesignFigures figures_from(const nlohmann::json& j) {
  auto real = [&](const char* k) { return j.at(k).is_null() ? INFINITY : j.at(k).get<double>(); };
  DesignFigures f;
  f.clean = j.at("clean").get<bool>();
  f.cost = real("cost");
  f.mu_star = real("mu_star");
  f.samples = j.at("samples").get<int>();
  f.unreachable = j.at("unreachable").get<int>();
  f.past_stop = j.at("past_stop").get<int>();
  f.min_clearance_m = real("min_clearance_m");
  f.max_jump_deg = j.at("max_jump_deg").get<double>();
  f.max_support_gap_m = j.at("max_support_gap_m").get<double>();
  f.worst = j.at("worst").get<std::string>();
  return f;
}

// Candidates on a 1e-4 lattice (0.1 mm, 1e-4 deg, 1e-4 of a share): designs read as the values
// a user would type.
double quantised(double x) { return std::round(x * 1e4) / 1e4; }

std::string x_text(const std::vector<double>& x) {
  std::string s;
  for (double v : x) s += format_double(v) + " ";
  return s;
}

// No one constraint is missed by every candidate: the fewest that cover them all, greedily (the
// constraint most of the candidates left miss first), e.g. "a joint past its stop (465), or else a
// target out of reach (15)".
std::string binding_cover(const std::vector<Evaluated>& evs) {
  std::vector<unsigned> left;
  for (const Evaluated& e : evs) left.push_back(e.misses);
  std::string text;
  while (!left.empty()) {
    unsigned pick = 0;
    long most = 0;
    for (const auto& [bit, name] : kMissNames) {
      const long n = std::count_if(left.begin(), left.end(), [bit = bit](unsigned m) { return (m & bit) != 0; });
      if (n > most) most = n, pick = bit;
    }
    if (most == 0) break;  // a candidate that misses nothing is clean: not the case here
    for (const auto& [bit, name] : kMissNames)
      if (bit == pick) text += (text.empty() ? "" : ", or else ") + std::string(name) + " (" + std::to_string(most) + ")";
    left.erase(std::remove_if(left.begin(), left.end(), [pick](unsigned m) { return (m & pick) != 0; }), left.end());
  }
  return text;
}

// The judgement in the dynamics (DesignSpace::dynamics_margin): clean candidates along the search's
// path are run noise-free at k_f = mu* + 0.05, 0.1, ... up to the margin, in parallel; the one of
// least noise-free threshold is the design (ties below), else the least mu* (best).  Each run's
// outcome goes to the journal.
template <class Assign>
int dynamics_check(const std::string& scenario, const DesignSpace& space, const std::vector<Evaluated>& evs,
                   const std::vector<std::vector<double>>& xs, int best, const Assign& assign,
                   std::map<std::string, std::string>& journal_dyn, std::ofstream& journal_out, int threads, bool progress,
                   Design& d) {
  // The search's path: each parent that improved on the one before, from the start to the best.
  // Its last candidates are near copies of each other and fail alike; candidates spread along it
  // (the best, the start, evenly between) fail alike less often.
  std::vector<int> chain;
  for (int i = 0; i < int(evs.size()); ++i)
    if (evs[i].f.clean && (chain.empty() || evs[i].f.cost < evs[chain.back()].f.cost)) chain.push_back(i);
  if (chain.empty() || chain.back() != best) chain.push_back(best);  // ties: the search's own choice
  std::vector<int> picked;
  const int n_chain = int(chain.size()), want = std::min(space.dynamics_candidates, n_chain);
  for (int k = 0; k < want; ++k) {
    const int i = chain[n_chain - 1 - (want == 1 ? 0 : int(std::lround(double(k) * (n_chain - 1) / (want - 1))))];
    if (std::none_of(picked.begin(), picked.end(), [&](int j) { return x_text(xs[j]) == x_text(xs[i]); }))
      picked.push_back(i);
  }
  // Each candidate at k_f = mu* + step, 2 step, ... up to mu* + the margin (a run per pair).
  constexpr double kStep = 0.05;
  const int steps = std::max(1, int(std::lround(space.dynamics_margin / kStep)));
  auto friction = [&](int k, int s) { return quantised(evs[picked[k]].f.mu_star + kStep * (s + 1)); };
  auto tag = [&](int k, int s) { return x_text(xs[picked[k]]) + "@" + format_double(friction(k, s)); };
  const int runs = int(picked.size()) * steps;
  std::vector<std::string> outcome(runs);  // "" = success, else the failure
  std::vector<char> fresh(runs, 1);
  for (int r = 0; r < runs; ++r)
    if (auto it = journal_dyn.find(tag(r / steps, r % steps)); it != journal_dyn.end()) {
      outcome[r] = it->second;
      fresh[r] = 0;
    }
  if (progress)
    std::cerr << "design " << d.digest << ": " << picked.size() << " candidates along the search's path in the dynamics at mu* + "
              << format_double(kStep) << " ... " << format_double(kStep * steps) << "\n";
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (int r = 0; r < runs; ++r) {
    if (!fresh[r]) continue;
    const int k = r / steps, st = r % steps;
    std::vector<std::string> ov = design_relevant(space, assign(xs[picked[k]]));
    ov.insert(ov.end(), space.eval_overrides.begin(), space.eval_overrides.end());
    ov.push_back("contact.friction=" + format_double(friction(k, st)));
    const RunJson j = run_scenario(RunRequest{scenario, ov, 0, "", 0});
    outcome[r] = j["success"].get<bool>() ? std::string()
                                          : j["failure_mode"].get<std::string>() + " in " + j["failure_stage"].get<std::string>();
  }
  for (int r = 0; r < runs; ++r)
    if (fresh[r] && journal_out)
      journal_out << nlohmann::json{{"digest", d.digest}, {"seed", d.seed}, {"x", tag(r / steps, r % steps)}, {"dynamics", outcome[r]}}.dump()
                  << "\n";
  journal_out.flush();
  // A candidate's noise-free threshold: the least k_f tried that succeeds (success need not hold
  // above it: at 120 deg the keys tuned at 90 deg succeed at 2.5 and 2.6 and slip at 2.7).  The
  // design: the least threshold, then the most successes, then the least mu*, then the earlier
  // along the path.
  int chosen = -1, chosen_ok = 0;
  double chosen_thr = INFINITY;
  for (int k = 0; k < int(picked.size()); ++k) {
    double thr = INFINITY;
    int ok = 0;
    for (int st = steps - 1; st >= 0; --st)
      if (outcome[k * steps + st].empty()) thr = friction(k, st), ++ok;
    if (thr < chosen_thr || (thr == chosen_thr && ok > chosen_ok)) chosen = k, chosen_thr = thr, chosen_ok = ok;
  }
  const std::string n = std::to_string(picked.size());
  const std::string tried = "k_f mu* + " + format_double(kStep) + " ... " + format_double(kStep * steps) + " in steps of " +
                            format_double(kStep);
  if (chosen >= 0) {
    d.dynamics = "noise-free threshold " + format_double(chosen_thr) + " = mu* + " +
                 format_double(quantised(chosen_thr - evs[picked[chosen]].f.mu_star)) + " (" + std::to_string(chosen_ok) +
                 " of " + std::to_string(steps) + " tried succeed), the least of " + n +
                 " candidates along the search's path (" + tried + "; candidate " + std::to_string(chosen + 1) +
                 ", least mu* first" + (chosen == 0 ? "" : "; the first at mu* + " + format_double(kStep * steps) + ": " +
                 (outcome[steps - 1].empty() ? std::string("success") : outcome[steps - 1])) + ")";
    return picked[chosen];
  }
  d.dynamics = "none of " + n + " clean candidates along the search's path succeeds noise-free at " + tried +
               " (the least mu* at mu* + " + format_double(kStep * steps) + ": " + outcome[steps - 1] + "); the least mu* is kept";
  return best;
}

}  // namespace

DesignFigures evaluate_candidate(const std::string& scenario, const std::vector<std::string>& overrides,
                                 double torque_share, double sample_s) {
  const ScenarioKeys k = load_params(scenario, overrides);
  return evaluate(scenario, overrides, share_of(k.params, torque_share), sample_s, space_of(k, scenario)).f;
}

std::string design_digest(const std::string& scenario, const std::vector<std::string>& overrides, double torque_share) {
  const ScenarioKeys k = load_params(scenario, overrides);
  const DesignSpace& s = space_of(k, scenario);
  return digest_of(k.params, s, share_of(k.params, torque_share), overrides);
}

Design design_programme(const std::string& scenario, const std::vector<std::string>& overrides,
                        const DesignOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const ScenarioKeys sk = load_params(scenario, overrides);
  const ParamSet& p = sk.params;
  const DesignSpace& space = space_of(sk, scenario);
  if (space.not_applicable) {
    const std::string why = space.not_applicable(p);
    if (!why.empty()) throw InputError(scenario + ": no design applies: " + why);
  }
  if (o.budget < 1) throw InputError("--budget must be at least 1 evaluation, got " + std::to_string(o.budget));
  const double share = share_of(p, o.torque_share);
  Design d;
  d.manoeuvre = space.manoeuvre;
  d.version = space.version;
  d.digest = digest_of(p, space, share, overrides);
  d.torque_share = share;
  d.seed = o.seed;
  d.budget = o.budget;
  for (const std::string& g : space.geometry)
    if (p.has(g)) d.geometry.emplace_back(g, to_text(p.decl(g).value));

  // The searched keys: the space's, less those the overrides pin.
  std::vector<DesignKey> keys;
  for (const DesignKey& k : space.free)
    if (!given_by(overrides, k.key)) keys.push_back(k);
  std::vector<double> x0;
  for (const DesignKey& k : keys) {
    double v = p.real(k.key);
    if (space.start_value) {
      const double s = space.start_value(p, k.key);
      if (!std::isnan(s)) v = s;
    }
    x0.push_back(std::clamp(v, k.lo, k.hi));
  }
  auto assign = [&](const std::vector<double>& x) {
    std::vector<std::string> ov = overrides;
    for (std::size_t i = 0; i < keys.size(); ++i) ov.push_back(keys[i].key + "=" + format_double(x[i]));
    return ov;
  };

  // The journal: evaluations of an interrupted design, by index, reused when the candidate is the same.
  std::map<int, std::pair<std::string, Evaluated>> journal;
  std::map<std::string, std::string> journal_dyn;  // candidate -> its dynamic check ("" = success)
  if (!o.journal.empty()) {
    std::ifstream in(o.journal);
    std::string line;
    while (std::getline(in, line)) {
      try {
        const auto j = nlohmann::json::parse(line);
        if (j.at("digest").get<std::string>() != d.digest || j.at("seed").get<std::uint64_t>() != o.seed) continue;
        if (j.contains("dynamics")) {
          journal_dyn[j.at("x").get<std::string>()] = j.at("dynamics").get<std::string>();
          continue;
        }
        Evaluated e;
        e.f = figures_from(j.at("figures"));
        e.misses = j.at("misses").get<unsigned>();
        journal[j.at("i").get<int>()] = {j.at("x").get<std::string>(), e};
      } catch (const std::exception&) {
        // a line cut by the interruption: evaluated again
      }
    }
  }
  std::ofstream journal_out;
  if (!o.journal.empty()) {
    fs::create_directories(fs::path(o.journal).parent_path().empty() ? fs::path(".") : fs::path(o.journal).parent_path());
    journal_out.open(o.journal, std::ios::app);
    if (!journal_out) throw InputError("cannot write the design journal '" + o.journal + "'");
  }
  int reused = 0;

  std::vector<std::vector<double>> xs;  // every candidate, by index
  std::vector<Evaluated> evs;
  auto run_batch = [&](const std::vector<std::vector<double>>& batch) {
    const int base = int(xs.size());
    std::vector<Evaluated> out(batch.size());
    std::vector<char> fresh(batch.size(), 1);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      auto it = journal.find(base + int(i));
      if (it != journal.end() && it->second.first == x_text(batch[i])) {
        out[i] = it->second.second;
        fresh[i] = 0;
        ++reused;
      }
    }
    const int threads = o.threads > 0 ? o.threads : omp_get_max_threads();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int i = 0; i < int(batch.size()); ++i)
      if (fresh[i]) out[i] = evaluate(scenario, assign(batch[i]), share, o.sample_s, space);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (fresh[i] && journal_out) {
        nlohmann::json j = {{"digest", d.digest}, {"seed", o.seed},       {"i", base + int(i)}, {"x", x_text(batch[i])},
                            {"misses", out[i].misses}, {"figures", figures_json(out[i].f)}};
        journal_out << j.dump() << "\n";
      }
      xs.push_back(batch[i]);
      evs.push_back(out[i]);
    }
    journal_out.flush();
  };

  // (1+λ) evolution strategy in the keys' ranges: each child moves 1-3 keys (all of them with
  // probability 1/4) by a normal step of σ times the range; σ grows after a generation that
  // improves and shrinks after one that does not.  Ties go to the parent, then the lower index.
  Rng rng(o.seed);
  run_batch({x0});
  int best = 0;
  double sigma = 0.12;
  bool interrupted = false;
  while (int(xs.size()) < o.budget) {
    if (o.stop && o.stop->load()) {
      interrupted = true;
      break;
    }
    const int n = std::min(kLambda, o.budget - int(xs.size()));
    std::vector<std::vector<double>> batch;
    for (int c = 0; c < n; ++c) {
      std::vector<double> y = xs[best];
      const bool all = rng.uniform() < 0.25 || keys.size() <= 3;
      const int moves = all ? int(keys.size()) : 1 + int(rng.uniform() * 3);
      for (int m = 0; m < moves; ++m) {
        const std::size_t k = all ? std::size_t(m) : std::size_t(rng.uniform() * double(keys.size())) % keys.size();
        y[k] = quantised(std::clamp(y[k] + rng.normal() * sigma * (keys[k].hi - keys[k].lo), keys[k].lo, keys[k].hi));
      }
      batch.push_back(std::move(y));
    }
    const int first = int(xs.size());
    run_batch(batch);
    int gen_best = first;
    for (int i = first; i < int(xs.size()); ++i)
      if (evs[i].f.cost < evs[gen_best].f.cost) gen_best = i;
    if (evs[gen_best].f.cost < evs[best].f.cost) {
      best = gen_best;
      sigma = std::min(0.4, sigma * 1.25);
    } else {
      sigma = std::max(0.01, sigma * 0.85);
    }
    if (o.progress) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const int done = int(xs.size());
      const double per = el / std::max(1, done - reused);
      std::cerr << "design " << d.digest << ": " << done << "/" << o.budget << " candidates, best "
                << (evs[best].f.clean ? "mu* " + num(evs[best].f.mu_star) : "unclean: " + evs[best].f.worst) << ", "
                << num(el, 3) << " s, about " << num(per * (o.budget - done), 3) << " s left\n";
    }
  }
  d.evaluations = int(xs.size());
  if (!interrupted && evs[best].f.clean && space.dynamics_candidates > 0)
    best = dynamics_check(scenario, space, evs, xs, best, assign, journal_dyn, journal_out,
                          o.threads > 0 ? o.threads : omp_get_max_threads(), o.progress, d);
  d.figures = evs[best].f;
  for (std::size_t i = 0; i < keys.size(); ++i) d.keys.emplace_back(keys[i].key, xs[best][i]);
  if (interrupted) {
    d.status = "interrupted";
  } else if (d.figures.clean) {
    d.status = "clean";
  } else {
    d.status = "none";
    // What bounds this geometry over everything tried: the constraints every candidate missed.
    std::map<unsigned, int> count;
    unsigned every = ~0u;
    for (const Evaluated& e : evs) {
      every &= e.misses;
      for (const auto& [bit, name] : kMissNames)
        if (e.misses & bit) ++count[bit];
    }
    std::string all, some;
    for (const auto& [bit, name] : kMissNames) {
      if (every & bit) all += (all.empty() ? "" : "; ") + std::string(name);
      else if (count[bit]) some += (some.empty() ? "" : ", ") + std::string(name) + " " + std::to_string(count[bit]);
    }
    if (all.empty()) all = binding_cover(evs);
    d.binding = "no clean programme in " + std::to_string(d.evaluations) + " candidates: every candidate has " + all +
                (some.empty() ? "" : " (also: " + some + ")") + "; the closest: " + d.figures.worst;
  }
  d.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!interrupted && !o.journal.empty()) {
    journal_out.close();
    std::error_code ec;
    fs::remove(o.journal, ec);
  }
  return d;
}

// --- the design file ----------------------------------------------------------------------------
std::vector<std::string> Design::overlay() const {
  std::vector<std::string> ov;
  for (const auto& [k, v] : keys) ov.push_back(k + "=" + format_double(v));
  ov.push_back("design.digest=" + to_text(ParamValue(digest)));
  if (status == "none") ov.push_back("design.unbuildable=" + to_text(ParamValue(binding)));
  return ov;
}

std::string Design::toml() const {
  // Written by hand: every real in its shortest round-trip form (format_double), strings quoted
  // as the scenario files' (to_text).
  auto str = [](const std::string& v) { return to_text(ParamValue(v)); };
  auto real = [](double v) { return std::isfinite(v) ? format_double(v) : std::string(v > 0 ? "inf" : "nan"); };
  std::ostringstream s;
  s << "# hexclimb design (" << manoeuvre << "): " << (status == "clean" ? "a clean programme" : "no clean programme")
    << " for this geometry.  Runs use it with `hexclimb sim SCENARIO --design` (or a sweep's `design = true`);\n"
    << "# the [set] keys may also be given with --set.  Judged by the dry run and the statics at torque share "
    << format_double(torque_share) << " (experiments/design/design.hpp).\n"
    << "[design]\n"
    << "digest = " << str(digest) << "\nmanoeuvre = " << str(manoeuvre) << "\nversion = " << str(version)
    << "\nstatus = " << str(status) << "\n";
  if (!binding.empty()) s << "binding = " << str(binding) << "\n";
  if (!dynamics.empty()) s << "dynamics = " << str(dynamics) << "\n";
  s << "torque_share = " << format_double(torque_share) << "\nseed = " << seed << "\nbudget = " << budget
    << "\nevaluations = " << evaluations << "\nwall_s = " << format_double(std::round(wall_s * 10) / 10) << "\n"
    << "# the chosen candidate's figures\n"
    << "clean = " << (figures.clean ? "true" : "false") << "\ncost = " << real(figures.cost)
    << "\nmu_star = " << real(figures.mu_star) << "\nmin_clearance_m = " << real(figures.min_clearance_m)
    << "\nmax_jump_deg = " << real(figures.max_jump_deg) << "\nmax_support_gap_m = " << real(figures.max_support_gap_m)
    << "\nsamples = " << figures.samples << "\nunreachable = " << figures.unreachable
    << "\npast_stop = " << figures.past_stop << "\nworst = " << str(figures.worst) << "\n\n[geometry]\n";
  for (const auto& [k, v] : geometry) s << "\"" << k << "\" = " << v << "\n";
  s << "\n[set]\n";
  for (const auto& [k, v] : keys) s << "\"" << k << "\" = " << format_double(v) << "\n";
  return s.str();
}

std::string Design::canonical() const {
  std::ostringstream s;
  s << digest << "|" << manoeuvre << "|" << version << "|" << status << "|" << binding << "|" << format_double(torque_share)
    << "|" << seed << "|" << budget << "|" << evaluations << "|" << format_double(figures.cost) << "|" << figures.worst
    << "|" << dynamics;
  for (const auto& [k, v] : keys) s << "|" << k << "=" << format_double(v);
  return s.str();
}

Design parse_design(const std::string& text, const std::string& source) {
  toml::table t;
  try {
    t = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source + ":" + std::to_string(e.source().begin.line) + ": malformed design file: " +
                     std::string(e.description()));
  }
  auto need_str = [&](const char* key) {
    auto v = t["design"][key].value<std::string>();
    if (!v) throw InputError(source + ": key 'design." + std::string(key) + "' is missing (expected a string)");
    return *v;
  };
  auto real_or = [&](const char* key, double dflt) { return t["design"][key].value<double>().value_or(dflt); };
  // inf / nan are TOML floats (toml++ reads them as such)
  Design d;
  d.digest = need_str("digest");
  d.manoeuvre = need_str("manoeuvre");
  d.version = need_str("version");
  d.status = need_str("status");
  if (d.status != "clean" && d.status != "none")
    throw InputError(source + ": key 'design.status' = \"" + d.status + "\" (expected \"clean\" or \"none\")");
  d.binding = t["design"]["binding"].value_or(std::string());
  d.dynamics = t["design"]["dynamics"].value_or(std::string());
  d.torque_share = real_or("torque_share", 1);
  d.seed = std::uint64_t(t["design"]["seed"].value_or(std::int64_t(1)));
  d.budget = int(t["design"]["budget"].value_or(std::int64_t(0)));
  d.evaluations = int(t["design"]["evaluations"].value_or(std::int64_t(0)));
  d.wall_s = real_or("wall_s", 0);
  d.figures.cost = real_or("cost", NAN);
  d.figures.mu_star = real_or("mu_star", INFINITY);
  d.figures.min_clearance_m = real_or("min_clearance_m", NAN);
  d.figures.max_jump_deg = real_or("max_jump_deg", 0);
  d.figures.max_support_gap_m = real_or("max_support_gap_m", 0);
  d.figures.samples = int(t["design"]["samples"].value_or(std::int64_t(0)));
  d.figures.unreachable = int(t["design"]["unreachable"].value_or(std::int64_t(0)));
  d.figures.past_stop = int(t["design"]["past_stop"].value_or(std::int64_t(0)));
  d.figures.clean = t["design"]["clean"].value_or(false);
  d.figures.worst = t["design"]["worst"].value_or(std::string());
  if (const toml::table* g = t["geometry"].as_table())
    for (const auto& [k, v] : *g) {
      std::ostringstream text;
      if (auto x = v.value<double>()) text << format_double(*x);
      else if (auto str = v.value<std::string>()) text << to_text(ParamValue(*str));
      else throw InputError(source + ": key 'geometry." + std::string(k.str()) + "' must be a number or a string");
      d.geometry.emplace_back(std::string(k.str()), text.str());
    }
  const toml::table* set = t["set"].as_table();
  if (!set) throw InputError(source + ": table [set] is missing (the designed keys)");
  const DesignSpace* space = design_space(d.manoeuvre);
  if (!space) throw InputError(source + ": key 'design.manoeuvre' = \"" + d.manoeuvre + "\" has no design space");
  // In the space's order (a TOML table is sorted by key).
  for (const DesignKey& k : space->free)
    if (auto v = (*set)[k.key].value<double>()) d.keys.emplace_back(k.key, *v);
  for (const auto& [k, v] : *set) {
    const std::string key(k.str());
    if (std::none_of(space->free.begin(), space->free.end(), [&](const DesignKey& f) { return f.key == key; }))
      throw InputError(source + ": key 'set." + key + "' is not a free key of " + d.manoeuvre + "'s design space");
    if (!v.is_number()) throw InputError(source + ": key 'set." + key + "' must be a number");
  }
  return d;
}

// --- where designs live ---------------------------------------------------------------------
std::string shipped_design_dir(const std::string& scenario) {
  return (fs::path(scenario).parent_path().parent_path() / "designs").string();
}

std::string design_cache_dir() {
  if (const char* e = std::getenv("HEXCLIMB_DESIGN_CACHE"); e && *e) return e;
  return "results/designs";
}

namespace {
std::optional<Design> read_design_file(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_design(ss.str(), f.string());
}
}  // namespace

std::optional<Design> find_design(const std::string& scenario, const std::string& digest, std::string* path_out) {
  std::error_code ec;
  const fs::path shipped = shipped_design_dir(scenario);
  if (fs::is_directory(shipped, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(shipped, ec))
      if (e.path().extension() == ".toml") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      std::optional<Design> d = read_design_file(f);
      if (d && d->digest == digest) {
        if (path_out) *path_out = f.string();
        return d;
      }
    }
  }
  const fs::path cached = fs::path(design_cache_dir()) / (digest + ".toml");
  if (fs::exists(cached, ec)) {
    if (path_out) *path_out = cached.string();
    return read_design_file(cached);
  }
  return std::nullopt;
}

std::string store_design(const Design& d) {
  if (d.status != "clean" && d.status != "none") throw InputError("an interrupted design is not stored");
  const fs::path dir = design_cache_dir();
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path f = dir / (d.digest + ".toml");
  const fs::path tmp = dir / (d.digest + ".toml.tmp");
  {
    std::ofstream out(tmp);
    if (!out) throw InputError("cannot write the design file '" + tmp.string() + "'");
    out << d.toml();
  }
  fs::rename(tmp, f);
  return f.string();
}

std::optional<std::vector<std::string>> designed_overrides(const std::string& scenario,
                                                           const std::vector<std::string>& overrides,
                                                           bool design_first, const DesignOptions& options,
                                                           std::string* note) {
  const std::string digest = design_digest(scenario, overrides, options.torque_share);
  std::string path;
  std::optional<Design> d = find_design(scenario, digest, &path);
  if (!d) {
    if (!design_first) {
      if (note) *note = "no stored design for this geometry (digest " + digest + "): the keys are used as given";
      return std::nullopt;
    }
    DesignOptions o = options;
    if (o.journal.empty()) o.journal = (fs::path(design_cache_dir()) / (digest + ".journal")).string();
    d = design_programme(scenario, overrides, o);
    if (d->status == "interrupted") throw InputError("the design was interrupted (resume it with the same command)");
    path = store_design(*d);
    if (note) *note = "designed (" + d->status + ", " + std::to_string(d->evaluations) + " candidates, " +
                      num(d->wall_s, 3) + " s): " + path;
  } else if (note) {
    *note = "the stored design " + path + " (" + d->status + ")";
  }
  std::vector<std::string> ov = d->overlay();
  ov.insert(ov.end(), overrides.begin(), overrides.end());
  return ov;
}

}  // namespace hexclimb
