#include "analysis/view.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/kinematics/leg.hpp"
#include "core/sim/params.hpp"

namespace hexclimb::analysis {

namespace view_assets {
extern const char* const viewer_html;  // analysis/view/viewer.html, embedded by cmake/embed_view.cmake
extern const char* const viewer_js;    // analysis/view/viewer.js
}  // namespace view_assets

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return {};
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

nlohmann::json json_vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

const char* kind_name(ShapeKind k) {
  switch (k) {
    case ShapeKind::Ground: return "ground";
    case ShapeKind::Cylinder: return "cylinder";
    case ShapeKind::Box: return "box";
    case ShapeKind::Corner: return "corner";
  }
  return "?";
}

/// Frames at `hz` (the first step at or after each k/hz), and always the last one.
std::vector<const Frame*> resample(const std::vector<Frame>& all, double hz) {
  std::vector<const Frame*> out;
  if (all.empty()) return out;
  double next = all.front().t;
  const double tol = 1e-9;
  for (const Frame& f : all)
    if (f.t >= next - tol) {
      out.push_back(&f);
      while (next <= f.t + tol) next += 1.0 / hz;
    }
  if (out.back() != &all.back()) out.push_back(&all.back());
  return out;
}

// ---------------------------------------------------------------- the frames' data
// Each column is quantised (a fixed scale per column) and written as the integer differences
// from the previous frame, each as a zigzag varint in URL-safe base64 letters (5 bits a letter,
// the sixth says another follows: a difference within ±15 is one letter); the page sums them up
// and multiplies by the scale (viewer.js: decodeFrames), which gives the same doubles as decode()
// here.
struct Column {
  const char* key;
  int k;         ///< numbers per frame
  double scale;  ///< one unit of the integers
};
constexpr Column kT{"t", 1, 1e-6}, kBp{"bp", 3, 1e-4}, kBq{"bq", 4, 1e-5}, kPp{"pp", 3, 1e-4},
    kPq{"pq", 4, 1e-5}, kQ{"q", kJoints, 1e-4}, kFu{"fu", kLegs, 1e-2},
    kFf{"ff", 3 * kLegs, 0.5};

/// The integers of one frame, column by column (in kColumns' order).
struct QFrame {
  std::vector<std::int64_t> v;
};
constexpr std::array<const Column*, 8> kColumns{&kT, &kBp, &kBq, &kPp, &kPq, &kQ, &kFu, &kFf};
constexpr int kWidth = 1 + 3 + 4 + 3 + 4 + kJoints + kLegs + 3 * kLegs;
constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

void put_varint(std::string& out, std::int64_t x) {
  std::uint64_t z = (std::uint64_t(x) << 1) ^ std::uint64_t(x >> 63);  // zigzag: 0, -1, 1, -2, … → 0, 1, 2, 3, …
  do {
    const unsigned low = unsigned(z & 31);
    z >>= 5;
    out += kDigits[low | (z ? 32u : 0u)];
  } while (z);
}

std::int64_t quantise(double x, double scale) { return std::isfinite(x) ? std::llround(x / scale) : 0; }

/// A step's values for the page; its forces and utilisations those of `shown` (smoothed).
std::vector<double> raw_values(const Frame& f, const ViewPose& shown) {
  std::vector<double> v;
  v.reserve(kWidth);
  v.push_back(f.t);
  auto vec3 = [&](const Eigen::Vector3d& x) { v.insert(v.end(), {x.x(), x.y(), x.z()}); };
  auto quat4 = [&](const Eigen::Quaterniond& q) { v.insert(v.end(), {q.w(), q.x(), q.y(), q.z()}); };
  vec3(f.body_p);
  quat4(f.body_q);
  vec3(f.body_p_prog);
  quat4(f.body_q_prog);
  v.insert(v.end(), f.q.begin(), f.q.end());
  for (int l = 0; l < kLegs; ++l) v.push_back(shown.utilization[l]);
  for (int l = 0; l < kLegs; ++l) vec3(shown.force[l]);
  return v;
}

QFrame quantise_frame(const Frame& f, const ViewPose& shown) {
  const std::vector<double> raw = raw_values(f, shown);
  QFrame q;
  q.v.reserve(kWidth);
  std::size_t at = 0;
  for (const Column* c : kColumns)
    for (int i = 0; i < c->k; ++i) q.v.push_back(quantise(raw[at++], c->scale));
  return q;
}

double decode(std::int64_t n, double scale) { return double(n) * scale; }

/// Appends frame `q` to `f` decoded, as the page decodes it.
void append_decoded(ViewFrames& f, const QFrame& q) {
  std::size_t at = 0;
  auto take = [&](const Column& c, std::vector<double>& out) {
    for (int i = 0; i < c.k; ++i) out.push_back(decode(q.v[at++], c.scale));
  };
  take(kT, f.t);
  take(kBp, f.bp);
  take(kBq, f.bq);
  take(kPp, f.pp);
  take(kPq, f.pq);
  take(kQ, f.q);
  take(kFu, f.fu);
  take(kFf, f.ff);
}

/// The changes of a state shown as it is (the stage; each foot's contact: leg·3 + 0 air, 1 contact,
/// 2 sliding), from every step of the run: the page shows a change from its step's time on, in µs
/// rounded down, so that a step shows its own state.  Written as {"n":N,"t":"…","v":"…"}, the
/// times' differences and the values as varints.
struct Changes {
  std::vector<std::int64_t> t_us;
  std::vector<int> v;
};
std::int64_t change_us(double t) {
  auto n = std::int64_t(std::floor(t / kT.scale));
  while (decode(n, kT.scale) > t) --n;
  return n;
}
int contact_state(const Frame::Foot& f) { return f.contact ? (f.sliding ? 2 : 1) : 0; }
Changes stage_changes(const std::vector<Frame>& all) {
  Changes c;
  for (std::size_t s = 0; s < all.size(); ++s)
    if (s == 0 || all[s].stage != all[s - 1].stage) c.t_us.push_back(change_us(all[s].t)), c.v.push_back(all[s].stage);
  return c;
}
Changes contact_changes(const std::vector<Frame>& all) {
  Changes c;
  for (std::size_t s = 0; s < all.size(); ++s)
    for (int l = 0; l < kLegs; ++l) {
      const int st = contact_state(all[s].feet[l]);
      if (s == 0 || st != contact_state(all[s - 1].feet[l])) c.t_us.push_back(change_us(all[s].t)), c.v.push_back(3 * l + st);
    }
  return c;
}
std::string changes_json(const Changes& c) {
  std::string t, v;
  std::int64_t prev = 0;
  for (std::size_t i = 0; i < c.v.size(); ++i) {
    put_varint(t, c.t_us[i] - prev);
    prev = c.t_us[i];
    put_varint(v, c.v[i]);
  }
  return "{\"n\":" + std::to_string(c.v.size()) + ",\"t\":\"" + t + "\",\"v\":\"" + v + "\"}";
}

/// {"n":K,"changes":{…},"t":{"k":1,"s":1e-06,"d":"AAgB…"},...}: the kept frames' columns.
std::string frames_json(const std::vector<const QFrame*>& kept, const std::vector<Frame>& all) {
  std::string out = "{\"n\":" + std::to_string(kept.size());
  out += ",\"changes\":{\"stage\":" + changes_json(stage_changes(all)) + ",\"contact\":" + changes_json(contact_changes(all)) + "}";
  std::size_t at = 0;
  for (const Column* c : kColumns) {
    char head[96];
    std::snprintf(head, sizeof head, ",\"%s\":{\"k\":%d,\"s\":%.17g,\"d\":\"", c->key, c->k, c->scale);
    out += head;
    std::vector<std::int64_t> prev(std::size_t(c->k), 0);
    for (const QFrame* q : kept)
      for (int i = 0; i < c->k; ++i) {
        const std::int64_t x = q->v[at + std::size_t(i)];
        put_varint(out, x - prev[std::size_t(i)]);
        prev[std::size_t(i)] = x;
      }
    out += "\"}";
    at += std::size_t(c->k);
  }
  return out + "}";
}

/// The simulated feet (ball centres, 0.1 mm) at about 50 of the kept frames, for the page's
/// self-test (the feet it draws by the leg kinematics stand where the simulation put them):
/// {"i":[frame indices],"p":[x, y, z of each foot, frame after frame]}.
std::string feet_check_json(const std::vector<const Frame*>& kept_frames) {
  std::string i = "[", p = "[";
  const std::size_t n = kept_frames.size(), stride = std::max<std::size_t>(1, n / 50);
  char buf[48];
  for (std::size_t k = 0; k < n; k += stride) {
    if (k) i += ',';
    i += std::to_string(k);
    for (const auto& ft : kept_frames[k]->feet)
      for (int c = 0; c < 3; ++c) {
        if (p.size() > 1) p += ',';
        std::snprintf(buf, sizeof buf, "%.4f", ft.p[c]);
        p += buf;
      }
  }
  return "{\"i\":" + i + "],\"p\":" + p + "]}";
}

Eigen::Vector3d vec_at(const std::vector<double>& a, std::size_t i) { return {a[3 * i], a[3 * i + 1], a[3 * i + 2]}; }
Eigen::Quaterniond quat_at(const std::vector<double>& a, std::size_t i) {
  return Eigen::Quaterniond(a[4 * i], a[4 * i + 1], a[4 * i + 2], a[4 * i + 3]);
}
Eigen::Vector3d lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double u) {
  Eigen::Vector3d o;
  for (int c = 0; c < 3; ++c) o[c] = a[c] * (1 - u) + b[c] * u;
  return o;
}
/// viewer.js quatAt: normalised lerp on the shorter arc.
Eigen::Quaterniond nlerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double u) {
  const double dot = a.w() * b.w() + a.x() * b.x() + a.y() * b.y() + a.z() * b.z(), s = dot < 0 ? -1 : 1;
  const double w = a.w() * (1 - u) + s * b.w() * u, x = a.x() * (1 - u) + s * b.x() * u,
               y = a.y() * (1 - u) + s * b.y() * u, z = a.z() * (1 - u) + s * b.z() * u;
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  return Eigen::Quaterniond(w / n, x / n, y / n, z / n);
}

