// hexclimb balance: the beam's balance law against its model (core/control/balance_design.hpp).
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "core/control/balance_design.hpp"
#include "core/sim/model.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb::cli {

namespace {
std::string pole_text(const std::complex<double>& s) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(3) << s.real() << (s.imag() < 0 ? " - " : " + ") << std::fabs(s.imag()) << "i";
  return os.str();
}
void print_law(const BalancePlant& p, const BalanceParams& law, double duration_s, double swing, const BalanceTimeline& tl) {
  const BalanceFigures f = balance_figures(p, law, duration_s);
  std::cout << std::setprecision(6) << "  gains: c3 " << law.c3 << " N, c4 " << law.c4 << " N*s, c6 " << law.c6 << " N*m/rad, c7 "
            << law.c7 << " N*m*s/rad\n  poles [1/s]:";
  for (const auto& s : f.poles) std::cout << "  " << pole_text(s);
  std::cout << "\n  smallest damping ratio " << f.damping_min << ", bandwidth (largest |s|) " << f.bandwidth_rads
            << " rad/s, slowest decay " << f.slowest_rate << " 1/s\n  linear region: xi_c up to " << f.linear_xi_m * 1000
            << " mm at rest without saturating beta3 (U_max " << p.u_max << " N*m); from 1 mm at rest the pole swings to "
            << f.psi_peak_per_mm << " rad\n  per 1 N*s along y over " << duration_s
            << " s (linear): peak |xi_c| " << f.xi_peak_per_ns * 1000 << " mm, peak |psi| " << f.psi_peak_per_ns
            << " rad, peak |U3 - G3| " << f.u_peak_per_ns << " N*m\n";
  if (f.slowest_rate > 0) {
    const BalancePushLimit lim = balance_push_limit(p, law, duration_s, swing);
    std::cout << "  push limit (saturation, pole swing < " << swing << " rad): " << lim.impulse_ns
              << " N*s (pole to " << lim.psi_peak_rad << " rad, beta3 saturated " << lim.saturated_s
              << " s); beyond it: " << lim.limit << "\n";
    BalancePlant held = p;
    held.roll_k_four = held.roll_c_four = 0;
    const BalancePushLimit cr = balance_push_limit(held, law, duration_s, swing, tl.two_feet_s);
    std::cout << "  push limit in the crossing if four feet held the body (they stand " << tl.two_feet_s
              << " s after the push's start): " << cr.impulse_ns << " N*s (pole to " << cr.psi_peak_rad
              << " rad); beyond it: " << cr.limit << "\n";
    const BalancePushLimit c4 = balance_push_limit(p, law, duration_s, swing, tl.two_feet_s, tl.four_feet_s, tl.next_two_feet_s);
    std::cout << "  push limit in the crossing with the four-foot roll (k " << p.roll_k_four << " N*m/rad, c " << p.roll_c_four
              << " N*m*s/rad; four feet for " << tl.four_feet_s << " s, then the next step's two-foot law for " << tl.next_two_feet_s
              << " s): " << c4.impulse_ns << " N*s (pole to " << c4.psi_peak_rad << " rad, beta3 saturated " << c4.saturated_s
              << " s); beyond it: " << c4.limit << "\n";
  }
}
}  // namespace

void register_balance_commands(CLI::App& app, int& exit_code) {
  struct Opts {
    std::string scenario;
    std::vector<std::string> sets;
    std::string stage = "cross.2.a";
    double duration_s = 0.1;
    double swing_rad = 0.77;
    std::vector<double> poles;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("balance",
                               "the beam's balance law against its linear two-foot model: the plant, the law's closed-loop "
                               "poles, linear region and push limit, and the design (core/control/balance_design.hpp)");
  c->add_option("scenario", o->scenario, "scenario TOML file (a beam)")->required();
  c->add_option("--set", o->sets, "override a parameter: key=value (repeatable)");
  c->add_option("--stage", o->stage, "the two-foot stage whose middle is linearised (default cross.2.a)");
  c->add_option("--duration", o->duration_s, "the push's duration [s] (default 0.1)");
  c->add_option("--swing-limit", o->swing_rad, "the pole's swing range [rad] (default 0.77: the balance foot reaches the ledge)");
  c->add_option("--poles", o->poles, "design instead at these poles: re1 im1 re2 im2 (two conjugate pairs) [1/s]")->expected(4);
  c->callback([o, &exit_code] {
    const LoadedScenario sc = load_scenario(o->scenario, o->sets);
    const Model& m = sc.model;
    const Stance st = mid_stage_stance(m, o->stage);
    BalancePlant p = balance_plant(m.robot, st, m.drives.cls[1]);
    const BalanceTimeline tl = crossing_timeline(m, o->stage);
    four_foot_roll(m.robot, mid_stage_stance(m, tl.body_stage), m.drives.cls, m.sim.design_contact_stiffness, &p);
    std::cout << std::setprecision(6) << "plant at the middle of " << o->stage << ":\n  I_O " << p.inertia_theta
              << " kg*m^2, I_p " << p.inertia_pole << " kg*m^2, I_c " << p.inertia_cross << " kg*m^2, K = m g h "
              << p.gravity_k << " N*m/rad, dxi/dtheta " << p.xi_per_rad << " m, the stance's own xi_c " << p.xi_stance_m * 1000 << " mm, push arm " << p.push_arm_m
              << " m, c_e " << p.c_e << " N*m*s/rad\n  support line through (" << p.world_p_line.transpose() << ") along ("
              << p.world_u_line.transpose() << ")\n";
    std::cout << "the scenario's law:\n";
    print_law(p, m.balance, o->duration_s, o->swing_rad, tl);
    auto poles = designed_balance_poles();
    if (o->poles.size() == 4) {
      using C = std::complex<double>;
      poles = {C(o->poles[0], -o->poles[1]), C(o->poles[0], o->poles[1]), C(o->poles[2], -o->poles[3]), C(o->poles[2], o->poles[3])};
    }
    std::cout << "the design at the poles" << (o->poles.size() == 4 ? " given" : " of designed_balance_poles()") << ":\n";
    print_law(p, place_balance_poles(p, poles, m.balance), o->duration_s, o->swing_rad, tl);
    exit_code = 0;
  });
}

}  // namespace hexclimb::cli
