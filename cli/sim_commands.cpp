// hexclimb sim | params
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/view_commands.hpp"
#include "experiments/design/design.hpp"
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

// `hexclimb params` table.  Widths count code points (a unit such as "N·m" is one column a
// character), not bytes.
constexpr std::size_t kParamsLineWidth = 200;  // no line of the table is wider
constexpr std::size_t kValueWidth = 40;        // a longer value is cut: its start and its length
constexpr std::size_t kMinDocWidth = 40;       // descriptions wrap at this width at the least

bool continuation_byte(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

std::size_t columns(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += !continuation_byte(c);
  return n;
}

std::string pad(const std::string& s, std::size_t width) {
  const std::size_t n = columns(s);
  return s + std::string(width > n ? width - n : 0, ' ');
}

// The value on one line: line breaks and tabs written as \n, \r, \t.  With `budget`, only
// as many whole characters (escapes) as fit into that many columns.
std::string one_line(const std::string& s, std::size_t budget = std::string::npos) {
  std::string out;
  std::size_t used = 0;
  for (std::size_t i = 0; i < s.size();) {
    std::size_t len = 1;
    while (i + len < s.size() && continuation_byte(s[i + len])) ++len;
    const std::string ch = s[i] == '\n' ? "\\n" : s[i] == '\r' ? "\\r" : s[i] == '\t' ? "\\t" : s.substr(i, len);
    const std::size_t w = columns(ch);
    if (used + w > budget) break;
    out += ch;
    used += w;
    i += len;
  }
  return out;
}

// The value column: the value whole when it fits into kValueWidth columns, else its start and
// its length, e.g. `"# onto_top.1-95: the t ... (5984 chars)` — the length of
// a string is that of its text, without the quotes that to_text() puts round it.
std::string value_cell(const std::string& value, bool& cut) {
  const std::string text = one_line(value);
  cut = columns(text) > kValueWidth;
  if (!cut) return text;
  const bool quoted = value.size() >= 2 && value.front() == '"' && value.back() == '"';
  const std::string tail = " ... (" + std::to_string(columns(value) - (quoted ? 2 : 0)) + " chars)";
  std::string start = one_line(value, kValueWidth - columns(tail));
  while (!start.empty() && start.back() == ' ') start.pop_back();
  return start + tail;
}

// Greedy word wrap into lines of at most `width` columns (a longer word is split).
std::vector<std::string> wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream words(text);
  for (std::string w; words >> w;) {
    while (columns(w) > width) {  // split at a character boundary
      if (!line.empty()) lines.push_back(std::move(line)), line.clear();
      std::size_t cut = 0, n = 0;
      while (n < width) {
        ++cut;
        while (cut < w.size() && continuation_byte(w[cut])) ++cut;
        ++n;
      }
      lines.push_back(w.substr(0, cut));
      w = w.substr(cut);
    }
    if (w.empty()) continue;
    if (line.empty()) line = w;
    else if (columns(line) + 1 + columns(w) <= width) line += " " + w;
    else lines.push_back(std::move(line)), line = w;
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

std::string rstrip(std::string s) {
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

void print_params_table(const std::vector<ParamRow>& rows) {
  struct Cells { std::string key, value, unit, range; };
  std::vector<Cells> cells;
  std::size_t wk = 3, wv = 5, wu = 4, wr = 5;
  bool any_cut = false;
  for (const auto& r : rows) {
    bool cut = false;
    cells.push_back({one_line(r.key), value_cell(r.value, cut), one_line(r.unit), one_line(r.range)});
    any_cut |= cut;
    wk = std::max(wk, columns(cells.back().key));
    wv = std::max(wv, columns(cells.back().value));
    wu = std::max(wu, columns(cells.back().unit));
    wr = std::max(wr, columns(cells.back().range));
  }
  const std::size_t doc_column = wk + wv + wu + wr + 8;
  const std::size_t doc_width = std::max(kMinDocWidth, kParamsLineWidth > doc_column ? kParamsLineWidth - doc_column : 0);
  auto row = [&](const Cells& c, const std::string& doc) {
    const std::vector<std::string> lines = wrap(doc, doc_width);
    std::cout << rstrip(pad(c.key, wk + 2) + pad(c.value, wv + 2) + pad(c.unit, wu + 2) + pad(c.range, wr + 2) + lines[0])
              << "\n";
    for (std::size_t k = 1; k < lines.size(); ++k) std::cout << std::string(doc_column, ' ') << lines[k] << "\n";
  };
  row({"key", "value", "unit", "range"}, "description");
  for (std::size_t i = 0; i < rows.size(); ++i) row(cells[i], rows[i].doc);
  if (any_cut)
    std::cout << "(values longer than " << kValueWidth
              << " characters are cut to their start and length; `hexclimb params --json` prints them whole)\n";
}
}  // namespace

// The overrides of a run of `scenario`: with `design`, the stored design's overlay first (designed
// now if none is stored).  Without it the keys are used as given, and a manoeuvre with a design
// space says on stderr whether its geometry has a stored design.
static std::vector<std::string> with_design(const std::string& scenario, const std::vector<std::string>& sets, bool design) {
  const ScenarioKeys keys = load_params(scenario, sets);
  const DesignSpace* space = design_space(keys.manoeuvre);
  if (!space || (space->not_applicable && !space->not_applicable(keys.params).empty())) {
    if (design) throw InputError("--design: " + scenario + " has no design that applies (manoeuvre " + keys.manoeuvre + ")");
    return sets;
  }
  if (!design) {
    std::string path;
    const std::string digest = design_digest(scenario, sets);
    const bool stored = find_design(scenario, digest, &path).has_value();
    std::cerr << "note: the keys are used as given; " << (stored ? "this geometry's stored design " + path + " is used with --design"
                                                              : "no design of this geometry is stored (digest " + digest +
                                                                    "): --design designs it first")
              << "\n";
    return sets;
  }
  DesignOptions o;
  o.progress = true;
  std::string note;
  const auto ov = designed_overrides(scenario, sets, true, o, &note);
  std::cerr << "design: " << note << "\n";
  return *ov;
}

void register_sim_commands(CLI::App& app, int& exit_code) {
  struct Opts {
    std::string scenario;
    std::vector<std::string> sets;
    std::uint64_t seed = 0;
    bool json = false;
    std::string trace;
    std::string view;                         // --view FILE.html (cli/view_commands.cpp)
    double view_hz = analysis::kDefaultViewHz;
    bool design = false;
  };
  auto opts = std::make_shared<Opts>();
  auto* sim = app.add_subcommand("sim", "run one manoeuvre; exits 0 whenever the simulation ran, whatever its outcome");
  sim->add_option("scenario", opts->scenario, "scenario TOML file")->required();
  sim->add_option("--set", opts->sets, "override a parameter: key=value (repeatable)");
  sim->add_option("--seed", opts->seed, "seed of the run's random generator (perturbations)");
  sim->add_flag("--json", opts->json, "print the full result as one JSON object");
  sim->add_option("--trace", opts->trace, "write time series to this CSV file");
  sim->add_option("--view", opts->view, "write a self-contained 3-D replay of the run to this HTML file");
  sim->add_option("--view-hz", opts->view_hz, "--view: the rate of the steps it chooses its frames from (default 1000: every step at sim.dt_s >= 1 ms)");
  sim->add_flag("--design", opts->design,
                "use the stored design of the scenario's geometry (hexclimb design), designing it first if none is stored");
  sim->callback([opts, &exit_code] {
    RunRequest req{opts->scenario, with_design(opts->scenario, opts->sets, opts->design), opts->seed, opts->trace, 0};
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
    bool design = false;
  };
  auto copts = std::make_shared<CheckOpts>();
  auto* check = app.add_subcommand(
      "check", "kinematic dry run of a scenario's programme: reach, joint stops and link clearance per stage (no dynamics)");
  check->add_option("scenario", copts->scenario, "scenario TOML file")->required();
  check->add_option("--set", copts->sets, "override a parameter: key=value (repeatable)");
  check->add_option("--sample", copts->sample_s, "sampling period [s]");
  check->add_option("--trace", copts->trace, "write every sample (joint angles, reach margins, closest pair) to this CSV");
  check->add_flag("--design", copts->design, "check the stored design of the scenario's geometry (as sim --design)");
  check->callback([copts, &exit_code] {
    CheckStep step;
    const auto rows = check_scenario(copts->scenario, with_design(copts->scenario, copts->sets, copts->design),
                                     copts->sample_s, copts->trace, &step);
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
    if (!step.unbuildable.empty())
      std::cout << "the programme cannot be built (a run is `unreachable` at time 0): " << step.unbuildable
                << "\n  (only the stages before that point are listed above)\n";
    else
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
  params->add_flag("--json", popts->json,
                   "print one JSON object: every key with its whole value, type, unit, range and description");
  params->callback([popts, &exit_code] {
    if (popts->json)
      std::cout << list_params_json(popts->scenario, popts->sets).dump(2) << "\n";
    else
      print_params_table(list_params(popts->scenario, popts->sets));
    exit_code = 0;
  });
}

}  // namespace hexclimb::cli