void legs_of(ViewPose& p, const RobotModel& robot, const std::array<double, kJoints>& q) {
  const Eigen::Matrix3d R = p.body_q.toRotationMatrix();
  for (int l = 0; l < kLegs; ++l) {
    const LegGeometry g{robot.p.l1, robot.p.l2, robot.side[l]};
    const Eigen::Vector3d ql(q[3 * l], q[3 * l + 1], q[3 * l + 2]);
    p.knee[l] = p.body_p + R * (robot.body_p_attach[l] + leg_knee(g, ql));
    p.foot[l] = p.body_p + R * (robot.body_p_attach[l] + leg_fk(g, ql));
  }
}

/// The page's pose between kept frames i and j at fraction u (viewer.js fullState and draw).
ViewPose pose_between(const ViewFrames& f, const RobotModel& robot, std::size_t i, std::size_t j, double u) {
  ViewPose p;
  p.body_p = lerp(vec_at(f.bp, i), vec_at(f.bp, j), u);
  p.body_q = nlerp(quat_at(f.bq, i), quat_at(f.bq, j), u);
  p.prog_p = lerp(vec_at(f.pp, i), vec_at(f.pp, j), u);
  p.prog_q = nlerp(quat_at(f.pq, i), quat_at(f.pq, j), u);
  std::array<double, kJoints> q{};
  for (int c = 0; c < kJoints; ++c) q[c] = f.q[i * kJoints + c] * (1 - u) + f.q[j * kJoints + c] * u;
  legs_of(p, robot, q);
  for (int l = 0; l < kLegs; ++l) {
    p.utilization[l] = f.fu[i * kLegs + l] * (1 - u) + f.fu[j * kLegs + l] * u;
    p.force[l] = lerp(vec_at(f.ff, i * kLegs + l), vec_at(f.ff, j * kLegs + l), u);
  }
  return p;
}

