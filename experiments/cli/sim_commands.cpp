// hexclimb sim | params
#include <iomanip>
#include <iostream>
#include <sstream>

#include "experiments/cli/commands.hpp"
#include "experiments/cli/view_commands.hpp"
#include "experiments/manoeuvres/pole_top_stance.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb::cli {
namespace {
std::string fixed(double x, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << x;
  return o.str();
}
std::string fixed2(double x) { return fixed(x, 2); }
}  // namespace

void register_sim_commands(CLI::App& app, int& exit_code) {
  struct Opts {
    std::string scenario;
    std::vector<std::string> sets;
    std::uint64_t seed = 0;
    bool json = false;
    std::string trace;
    std::string view;                         // --view FILE.html (experiments/cli/view_commands.cpp)
    double view_hz = analysis::kDefaultViewHz;
  };
  auto opts = std::make_shared<Opts>();
  auto* sim = app.add_subcommand("sim", "run one manoeuvre; exits 0 whenever the simulation ran, whatever its outcome");
  sim->add_option("scenario", opts->scenario, "scenario TOML file")->required();
  sim->add_option("--set", opts->sets, "override a parameter: key=value (repeatable)");
  sim->add_option("--seed", opts->seed, "seed of the run's random generator (perturbations)");
  sim->add_flag("--json", opts->json, "print the full result as one JSON object");
  sim->add_option("--trace", opts->trace, "write time series to this CSV file");
  sim->add_option("--view", opts->view, "write a self-contained 3-D replay of the run to this HTML file");
  sim->add_option("--view-hz", opts->view_hz, "frames per simulated second in the --view page (default 60)");
  sim->callback([opts, &exit_code] {
    RunRequest req{opts->scenario, opts->sets, opts->seed, opts->trace, 0};
    RunJson r = opts->view.empty() ? run_scenario(req) : run_and_write_view(req, opts->view, opts->view_hz);
    if (opts->json) {
      std::cout << r.dump() << "\n";
    } else {
      std::cout << "scenario      " << r["scenario"].get<std::string>() << " (seed " << opts->seed << ")\n"
                << "outcome       " << (r["success"].get<bool>() ? std::string("success")
                                                                 : "failure: " + r["failure_mode"].get<std::string>() +
                                                                       " in stage " + r["failure_stage"].get<std::string>() +
                                                                       " at t = " + r["failure_time_s"].dump() + " s")
                << "\n"
                << "simulated     " << r["sim_time_s"].get<double>() << " s in " << r["steps"].get<long>() << " steps, "
                << r["wall_time_s"].get<double>() << " s wall (" << std::fixed << std::setprecision(0)
                << (r["wall_time_s"].get<double>() > 0 ? r["sim_time_s"].get<double>() / r["wall_time_s"].get<double>() : 0.0)
                << "x real time)\n" << std::defaultfloat << std::setprecision(6)
                << "body final    x " << r["body_final"]["x"].get<double>() << "  y " << r["body_final"]["y"].get<double>()
                << "  z " << r["body_final"]["z"].get<double>() << " m\n"
                << "slip          " << r["slip"]["total_m"].get<double>() << " m total, peak utilisation "
                << r["slip"]["peak_utilization"].get<double>() << "\n"
                << "torque peaks  alpha " << r["torque_peak_nm"]["alpha"].get<double>() << "  beta "
                << r["torque_peak_nm"]["beta"].get<double>() << "  gamma " << r["torque_peak_nm"]["gamma"].get<double>()
                << " N·m\n";
    }
    exit_code = 0;
  });

  struct CheckOpts {
    std::string scenario;
    std::vector<std::string> sets;
    double sample_s = 0.01;
    std::string trace;
  };
  auto copts = std::make_shared<CheckOpts>();
  auto* check = app.add_subcommand(
      "check", "kinematic dry run of a scenario's programme: reach, joint stops and link clearance per stage (no dynamics)");
  check->add_option("scenario", copts->scenario, "scenario TOML file")->required();
  check->add_option("--set", copts->sets, "override a parameter: key=value (repeatable)");
  check->add_option("--sample", copts->sample_s, "sampling period [s]");
  check->add_option("--trace", copts->trace, "write every sample (joint angles, reach margins, closest pair) to this CSV");
  check->callback([copts, &exit_code] {
    CheckStep step;
    const auto rows = check_scenario(copts->scenario, copts->sets, copts->sample_s, copts->trace, &step);
    std::cout << std::left << std::setw(18) << "stage" << std::right << std::setw(8) << "samples" << std::setw(12)
              << "unreachable" << std::setw(12) << "past_stop" << std::setw(14) << "reach_margin" << std::setw(12)
              << "max|alpha|" << std::setw(10) << "jump" << std::setw(9) << "mu*" << std::setw(12) << "clearance"
              << "  closest\n";
    bool bad = false, stops = false, jumps = false;
    constexpr double kJumpDeg = 30;
    constexpr double kAxisM = 0.01, kGapM = 0.001;
    std::string near_axis, off_support;
    for (const auto& r : rows) {
      std::cout << std::left << std::setw(18) << r.stage << std::right << std::setw(8) << r.samples << std::setw(12)
                << r.unreachable << std::setw(12) << r.joint_limit << std::setw(12) << std::fixed << std::setprecision(3)
                << r.min_reach_margin_m << " m" << std::setw(8) << std::setprecision(1) << r.max_abs_alpha_deg << " deg"
                << std::setw(6) << r.max_joint_jump_deg << " deg" << std::setw(9) << friction_text(r.min_friction)
                << std::setw(10) << std::setprecision(3) << (r.min_clearance_m < 1e8 ? r.min_clearance_m : NAN) << " m  "
                << r.closest << (r.min_clearance_m < 1e8 ? " at " + fixed2(r.closest_t) + " s" : "")
                << (r.worst_stop.empty() ? "" : "; past stop: " + r.worst_stop) << std::defaultfloat << "\n";
      bad |= r.unreachable > 0 || r.min_clearance_m < 0;
      stops |= r.joint_limit > 0;
      jumps |= r.max_joint_jump_deg > kJumpDeg;
      if (r.min_axis_m < kAxisM)
        near_axis += "  " + r.stage + ": leg " + std::to_string(r.axis_leg) + " at " + fixed(r.min_axis_m * 1000, 1) + " mm\n";
      if (r.max_support_gap_m > kGapM)
        off_support += "  " + r.stage + ": leg " + std::to_string(r.gap_leg) + " " + fixed(r.max_support_gap_m * 1000, 1) +
                       " mm off its support\n";
    }
    std::cout << (bad ? "the programme reaches out of the workspace or into an obstacle (see above)\n"
                      : "every programmed pose is reachable and clear of obstacles\n");
    if (stops) std::cout << "some programmed joint angles pass the joint stops (past_stop above)\n";
    if (jumps) std::cout << "some programmed joint angles jump by more than " << kJumpDeg
                         << " deg between samples (an IK branch flip: the leg would whip round)\n";
    if (!near_axis.empty())
      std::cout << "some standing feet's targets come within " << fixed(kAxisM * 1000, 0)
                << " mm of their hip's alpha axis (alpha is undefined there: as the body moves, the leg's alpha target can "
                   "swing round and the thigh with it):\n"
                << near_axis;
    if (!off_support.empty())
      std::cout << "some standing feet do not touch their support (more than " << fixed(kGapM * 1000, 0)
                << " mm between the foot's ball and the nearest surface: a foot past a rim hangs in the air):\n"
                << off_support;
    if (step.allowed_s > 0 && step.dt_s > step.allowed_s)
      std::cout << "sim.dt_s = " << format_double(step.dt_s) << " s is above the stable step bound of the stance of "
                << (step.worst_stage.empty() ? std::string("the initial pose") : step.worst_stage) << " ("
                << format_double(step.allowed_s)
                << " s, core/sim/step_bound.hpp): the explicit drive and contact forces can chatter there; lower sim.dt_s\n";
    std::cout << "\n" << statics_meaning() << "(largest per stage; `hexclimb statics` names the binding constraints)\n";
    exit_code = 0;
  });

  struct StanceOpts {
    std::string scenario;
    std::vector<std::string> sets;
    std::vector<double> radii;
    TopStanceQuery q;
    bool ignore_stops = false;
  };
  auto sopts = std::make_shared<StanceOpts>();
  auto* stance = app.add_subcommand(
      "top-stance",
      "can the scenario's robot stand on a pole's top disc at all? scans the final symmetric stance (body horizontal, six "
      "feet on the disc, knee-up legs) for the largest link clearance (no dynamics)");
  stance->add_option("scenario", sopts->scenario, "scenario TOML file (its robot; its pole's radius unless --radius)")->required();
  stance->add_option("--set", sopts->sets, "override a parameter: key=value (repeatable)");
  stance->add_option("--radius", sopts->radii, "disc radii to scan [m] (repeatable; default: the scenario's pole.radius)");
  stance->add_option("--edge-margin", sopts->q.edge_margin_m, "foot centres this far inside the rim [m] (0: one foot radius)");
  stance->add_option("--body-x-range", sopts->q.body_x_range, "body centre scanned over +-this ahead of the axis [m]");
  stance->add_option("--step", sopts->q.step_m, "grid step of body position and foothold radius [m]");
  stance->add_option("--polar-step", sopts->q.polar_step_deg, "grid step of foothold polar angle [deg]");
  stance->add_flag("--ignore-stops", sopts->ignore_stops, "allow joint angles past the stops");
  stance->callback([sopts, &exit_code] {
    const LoadedScenario sc = load_scenario(sopts->scenario, sopts->sets);
    std::vector<double> radii = sopts->radii;
    if (radii.empty())
      for (const Obstacle& o : sc.model.obstacles)
        if (o.kind == ShapeKind::Cylinder) radii.push_back(o.size.x());
    if (radii.empty()) throw InputError(sopts->scenario + ": no pole in this scenario; give --radius");
    if (!(sopts->q.step_m > 0) || !(sopts->q.polar_step_deg > 0))
      throw InputError("--step and --polar-step must be positive");
    TopStanceQuery q = sopts->q;
    q.within_stops = !sopts->ignore_stops;
    for (double radius : radii) {
      q.radius = radius;
      const TopStance s = best_top_stance(sc.model.robot, q);
      std::cout << "disc radius " << fixed(radius, 3) << " m: ";
      if (!s.found) {
        std::cout << "no stance with every foot reachable" << (q.within_stops ? " inside the joint stops" : "") << "\n";
        continue;
      }
      std::cout << (s.clearance_m >= 0 ? "a collision-free stance exists"
                    : s.bound_m < 0    ? "no collision-free stance exists"
                                       : "no collision-free stance found (the single-leg bound leaves room)")
                << " (best single-leg bound "
                << fixed(s.bound_m * 1000, 1) << " mm, " << s.bound_pair << ")\n"
                << "  body centre " << fixed(s.body_z, 3) << " m above the top, " << fixed(s.body_x, 3)
                << " m ahead of the axis\n";
      const char* names[3] = {"rear", "middle", "front"};
      for (int k = 0; k < 3; ++k)
        std::cout << "  " << std::left << std::setw(7) << names[k] << std::right << "feet (" << fixed(s.foot[k].x(), 3) << ", +-"
                  << fixed(std::fabs(s.foot[k].y()), 3) << ") m, alpha " << fixed(s.alpha_deg[k], 1) << " deg\n";
      std::cout << "  whole stance: clearance " << fixed(s.clearance_m * 1000, 1) << " mm (" << s.closest
                << "), support margin " << fixed(s.support_margin_m * 1000, 0) << " mm\n";
    }
    exit_code = 0;
  });

  auto popts = std::make_shared<Opts>();
  auto* params = app.add_subcommand("params", "list every settable key with its resolved value, unit and range");
  params->add_option("scenario", popts->scenario, "scenario TOML file")->required();
  params->add_option("--set", popts->sets, "override a parameter: key=value (repeatable)");
  params->callback([popts, &exit_code] {
    auto rows = list_params(popts->scenario, popts->sets);
    std::size_t wk = 3, wv = 5, wu = 4, wr = 5;
    for (auto& r : rows) {
      wk = std::max(wk, r.key.size());
      wv = std::max(wv, r.value.size());
      wu = std::max(wu, r.unit.size());
      wr = std::max(wr, r.range.size());
    }
    std::cout << std::left << std::setw(wk + 2) << "key" << std::setw(wv + 2) << "value" << std::setw(wu + 2) << "unit"
              << std::setw(wr + 2) << "range" << "description\n";
    for (auto& r : rows)
      std::cout << std::left << std::setw(wk + 2) << r.key << std::setw(wv + 2) << r.value << std::setw(wu + 2) << r.unit
                << std::setw(wr + 2) << r.range << r.doc << "\n";
    exit_code = 0;
  });
}

}  // namespace hexclimb::cli
