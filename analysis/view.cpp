#include "analysis/view.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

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

/// Shortest fixed text of x to `digits` decimals: 0.5000 → "0.5", -0.0000 → "0".
void num(std::string& out, double x, int digits) {
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  out += s;
}

/// A JSON array of `count` numbers per selected frame, written by `put`.
template <class Put>
std::string column(const std::vector<const Frame*>& frames, Put put) {
  std::string out = "[";
  bool first = true;
  for (const Frame* f : frames) put(*f, out, first);
  return out + "]";
}

void sep(std::string& out, bool& first) {
  if (!first) out += ',';
  first = false;
}

void vec(std::string& out, bool& first, const Eigen::Vector3d& v, int digits) {
  for (int k = 0; k < 3; ++k) {
    sep(out, first);
    num(out, v[k], digits);
  }
}

void quat(std::string& out, bool& first, const Eigen::Quaterniond& q) {
  const double c[4] = {q.w(), q.x(), q.y(), q.z()};
  for (double x : c) {
    sep(out, first);
    num(out, x, 6);
  }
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

  const std::vector<const Frame*> fr = resample(*in.frames, in.hz);
  auto add = [&](const char* key, std::string col) {
    text += ",\"";
    text += key;
    text += "\":";
    text += col;
  };
  add("t", column(fr, [](const Frame& f, std::string& o, bool& first) { sep(o, first); num(o, f.t, 6); }));
  add("stage", column(fr, [](const Frame& f, std::string& o, bool& first) { sep(o, first); o += std::to_string(f.stage); }));
  add("bp", column(fr, [](const Frame& f, std::string& o, bool& first) { vec(o, first, f.body_p, 5); }));
  add("bq", column(fr, [](const Frame& f, std::string& o, bool& first) { quat(o, first, f.body_q); }));
  add("pp", column(fr, [](const Frame& f, std::string& o, bool& first) { vec(o, first, f.body_p_prog, 4); }));
  add("pq", column(fr, [](const Frame& f, std::string& o, bool& first) { quat(o, first, f.body_q_prog); }));
  add("q", column(fr, [](const Frame& f, std::string& o, bool& first) {
        for (double x : f.q) {
          sep(o, first);
          num(o, x, 5);
        }
      }));
  add("fc", column(fr, [](const Frame& f, std::string& o, bool& first) {
        for (const auto& ft : f.feet) {
          sep(o, first);
          o += ft.contact ? (ft.sliding ? '2' : '1') : '0';
        }
      }));
  add("fu", column(fr, [](const Frame& f, std::string& o, bool& first) {
        for (const auto& ft : f.feet) {
          sep(o, first);
          num(o, ft.utilization, 3);
        }
      }));
  add("fp", column(fr, [](const Frame& f, std::string& o, bool& first) {
        for (const auto& ft : f.feet) vec(o, first, ft.p, 4);
      }));
  add("ff", column(fr, [](const Frame& f, std::string& o, bool& first) {
        for (const auto& ft : f.feet) vec(o, first, ft.f, 1);
      }));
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