/// Largest distance between the corners of two poses of a box of half-sizes h.
double box_error(const Eigen::Vector3d& pa, const Eigen::Quaterniond& qa, const Eigen::Vector3d& pb,
                 const Eigen::Quaterniond& qb, const Eigen::Vector3d& h) {
  const Eigen::Matrix3d Ra = qa.toRotationMatrix(), Rb = qb.toRotationMatrix();
  double worst = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(c & 1 ? h.x() : -h.x(), c & 2 ? h.y() : -h.y(), c & 4 ? h.z() : -h.z());
    worst = std::max(worst, (pa + Ra * corner - pb - Rb * corner).norm());
  }
  return worst;
}

struct PoseError {
  double pose_m = 0, force_n = 0, util = 0;
};
PoseError pose_error(const ViewPose& shown, const ViewPose& truth, const Eigen::Vector3d& half) {
  PoseError e;
  e.pose_m = std::max(box_error(shown.body_p, shown.body_q, truth.body_p, truth.body_q, half),
                      box_error(shown.prog_p, shown.prog_q, truth.prog_p, truth.prog_q, half));
  for (int l = 0; l < kLegs; ++l) {
    e.pose_m = std::max({e.pose_m, (shown.knee[l] - truth.knee[l]).norm(), (shown.foot[l] - truth.foot[l]).norm()});
    e.force_n = std::max(e.force_n, (shown.force[l] - truth.force[l]).norm());
    e.util = std::max(e.util, std::abs(shown.utilization[l] - truth.utilization[l]));
  }
  return e;
}

