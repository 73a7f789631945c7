#include "core/statics/programme_statics.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <tuple>

#include "core/kinematics/leg.hpp"
#include "core/kinematics/robot_points.hpp"

namespace hexclimb {

namespace {

constexpr double kTouchTolM = 0.01;   ///< a standing foot's centre is this close to touching a surface [m]
constexpr double kChordEndM = 1e-6;   ///< a swing foot this close to its chord end is on the surface [m]

std::string format_time(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", t);
  return b;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::string standing_feet(const Stance& s) {
  std::string out;
  for (int leg = 0; leg < kLegs; ++leg)
    if (s.standing[leg]) out += (out.empty() ? "" : " ") + std::to_string(leg + 1);
  return out.empty() ? "-" : out;
}

namespace {
/// The statics' sample times of a programme: t = k · sample_s up to its end, plus the middle
/// of any stage no grid time falls in.
std::vector<double> sample_times(const Programme& prog, double sample_s) {
  if (!(sample_s > 0)) throw std::invalid_argument("programme_stances: sample_s must be positive");
  std::vector<double> times;
  const double end = prog.end_time();
  for (long k = 0;; ++k) {
    const double t = double(k) * sample_s;
    if (t > end + 1e-12) break;
    times.push_back(t);
  }
  std::vector<int> hits(prog.stages.size(), 0);
  for (double t : times) ++hits[prog.stage_at(t)];
  for (std::size_t st = 0; st < prog.stages.size(); ++st)
    if (!hits[st]) times.push_back((prog.stages[st].t0 + prog.stages[st].t1) / 2);
  std::sort(times.begin(), times.end());
  return times;
}
}  // namespace

ProgrammeStances programme_stances(const Model& m, double sample_s) {
  ProgrammeStances out;
  const Programme& prog = m.programme;
  if (prog.stages.empty()) {
    out.no_stances = "the programme has no stage";
    return out;
  }
  const std::vector<double> times = sample_times(prog, sample_s);
  std::array<double, kLegs> alpha_hint{};  // the simulation's initial IK starts from α = 0
  for (double t : times) {
    StaticsSample smp;
    smp.t_s = t;
    const ProgrammedState ps = prog.eval(t);
    smp.stage = ps.stage;
    const Stage& st = prog.stages[ps.stage];
    Stance& s = smp.stance;
    s.world_p_body = ps.body.p;
    s.world_q_body = ps.body.q;
    const Eigen::Matrix3d R = ps.body.q.toRotationMatrix();
    for (int leg = 0; leg < kLegs; ++leg) {
      const LegPlan& lp = st.legs[leg];
      Eigen::Vector3d foot;
      bool on_support;
      if (lp.mode == LegMode::Stance) {
        foot = lp.foothold - lp.press;  // the press is servo error the surface stops
        on_support = true;
      } else if (lp.carried) {  // held with the body, off any support
        foot = carried_point(ps.body, lp.body_target).p;
        on_support = false;
      } else {
        const StepCycle c = stopped_by_support(lp.swing);
        foot = step_cycle(c, std::min(t, st.t1), st.t0, st.t1 - st.t0).p;
        on_support = (foot - c.A).norm() <= kChordEndM || (foot - c.B).norm() <= kChordEndM;
      }
      const Eigen::Vector3d target = R.transpose() * (foot - ps.body.p) - m.robot.body_p_attach[leg];
      const IkResult ik = leg_ik(leg_geometry(m.robot, leg), target, alpha_hint[leg], lp.straighten);
      alpha_hint[leg] = ik.q[0];
      s.q[leg] = ik.q;
      if (ik.status != IkStatus::Ok && smp.unreachable_leg < 0) smp.unreachable_leg = leg;
      if (!on_support) continue;
      // The surface under the foot: the nearest one, if the ball (nearly) touches it.
      const NearestSurface near = nearest_surface(m.obstacles, foot);
      const SurfaceQuery& q = near.q;
      if (near.index < 0 || std::fabs(q.distance - m.robot.p.foot_radius) > kTouchTolM) continue;
      s.standing[leg] = true;
      s.world_p_contact[leg] = foot - q.distance * q.normal;
      s.world_n[leg] = q.normal;
    }
    if (out.samples.empty() && smp.unreachable_leg >= 0) {
      out.no_stances = "initial stance: foot of leg " + std::to_string(smp.unreachable_leg + 1) + " is out of reach";
      return out;
    }
    out.samples.push_back(std::move(smp));
  }
  return out;
}

StaticsInput statics_input(const Model& m, const ProgrammeStaticsOptions& opts) {
  StaticsInput in;
  in.robot = m.robot;
  in.u_max = drive_limits(m.drives, m.perturb);
  for (const Stage& s : m.programme.stages) {
    in.stage_names.push_back(s.name);
    in.stage_times.push_back({s.t0, s.t1});
  }
  in.stances = programme_stances(m, opts.sample_s);
  in.opts = opts;
  return in;
}

namespace {
/// Two independent 64-bit lanes of a bijective mix (SplitMix64's finaliser) over every word.
struct Digest {
  std::uint64_t a = 0x243f6a8885a308d3ULL, b = 0x13198a2e03707344ULL;
  static std::uint64_t mix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  }
  void word(std::uint64_t w) {
    a = mix(a ^ w);
    b = mix(b + (w ^ 0xa4093822299f31d0ULL) * 0xff51afd7ed558ccdULL);
  }
  void num(double x) {
    std::uint64_t w;
    std::memcpy(&w, &x, sizeof w);
    word(w);
  }
  void vec(const Eigen::Vector3d& v) { num(v.x()), num(v.y()), num(v.z()); }
  void str(const std::string& s) {
    word(s.size());
    for (unsigned char c : s) word(c);
  }
  struct Fields {  // RobotParams::fields visitor
    Digest* d;
    template <class T>
    void operator()(const std::string& key, T& value, const std::string&, double, double, const std::string&) {
      d->str(key);
      d->num(double(value));
    }
  };
  std::string hex() const {
    char out[33];
    std::snprintf(out, sizeof out, "%016llx%016llx", static_cast<unsigned long long>(a), static_cast<unsigned long long>(b));
    return out;
  }
};
}  // namespace

std::string statics_digest(const StaticsInput& in) {
  Digest d;
  d.str("hexclimb statics 1");
  RobotParams p = in.robot.p;
  Digest::Fields f{&d};
  p.fields(f);
  for (double u : in.u_max) d.num(u);
  d.word(in.stage_names.size());
  for (std::size_t k = 0; k < in.stage_names.size(); ++k) {
    d.str(in.stage_names[k]);
    d.num(in.stage_times[k][0]);
    d.num(in.stage_times[k][1]);
  }
  d.str(in.stances.no_stances);
  d.word(in.stances.samples.size());
  for (const StaticsSample& s : in.stances.samples) {
    d.num(s.t_s);
    d.word(std::uint64_t(s.stage));
    d.word(std::uint64_t(s.unreachable_leg + 1));
    d.vec(s.stance.world_p_body);
    d.num(s.stance.world_q_body.w());
    d.vec(s.stance.world_q_body.vec());
    for (int leg = 0; leg < kLegs; ++leg) {
      d.vec(s.stance.q[leg]);
      d.word(s.stance.standing[leg]);
      if (!s.stance.standing[leg]) continue;
      d.vec(s.stance.world_p_contact[leg]);
      d.vec(s.stance.world_n[leg]);
    }
  }
  d.num(in.opts.sample_s);
  d.vec(in.opts.world_gravity);
  d.word(std::uint64_t(in.opts.lp.pyramid_sides));
  d.word(in.opts.lp.torque_limits);
  return d.hex();
}

namespace {
/// The order in which programme_statics visits the samples: stage by stage; within a stage
/// every 16th sample first, then every 4th, then the rest, each level in time order.  The
/// stage's largest μ* is then found early, and most samples only confirm that they stay at
/// or below it — one feasibility question, usually answered by the previous basis — where
/// in time order a μ* that grows through a stage raises the maximum at nearly every sample,
/// each rise a gallop and a bisection.
std::vector<std::size_t> search_order(const std::vector<StaticsSample>& samples) {
  struct Key {
    int stage, level;
    std::size_t index;
  };
  std::vector<Key> keys;
  int stage = -1, at = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    at = samples[k].stage == stage ? at + 1 : 0;
    stage = samples[k].stage;
    keys.push_back({stage, at % 16 == 0 ? 0 : at % 4 == 0 ? 1 : 2, k});
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    return std::tie(a.stage, a.level, a.index) < std::tie(b.stage, b.level, b.index);
  });
  std::vector<std::size_t> out;
  for (const Key& k : keys) out.push_back(k.index);
  return out;
}
}  // namespace