/// The contact forces and utilisations of `truth` replaced by their means over the steps within
/// ±window/2 of each step: what a view follows (a step-to-step chatter of a contact is not shown).
void smooth_forces(std::vector<ViewPose>& truth, const std::vector<Frame>& all, double window_s) {
  const std::size_t n = truth.size();
  if (!(window_s > 0) || n < 2) return;
  std::vector<std::array<double, 4 * kLegs>> sum(n + 1);
  sum[0].fill(0);
  for (std::size_t s = 0; s < n; ++s) {
    sum[s + 1] = sum[s];
    for (int l = 0; l < kLegs; ++l) {
      for (int c = 0; c < 3; ++c) sum[s + 1][4 * l + c] += truth[s].force[l][c];
      sum[s + 1][4 * l + 3] += truth[s].utilization[l];
    }
  }
  std::size_t lo = 0, hi = 0;  // the window of step s: [lo, hi)
  for (std::size_t s = 0; s < n; ++s) {
    while (all[lo].t < all[s].t - window_s / 2 - 1e-12) ++lo;
    while (hi < n && all[hi].t <= all[s].t + window_s / 2 + 1e-12) ++hi;
    const double k = double(hi - lo);
    for (int l = 0; l < kLegs; ++l) {
      for (int c = 0; c < 3; ++c) truth[s].force[l][c] = (sum[hi][4 * l + c] - sum[lo][4 * l + c]) / k;
      truth[s].utilization[l] = (sum[hi][4 * l + 3] - sum[lo][4 * l + 3]) / k;
    }
  }
}