std::string statics_key(const Model& m, const ProgrammeStaticsOptions& opts) {
  Digest d;
  d.str("hexclimb statics key 1");
  RobotParams p = m.robot.p;  // the robot model is made from its parameters
  Digest::Fields f{&d};
  p.fields(f);
  for (double u : drive_limits(m.drives, m.perturb)) d.num(u);
  d.word(m.obstacles.size());
  for (const Obstacle& o : m.obstacles) {  // where the surfaces are (their friction does not enter)
    d.str(o.name);
    d.word(std::uint64_t(o.kind));
    d.vec(o.centre);
    d.vec(o.size);
    d.num(o.heading_rad);
    if (o.kind == ShapeKind::Corner) d.num(o.dihedral_rad);
  }
  const Programme& prog = m.programme;
  d.word(prog.stages.size());
  for (const Stage& st : prog.stages) {
    d.str(st.name);
    d.num(st.t0);
    d.num(st.t1);
    for (const LegPlan& lp : st.legs) {
      d.word(std::uint64_t(lp.mode));
      d.word(lp.straighten);
      d.vec(lp.foothold);
      d.vec(lp.press);
      const StepCycle& c = lp.swing;
      d.vec(c.A), d.vec(c.B), d.vec(c.e_n), d.num(c.height_m), d.vec(c.press_A), d.vec(c.press_B);
      d.num(c.press_fraction), d.num(c.chord_window), d.vec(c.normal_A), d.num(c.shear_share);
      if (lp.carried) d.str("carried"), d.vec(lp.body_target);  // (absent before carried legs: keys unchanged)
    }
  }
  // The body path is a function: its poses where the statics sample it.
  if (!prog.stages.empty())
    for (double t : sample_times(prog, opts.sample_s)) {
      const Stage& st = prog.stages[prog.stage_at(t)];
      const BodyPose b = st.body(std::min(t, st.t1));
      d.num(t);
      d.vec(b.p);
      d.num(b.q.w());
      d.vec(b.q.vec());
    }
  d.num(opts.sample_s);
  d.vec(opts.world_gravity);
  d.word(std::uint64_t(opts.lp.pyramid_sides));
  d.word(opts.lp.torque_limits);
  return d.hex();
}