/// The kept frames: among the candidates (the run's frames at hz, their data quantised as the page
/// has it), greedily the farthest next frame such that every step of the run in between, drawn by
/// interpolating the two, is within the tolerance of its own pose.  Always the first and the last.
/// (The stage and the feet's contact states are lists of their changes, exact at every step.)
std::vector<std::size_t> choose_kept(const std::vector<const Frame*>& cand, const ViewFrames& dec,
                                     const std::vector<Frame>& all, const std::vector<ViewPose>& truth,
                                     const RobotModel& robot, const ViewTolerance& tol, double weight_n) {
  const std::size_t n = cand.size();
  std::vector<std::size_t> kept{0};
  if (n <= 1) return kept;
  // Index in `all` of each candidate.
  std::vector<std::size_t> at(n);
  for (std::size_t c = 0; c < n; ++c) at[c] = std::size_t(cand[c] - all.data());
  const Eigen::Vector3d half(robot.p.a / 2, robot.p.b / 2, robot.p.c / 2);
  const double force_tol = tol.force_share * weight_n, util_tol = tol.utilization;
  auto valid = [&](std::size_t a, std::size_t b) {
    if (b == a + 1) return true;
    const double ta = dec.t[a], tb = dec.t[b];
    for (std::size_t s = at[a]; s <= at[b]; ++s) {
      const double u = std::min(1.0, std::max(0.0, (all[s].t - ta) / (tb - ta)));
      const PoseError e = pose_error(pose_between(dec, robot, a, b, u), truth[s], half);
      if (e.pose_m > tol.pose_m || e.force_n > force_tol || e.util > util_tol) return false;
    }
    return true;
  };
  std::size_t a = 0;
  while (a + 1 < n) {
    std::size_t good = a + 1, bad = n;  // valid(a, good); bad: the first known invalid (n: none)
    for (std::size_t len = 2; a + len < n; len *= 2) {
      if (!valid(a, a + len)) {
        bad = a + len;
        break;
      }
      good = a + len;
    }
    if (bad == n && good != n - 1) {
      if (valid(a, n - 1)) good = n - 1;
      else bad = n - 1;
    }
    while (bad - good > 1) {
      const std::size_t mid = good + (bad - good) / 2;
      if (valid(a, mid)) good = mid;
      else bad = mid;
    }
    kept.push_back(good);
    a = good;
  }
  return kept;
}

void replace_once(std::string& s, const std::string& token, const std::string& with) {
  const auto at = s.find(token);
  if (at == std::string::npos) throw std::logic_error("view template: no " + token);
  s.replace(at, token.size(), with);
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

}  // namespace

fs::path three_js_dir() {
  const char* env = std::getenv("HEXCLIMB_THREE_DIR");
  return env && *env ? fs::path(env) : fs::path("/usr/share/javascript/three");
}

namespace {
struct ThreeJs {
  std::string three, orbit;
};
ThreeJs read_three_js() {
  const fs::path dir = three_js_dir();
  const std::string three = read_text(dir / "three.min.js");
  const std::string orbit = read_text(dir / "examples/js/controls/OrbitControls.js");
  if (three.empty() || orbit.empty())
    throw InputError("view: three.js not found (" + (dir / "three.min.js").string() + ", " +
                     (dir / "examples/js/controls/OrbitControls.js").string() +
                     "): install Debian's libjs-three (scripts/install-deps.sh) or set HEXCLIMB_THREE_DIR");
  if (three.find("</script") != std::string::npos || orbit.find("</script") != std::string::npos)
    throw InputError("view: " + dir.string() + ": three.js contains '</script' and cannot be inlined");
  return {three, orbit};
}
}  // namespace

std::string shared_view_script() {
  const ThreeJs t = read_three_js();
  return t.three + "\n" + t.orbit + "\n";
}