ProgrammeStatics programme_statics(const StaticsInput& in) {
  ProgrammeStatics out;
  for (std::size_t k = 0; k < in.stage_names.size(); ++k) {
    StageStatics s;
    s.name = in.stage_names[k];
    s.t0 = in.stage_times[k][0];
    s.t1 = in.stage_times[k][1];
    out.stages.push_back(std::move(s));
  }
  if (in.stances.samples.empty()) {
    out.reason = "no stances: " + (in.stances.no_stances.empty() ? std::string("nothing sampled") : in.stances.no_stances);
    return out;
  }
  StaticsSolver solver(in.opts.lp);
  struct Worst {
    long lattice = -1;             ///< the stage's largest μ* so far on the lattice, −1 none yet
    long rise = 256;               ///< its last rise, the first step of the next search (at first 0.0256,
                                   ///< about a rise between the coarse samples of a stage)
    bool infinite = false;
    const StaticsSample* at = nullptr;
    LeastFriction r;
  };
  std::vector<Worst> worst(out.stages.size());
  auto unreachable = [](const StaticsSample& smp) {
    LeastFriction r;
    r.reason = "leg " + std::to_string(smp.unreachable_leg + 1) + ": programmed foot out of reach";
    return r;
  };
  for (const std::size_t k : search_order(in.stances.samples)) {
    const StaticsSample& smp = in.stances.samples[k];
    ++out.stages[smp.stage].samples;
    Worst& w = worst[smp.stage];
    // A sample earlier than the stage's worst so far must be asked whether it reaches that
    // worst (the stage's bound is reported where it first occurs); a later one only whether
    // it exceeds it.
    const bool earlier = w.at && smp.t_s < w.at->t_s;
    if (w.infinite) {
      if (!earlier) continue;
      if (smp.unreachable_leg >= 0) {
        w.at = &smp;
        w.r = unreachable(smp);
        continue;
      }
      const StaticsProblem p = stance_problem(in.robot, in.u_max, smp.stance, in.opts.world_gravity);
      if (solver.feasible(p, INFINITY)) continue;
      w.at = &smp;
      w.r = solver.least_friction(p);  // infinite: finds the reason
      continue;
    }
    if (smp.unreachable_leg >= 0) {
      w.infinite = true;
      w.at = &smp;
      w.r = unreachable(smp);
      continue;
    }
    const StaticsProblem p = stance_problem(in.robot, in.u_max, smp.stance, in.opts.world_gravity);
    // Earlier: feasible one lattice point below the worst means below it; else the search
    // above that point gives the exact lattice point, the worst itself when it ties.
    const long hint = earlier ? std::max(0L, w.lattice - 1) : w.lattice;
    LeastFriction r = solver.least_friction(p, hint, w.rise);
    if (r.at_most) continue;
    if (std::isinf(r.mu)) {
      w.infinite = true;
      w.at = &smp;
      w.r = std::move(r);
    } else if (r.lattice > w.lattice || (earlier && r.lattice == w.lattice)) {
      if (w.lattice >= 0 && r.lattice > w.lattice) w.rise = r.lattice - w.lattice;
      w.lattice = r.lattice;
      w.at = &smp;
      w.r = std::move(r);
    }
  }
  int worst_stage = -1;
  for (std::size_t k = 0; k < out.stages.size(); ++k) {
    StageStatics& st = out.stages[k];
    Worst& w = worst[k];
    if (!w.at) continue;  // no sample in this stage (cannot happen: every stage is sampled)
    st.time_s = w.at->t_s;
    st.standing = standing_feet(w.at->stance);
    if (w.infinite) {
      st.min_friction = INFINITY;
      st.binding = w.r.reason;
    } else {
      st.min_friction = w.r.mu;
      if (w.lattice == 0) {
        st.binding = "none";
      } else {
        const StaticsProblem p = stance_problem(in.robot, in.u_max, w.at->stance, in.opts.world_gravity);
        std::vector<std::string> b = solver.binding(p, w.r);
        if (b.empty()) {
          b = active_constraints(p, w.r.forces, w.r.mu, in.opts.lp);
          st.binding = "together: " + (b.empty() ? std::string("?") : join(b));
        } else {
          st.binding = join(b);
        }
      }
    }
    if (worst_stage < 0 || st.min_friction > out.stages[worst_stage].min_friction) worst_stage = int(k);
  }
  const StageStatics& ws = out.stages[worst_stage];
  out.min_friction = ws.min_friction;
  out.reason = ws.name + " at " + format_time(ws.time_s) + " s: " + ws.binding;
  out.lps = solver.lps();
  out.certified = solver.certified();
  return out;
}

ProgrammeStatics programme_statics(const Model& m, const ProgrammeStaticsOptions& opts) {
  return programme_statics(statics_input(m, opts));
}

std::vector<SampleStatics> sample_statics(const StaticsInput& in) {
  std::vector<SampleStatics> out;
  StaticsSolver solver(in.opts.lp);
  for (const StaticsSample& smp : in.stances.samples) {
    if (smp.unreachable_leg >= 0) {
      out.push_back({INFINITY, "leg " + std::to_string(smp.unreachable_leg + 1) + ": programmed foot out of reach"});
      continue;
    }
    const LeastFriction r = solver.least_friction(stance_problem(in.robot, in.u_max, smp.stance, in.opts.world_gravity));
    out.push_back({r.mu, r.reason});
  }
  return out;
}

}  // namespace hexclimb