std::string render_view_html(const ViewInput& in) {
  if (!in.model || !in.result || !in.frames) throw std::logic_error("render_view_html: model, result and frames are required");
  if (!(in.hz >= 1 && in.hz <= 1000)) throw InputError("view: frame rate must be within [1, 1000] Hz");
  if (in.frames->empty())
    throw InputError("view: the run has no motion to show: it ended at time 0 (" + in.result->failure_mode +
                     (in.result->failure_stage.empty() ? "" : " at stage " + in.result->failure_stage) + ")");
  ThreeJs libs;
  if (in.shared_script.empty()) libs = read_three_js();

  const Model& m = *in.model;
  const SimResult& r = *in.result;
  const RobotParams& rp = m.robot.p;

  nlohmann::json d;
  d["title"] = in.title;
  d["facts"] = in.facts;
  d["warning"] = in.warning;
  nlohmann::json robot;
  robot["a"] = rp.a;
  robot["b"] = rp.b;
  robot["c"] = rp.c;
  robot["l1"] = rp.l1;
  robot["l2"] = rp.l2;
  robot["hip_radius"] = rp.hip_radius;
  robot["thigh_radius"] = rp.thigh_radius;
  robot["shank_radius"] = rp.shank_radius;
  robot["foot_radius"] = rp.foot_radius;
  robot["foot_length"] = rp.foot_length;
  robot["attach"] = nlohmann::json::array();
  robot["side"] = nlohmann::json::array();
  for (int l = 0; l < kLegs; ++l) {
    robot["attach"].push_back(json_vec(m.robot.body_p_attach[l]));
    robot["side"].push_back(m.robot.side[l]);
  }
  d["robot"] = robot;
  d["weight_n"] = m.robot.total_mass * kGravity;
  d["obstacles"] = nlohmann::json::array();
  for (const Obstacle& o : m.obstacles) {
    d["obstacles"].push_back({{"name", o.name},
                              {"kind", kind_name(o.kind)},
                              {"centre", json_vec(o.centre)},
                              {"size", json_vec(o.size)},
                              {"heading", o.heading_rad}});
    if (o.kind == ShapeKind::Corner) d["obstacles"].back()["dihedral"] = o.dihedral_rad;
  }
  d["stages"] = r.stage_names;
  d["events"] = nlohmann::json::array();
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    const Event& e = r.events[k];
    const bool is_failure = !r.failure_mode.empty() && k + 1 == r.events.size();
    d["events"].push_back({{"t", e.t},
                           {"kind", e.kind},
                           {"stage", e.stage},
                           {"leg", e.leg},
                           {"link", e.link},
                           {"detail", e.detail},
                           {"failure", is_failure}});
  }
  d["success"] = r.success;
  d["failure_mode"] = r.failure_mode;
  d["body_initial"] = json_vec(r.body_initial);
  d["body_final"] = json_vec(r.body_final);
  d["sim_time_s"] = r.sim_time_s;
  d["hz"] = in.hz;
  std::string text = d.dump();
  text.pop_back();  // the closing brace: the frame columns follow

  const std::vector<const Frame*> cand = resample(*in.frames, in.hz);
  std::vector<ViewPose> truth;
  truth.reserve(in.frames->size());
  for (const Frame& f : *in.frames) truth.push_back(view_pose_of(f, m.robot));
  smooth_forces(truth, *in.frames, in.tolerance.force_window_s);
  std::vector<QFrame> qf;
  qf.reserve(cand.size());
  ViewFrames dec;
  for (const Frame* f : cand) {
    qf.push_back(quantise_frame(*f, truth[std::size_t(f - in.frames->data())]));
    append_decoded(dec, qf.back());
  }
  const std::vector<std::size_t> kept_at = choose_kept(cand, dec, *in.frames, truth, m.robot, in.tolerance, m.robot.total_mass * kGravity);
  std::vector<const QFrame*> kept;
  std::vector<const Frame*> kept_frames;
  for (std::size_t c : kept_at) {
    kept.push_back(&qf[c]);
    kept_frames.push_back(cand[c]);
  }
  const std::string frames_text = frames_json(kept, *in.frames);
  if (in.stats) {  // the page's data read back as the page reads it, at every step of the run
    const ViewFrames shown = view_frames_from_json(nlohmann::json::parse(frames_text));
    ViewStats& st = *in.stats;
    st = ViewStats{};
    st.candidates = cand.size();
    st.kept = kept.size();
    st.steps = in.frames->size();
    const Eigen::Vector3d half(rp.a / 2, rp.b / 2, rp.c / 2);
    for (std::size_t s = 0; s < in.frames->size(); ++s) {
      const ViewPose at = view_pose_at(shown, m.robot, (*in.frames)[s].t);
      const PoseError e = pose_error(at, truth[s], half);
      if (at.stage != truth[s].stage || at.contact != truth[s].contact) ++st.state_mismatches;
      st.max_pose_error_m = std::max(st.max_pose_error_m, e.pose_m);
      st.max_force_error_n = std::max(st.max_force_error_n, e.force_n);
      st.max_utilization_error = std::max(st.max_utilization_error, e.util);
    }
  }
  text += ",\"frames\":";
  text += frames_text;
  text += ",\"feet_check\":";
  text += feet_check_json(kept_frames);
  text += "}";
  // Inside <script>: "</" only occurs in strings (numbers have none); "<\/" is the same JSON string.
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3)) text.replace(at, 2, "<\\/");

  std::string html = view_assets::viewer_html;
  replace_once(html, "@@TITLE@@", html_escape(in.title));
  replace_once(html, "@@DATA@@", text);
  // Inserted last, so that a token inside the libraries or the data is never replaced.
  std::string js = view_assets::viewer_js;
  const auto at_js = html.find("@@VIEWER_JS@@");
  html.replace(at_js, 13, js);
  if (!in.shared_script.empty()) {
    const std::string inlined = "<script>@@THREE_JS@@</script>\n<script>@@ORBIT_JS@@</script>";
    const auto at = html.find(inlined);
    if (at == std::string::npos) throw std::logic_error("render_view_html: the page template has no library scripts");
    html.replace(at, inlined.size(), "<script src=\"" + html_escape(in.shared_script) + "\" data-shared=\"1\"></script>");
    return html;
  }
  const auto at_orbit = html.find("@@ORBIT_JS@@");
  html.replace(at_orbit, 12, libs.orbit);
  const auto at_three = html.find("@@THREE_JS@@");
  html.replace(at_three, 12, libs.three);
  return html;
}

namespace {
std::vector<std::int64_t> varints(const std::string& d, const std::string& what) {
  std::vector<std::int64_t> out;
  for (std::size_t at = 0; at < d.size();) {
    std::uint64_t z = 0;
    for (int shift = 0;; shift += 5) {
      if (at >= d.size() || shift > 60) throw std::runtime_error("view frames: " + what + " ends inside a number");
      const char* p = std::strchr(kDigits, d[at++]);
      if (!p || !*p) throw std::runtime_error("view frames: " + what + " has a bad letter");
      const unsigned v = unsigned(p - kDigits);
      z |= std::uint64_t(v & 31) << shift;
      if (!(v & 32)) break;
    }
    out.push_back((z & 1) ? -std::int64_t(z >> 1) - 1 : std::int64_t(z >> 1));
  }
  return out;
}
}  // namespace

ViewFrames view_frames_from_json(const nlohmann::json& j) {
  ViewFrames f;
  const nlohmann::json& ch = j.at("changes");
  for (const char* what : {"stage", "contact"}) {
    const std::vector<std::int64_t> t = varints(ch.at(what).at("t").get<std::string>(), what),
                                    v = varints(ch.at(what).at("v").get<std::string>(), what);
    if (t.size() != v.size() || t.size() != ch.at(what).at("n").get<std::size_t>())
      throw std::runtime_error(std::string("view frames: changes of ") + what + " malformed");
    std::int64_t acc = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      acc += t[i];
      const double ti = decode(acc, kT.scale);
      if (std::string(what) == "stage") {
        f.stage_t.push_back(ti);
        f.stage_v.push_back(int(v[i]));
      } else {
        const int leg = int(v[i] / 3);
        if (leg < 0 || leg >= kLegs) throw std::runtime_error("view frames: a contact change of no leg");
        f.contact_t[std::size_t(leg)].push_back(ti);
        f.contact_v[std::size_t(leg)].push_back(int(v[i] % 3));
      }
    }
  }
  const std::size_t n = j.at("n").get<std::size_t>();
  for (const Column* c : kColumns) {
    const nlohmann::json& col = j.at(c->key);
    const int k = col.at("k").get<int>();
    const double s = col.at("s").get<double>();
    const std::vector<std::int64_t> ds = varints(col.at("d").get<std::string>(), std::string("column ") + c->key);
    std::vector<std::int64_t> acc(std::size_t(k), 0);
    std::size_t i = 0;
    for (; i < ds.size(); ++i) {
      const std::int64_t delta = ds[i];
      acc[i % std::size_t(k)] += delta;
      const double x = decode(acc[i % std::size_t(k)], s);
      const std::string key = c->key;
      if (key == "t") f.t.push_back(x);
      else if (key == "bp") f.bp.push_back(x);
      else if (key == "bq") f.bq.push_back(x);
      else if (key == "pp") f.pp.push_back(x);
      else if (key == "pq") f.pq.push_back(x);
      else if (key == "q") f.q.push_back(x);
      else if (key == "fu") f.fu.push_back(x);
      else if (key == "ff") f.ff.push_back(x);
    }
    if (i != n * std::size_t(k)) throw std::runtime_error(std::string("view frames: column ") + c->key + " has " + std::to_string(i) + " numbers, not " + std::to_string(n * std::size_t(k)));
  }
  return f;
}

ViewPose view_pose_at(const ViewFrames& f, const RobotModel& robot, double t) {
  const std::size_t n = f.size();
  if (!n) throw std::logic_error("view_pose_at: no frames");
  // viewer.js frameIndex and bracket: the last frame at or before t and the next one.
  std::size_t i = 0;
  if (t <= f.t[0]) i = 0;
  else if (t >= f.t[n - 1]) i = n - 1;
  else i = std::size_t(std::upper_bound(f.t.begin(), f.t.end(), t) - f.t.begin()) - 1;
  const std::size_t j = std::min(i + 1, n - 1);
  const double u = j > i && f.t[j] > f.t[i] ? std::min(1.0, std::max(0.0, (t - f.t[i]) / (f.t[j] - f.t[i]))) : 0;
  ViewPose p = pose_between(f, robot, i, j, u);
  // The last change at or before t (the first one before the first change).
  auto last = [t](const std::vector<double>& ts) {
    const auto it = std::upper_bound(ts.begin(), ts.end(), t);
    return it == ts.begin() ? std::size_t(0) : std::size_t(it - ts.begin()) - 1;
  };
  if (!f.stage_t.empty()) p.stage = f.stage_v[last(f.stage_t)];
  for (int l = 0; l < kLegs; ++l)
    if (!f.contact_t[l].empty()) p.contact[l] = f.contact_v[l][last(f.contact_t[l])];
  return p;
}

ViewPose view_pose_of(const Frame& f, const RobotModel& robot) {
  ViewPose p;
  p.body_p = f.body_p;
  p.body_q = f.body_q.normalized();
  p.prog_p = f.body_p_prog;
  p.prog_q = f.body_q_prog.normalized();
  legs_of(p, robot, f.q);
  p.stage = f.stage;
  for (int l = 0; l < kLegs; ++l) {
    p.contact[l] = f.feet[l].contact ? (f.feet[l].sliding ? 2 : 1) : 0;
    p.utilization[l] = f.feet[l].utilization;
    p.force[l] = f.feet[l].f;
  }
  return p;
}

void check_view_path(const fs::path& file) {
  if (file.empty()) throw InputError("--view: no output file given");
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(file.string() + ": cannot write the view: no directory " + dir.string());
  if (fs::is_directory(file, ec)) throw InputError(file.string() + ": cannot write the view: it is a directory");
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(file.string() + ": cannot write the view: directory not writable");
}

void write_view(const fs::path& file, const std::string& html) {
  check_view_path(file);
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw InputError(file.string() + ": cannot write the view");
    f << html;
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(file.string() + ": writing the view failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw InputError(file.string() + ": cannot write the view (" + ec.message() + ")");
}

}  // namespace hexclimb::analysis
