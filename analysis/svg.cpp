#include "analysis/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hexclimb::analysis::svg {

std::string escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string num(double x) {
  if (!std::isfinite(x)) return "0";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.2f", x);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

std::string hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

double luminance(Rgb c) {
  auto lin = [](std::uint8_t v) {
    const double s = v / 255.0;
    return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
  };
  return 0.2126 * lin(c.r) + 0.7152 * lin(c.g) + 0.0722 * lin(c.b);
}

namespace {
Rgb from_hex(unsigned v) { return {std::uint8_t(v >> 16), std::uint8_t((v >> 8) & 0xff), std::uint8_t(v & 0xff)}; }

Rgb lerp_stops(const std::vector<Rgb>& stops, double t) {
  if (!(t > 0)) return stops.front();  // also NaN
  if (t >= 1) return stops.back();
  const double f = t * double(stops.size() - 1);
  const std::size_t i = std::size_t(std::floor(f));
  const double u = f - double(i);
  const Rgb a = stops[i], b = stops[std::min(i + 1, stops.size() - 1)];
  auto mix = [u](std::uint8_t p, std::uint8_t q) { return std::uint8_t(std::lround(p + (q - p) * u)); };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

const std::vector<Rgb>& puor_stops() {
  static const std::vector<Rgb> s{from_hex(0xb35806), from_hex(0xe08214), from_hex(0xfdb863),
                                  from_hex(0xfee0b6), from_hex(0xf7f7f7), from_hex(0xd8daeb),
                                  from_hex(0xb2abd2), from_hex(0x8073ac), from_hex(0x542788)};
  return s;
}
}  // namespace

const std::vector<Rgb>& viridis_stops() {
  static const std::vector<Rgb> s{from_hex(0x440154), from_hex(0x472c7a), from_hex(0x3b528b),
                                  from_hex(0x2c728e), from_hex(0x21918c), from_hex(0x28ae80),
                                  from_hex(0x5ec962), from_hex(0xaddc30), from_hex(0xfde725)};
  return s;
}

Rgb viridis(double t) { return lerp_stops(viridis_stops(), t); }
Rgb diverging(double t) { return lerp_stops(puor_stops(), 0.5 * (t + 1.0)); }

Rgb outcome_colour(const std::string& o) {
  if (o == "success") return from_hex(0x009E73);
  if (o == "slip") return from_hex(0xE69F00);
  if (o == "fall") return from_hex(0x56B4E9);
  if (o == "collision") return from_hex(0xD55E00);
  if (o == "unreachable") return from_hex(0xCC79A7);
  if (o == "timeout") return from_hex(0xF0E442);
  if (o == "numerical") return from_hex(0x0072B2);
  if (o == "error") return from_hex(0x000000);
  return from_hex(0x999999);
}

std::vector<Segment> marching_squares(const std::vector<double>& v, const std::vector<bool>& valid, int nx, int ny,
                                      double level) {
  std::vector<Segment> out;
  auto at = [&](int i, int j) { return v[std::size_t(i * ny + j)]; };
  auto ok = [&](int i, int j) { return bool(valid[std::size_t(i * ny + j)]); };
  struct P {
    double x, y;
  };
  auto cross = [&](double x0, double y0, double v0, double x1, double y1, double v1) {
    const double t = (level - v0) / (v1 - v0);
    return P{x0 + t * (x1 - x0), y0 + t * (y1 - y0)};
  };
  for (int i = 0; i + 1 < nx; ++i)
    for (int j = 0; j + 1 < ny; ++j) {
      if (!ok(i, j) || !ok(i + 1, j) || !ok(i + 1, j + 1) || !ok(i, j + 1)) continue;
      // Corners: a bottom-left, b bottom-right, c top-right, d top-left.
      const double a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      const bool ia = a >= level, ib = b >= level, ic = c >= level, id = d >= level;
      std::optional<P> bottom, right, top, left;
      if (ia != ib) bottom = cross(i, j, a, i + 1, j, b);
      if (ib != ic) right = cross(i + 1, j, b, i + 1, j + 1, c);
      if (id != ic) top = cross(i, j + 1, d, i + 1, j + 1, c);
      if (ia != id) left = cross(i, j, a, i, j + 1, d);
      auto seg = [&](const P& p, const P& q) { out.push_back({p.x, p.y, q.x, q.y}); };
      const int n = int(bool(bottom)) + int(bool(right)) + int(bool(top)) + int(bool(left));
      if (n == 2) {
        std::vector<P> ps;
        for (const auto* e : {&bottom, &right, &top, &left})
          if (*e) ps.push_back(**e);
        seg(ps[0], ps[1]);
      } else if (n == 4) {
        const bool centre_in = 0.25 * (a + b + c + d) >= level;
        if (centre_in == ia) {  // a and c connected through the centre: cut off b and d
          seg(*bottom, *right);
          seg(*top, *left);
        } else {  // b and d connected: cut off a and c
          seg(*bottom, *left);
          seg(*top, *right);
        }
      }
    }
  return out;
}

namespace {

constexpr double kCharPx = 6.6;  // average advance of the 11 px sans-serif tick font

double text_width(const std::string& s) { return kCharPx * double(s.size()); }

std::string data_attrs(const std::vector<std::pair<std::string, std::string>>& data) {
  std::string s;
  for (const auto& [k, v] : data) s += " data-" + k + "=\"" + escape(v) + "\"";
  return s;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

bool rotate_x_labels(const std::vector<std::string>& labels, double cell_w) {
  for (const auto& l : labels)
    if (text_width(l) > cell_w - 4) return true;
  return false;
}

double max_text_width(const std::vector<std::string>& labels) {
  double w = 0;
  for (const auto& l : labels) w = std::max(w, text_width(l));
  return w;
}

std::string render_legend(const Legend& lg, double x, double y, double h) {
  std::ostringstream o;
  o << "<g class=\"legend\">";
  o << "<text x=\"" << num(x) << "\" y=\"" << num(y - 6) << "\" class=\"legend-title\">" << escape(lg.title)
    << "</text>";
  if (lg.continuous && lg.scale) {
    const int steps = 64;
    const double bw = 16, sh = h / steps;
    for (int k = 0; k < steps; ++k) {
      const double u = (k + 0.5) / steps;  // 0 at the bottom
      const double t = lg.diverging ? 2 * u - 1 : u;
      o << "<rect x=\"" << num(x) << "\" y=\"" << num(y + h - (k + 1) * sh) << "\" width=\"" << num(bw)
        << "\" height=\"" << num(sh + 0.3) << "\" fill=\"" << hex(lg.scale(t)) << "\"/>";
    }
    o << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(bw) << "\" height=\"" << num(h)
      << "\" fill=\"none\" stroke=\"#333\" stroke-width=\"0.6\"/>";
    for (int k = 0; k <= 4; ++k) {
      const double val = lg.lo + (lg.hi - lg.lo) * k / 4.0;
      const double yy = y + h - h * k / 4.0;
      char buf[48];
      std::snprintf(buf, sizeof buf, lg.tick_format.c_str(), val * lg.tick_scale);
      o << "<line x1=\"" << num(x + bw) << "\" y1=\"" << num(yy) << "\" x2=\"" << num(x + bw + 4) << "\" y2=\""
        << num(yy) << "\" stroke=\"#333\"/>";
      o << "<text x=\"" << num(x + bw + 6) << "\" y=\"" << num(yy + 4) << "\" class=\"tick\">" << escape(buf)
        << escape(lg.tick_suffix) << "</text>";
    }
    for (double m : lg.marks) {
      if (!(lg.hi > lg.lo)) break;
      const double yy = y + h - h * (m - lg.lo) / (lg.hi - lg.lo);
      o << "<line x1=\"" << num(x - 3) << "\" y1=\"" << num(yy) << "\" x2=\"" << num(x + bw + 3) << "\" y2=\""
        << num(yy) << "\" stroke=\"#000\" stroke-width=\"2\"/>";
    }
  } else {
    double yy = y;
    for (const auto& [name, c] : lg.categories) {
      o << "<rect x=\"" << num(x) << "\" y=\"" << num(yy) << "\" width=\"14\" height=\"14\" fill=\"" << hex(c)
        << "\" stroke=\"#333\" stroke-width=\"0.6\"/>";
      o << "<text x=\"" << num(x + 19) << "\" y=\"" << num(yy + 11) << "\" class=\"tick\">" << escape(name)
        << "</text>";
      yy += 19;
    }
  }
  o << "</g>";
  return o.str();
}

}  // namespace

namespace {
double legend_width(const Legend& lg) {
  double w = std::max(120.0, text_width(lg.title) * 12.0 / 11.0 + 8);
  if (!lg.continuous)
    for (const auto& c : lg.categories) w = std::max(w, 19 + text_width(c.first) + 8);
  return std::ceil(w);
}

// Entries under a map's colour legend that explain the lines drawn over it: the contour, each
// bound, and the bound's edge markers where the map has them.
struct LineEntry {
  enum class Kind { Contour, Bound, Infinite, Off, Region } kind;
  const BoundOverlay* bound;
  std::vector<std::string> lines;
  const RegionOutline* region = nullptr;
};
std::vector<LineEntry> line_entries(const MapSpec& spec) {
  std::vector<LineEntry> out;
  for (const auto& r : spec.regions) out.push_back({LineEntry::Kind::Region, nullptr, {r.name}, &r});
  if (spec.bounds.empty()) return out;  // the colour legend's mark explains a lone contour
  if (!spec.contour.empty()) out.push_back({LineEntry::Kind::Contour, nullptr, {"50 % success", "(simulated)"}});
  for (const auto& b : spec.bounds) {
    out.push_back({LineEntry::Kind::Bound, &b, b.legend_lines});
    bool inf = false, off = false;
    for (const auto& m : b.marks) {
      inf |= m.kind == BoundMark::Kind::Infinite;
      off |= m.kind == BoundMark::Kind::Below || m.kind == BoundMark::Kind::Above;
    }
    if (inf) out.push_back({LineEntry::Kind::Infinite, &b, {"no friction is enough"}});
    if (off) out.push_back({LineEntry::Kind::Off, &b, {"bound beyond the axis"}});
  }
  return out;
}
constexpr double kEntryLinePx = 13;
double entries_height(const std::vector<LineEntry>& es) {
  double h = 0;
  for (const auto& e : es) h += kEntryLinePx * double(std::max<std::size_t>(1, e.lines.size())) + 8;
  return h;
}
double entries_width(const std::vector<LineEntry>& es) {
  double w = 0;
  for (const auto& e : es)
    for (const auto& l : e.lines) w = std::max(w, 30 + text_width(l) + 8);
  return std::ceil(w);
}
/// Height of the colour legend below its top (title excluded), as render_map draws it.
double legend_height(const Legend& lg, double grid_h) {
  return lg.continuous ? std::max(100.0, grid_h - 14) : 19.0 * double(lg.categories.size());
}

/// A triangle marker centred at (x, y) pointing up (dir 0), right (1), down (2) or left (3).
std::string triangle(double x, double y, int dir, double r) {
  // The up triangle's corners, turned by dir quarter turns (clockwise on screen).
  const double cs[4][2] = {{0, -r}, {r, r * 0.8}, {-r, r * 0.8}, {0, 0}};
  std::string p;
  for (int k = 0; k < 3; ++k) {
    double dx = cs[k][0], dy = cs[k][1];
    for (int t = 0; t < dir; ++t) {
      const double nx = -dy, ny = dx;
      dx = nx;
      dy = ny;
    }
    p += (k ? " " : "") + num(x + dx) + "," + num(y + dy);
  }
  return p;
}

std::string render_bound(const BoundOverlay& b, const MapLayout& L, int nx, int ny) {
  // Pixel of a position along the bound's axis, and the span of bin k across it.
  auto along = [&](double pos) {
    return b.along_y ? L.top + (ny - 1 - pos + 0.5) * L.cell_h : L.left + (pos + 0.5) * L.cell_w;
  };
  auto span = [&](int k) {
    return b.along_y ? std::pair(L.left + k * L.cell_w, L.left + (k + 1) * L.cell_w)
                     : std::pair(L.top + (ny - 1 - k) * L.cell_h, L.top + (ny - k) * L.cell_h);
  };
  auto xy = [&](double a, double c) { return b.along_y ? num(c) + " " + num(a) : num(a) + " " + num(c); };
  std::ostringstream d;
  const BoundMark* prev = nullptr;
  for (const auto& m : b.marks) {
    if (m.kind != BoundMark::Kind::Inside) {
      prev = nullptr;
      continue;
    }
    const auto [c0, c1] = span(m.bin);
    const double a = along(m.pos);
    // along y the bins run left to right; along x bottom to top, so row k spans [c1 → c0].
    const double from = b.along_y ? c0 : c1, to = b.along_y ? c1 : c0;
    if (prev && prev->bin + 1 == m.bin) d << "L" << xy(a, from);
    else d << "M" << xy(a, from);
    d << "L" << xy(a, to);
    prev = &m;
  }
  const std::string col = hex(b.colour);
  std::ostringstream o;
  o << "<g class=\"" << escape(b.css_class) << "\" data-axis=\"" << (b.along_y ? "y" : "x") << "\"><title>"
    << escape(b.title) << "</title>";
  if (!d.str().empty()) {
    o << "<path d=\"" << d.str() << "\" fill=\"none\" stroke=\"#fff\" stroke-width=\"5.5\" pointer-events=\"none\"/>";
    o << "<path class=\"bound-line\" d=\"" << d.str() << "\" fill=\"none\" stroke=\"" << col
      << "\" stroke-width=\"2.6\"" << (b.dash.empty() ? "" : " stroke-dasharray=\"" + b.dash + "\"")
      << " pointer-events=\"none\"/>";
  }
  const double edge_hi = b.along_y ? L.top : L.left + nx * L.cell_w;  // the top (right) edge
  const double edge_lo = b.along_y ? L.top + ny * L.cell_h : L.left;
  for (const auto& m : b.marks) {
    const auto [c0, c1] = span(m.bin);
    const double c = (c0 + c1) / 2;
    o << "<g class=\"bound-mark\" data-kind=\""
      << (m.kind == BoundMark::Kind::Inside ? "inside" : m.kind == BoundMark::Kind::Infinite ? "infinite"
          : m.kind == BoundMark::Kind::Below ? "below" : "above")
      << "\"" << data_attrs(m.data) << "><title>" << escape(m.tooltip) << "</title>";
    if (m.kind == BoundMark::Kind::Inside) {
      const double a = along(m.pos);
      o << "<circle cx=\"" << num(b.along_y ? c : a) << "\" cy=\"" << num(b.along_y ? a : c) << "\" r=\"4\" fill=\""
        << col << "\" stroke=\"#fff\" stroke-width=\"1.5\"/>";
    } else {
      const bool hi = m.kind != BoundMark::Kind::Below;
      const double a = hi ? edge_hi : edge_lo;
      const int dir = b.along_y ? (hi ? 0 : 2) : (hi ? 1 : 3);
      const double x = b.along_y ? c : a, y = b.along_y ? a : c;
      o << "<polygon points=\"" << triangle(x, y, dir, 6) << "\" fill=\""
        << (m.kind == BoundMark::Kind::Infinite ? col : std::string("#fff")) << "\" stroke=\""
        << (m.kind == BoundMark::Kind::Infinite ? std::string("#fff") : col) << "\" stroke-width=\"1.5\"/>";
    }
    o << "</g>";
  }
  o << "</g>";
  return o.str();
}

std::string render_line_entries(const std::vector<LineEntry>& es, double x, double y) {
  std::ostringstream o;
  o << "<g class=\"legend-lines\">";
  for (const auto& e : es) {
    const double yc = y + 6;
    const std::string col = e.bound ? hex(e.bound->colour) : e.region ? hex(e.region->colour) : "#000";
    o << "<g class=\"legend-entry\" data-entry=\""
      << (e.kind == LineEntry::Kind::Contour ? "contour" : e.kind == LineEntry::Kind::Bound ? "bound"
          : e.kind == LineEntry::Kind::Infinite ? "infinite" : e.kind == LineEntry::Kind::Region ? "region" : "off-axis")
      << "\">";
    switch (e.kind) {
      case LineEntry::Kind::Region:
        o << "<rect x=\"" << num(x + 2) << "\" y=\"" << num(yc - 5) << "\" width=\"20\" height=\"10\" fill=\"none\" stroke=\""
          << col << "\" stroke-width=\"2.5\"/>";
        break;
      case LineEntry::Kind::Contour:
        o << "<line x1=\"" << num(x) << "\" y1=\"" << num(yc) << "\" x2=\"" << num(x + 24) << "\" y2=\"" << num(yc)
          << "\" stroke=\"#000\" stroke-width=\"2.2\" stroke-dasharray=\"7 3\"/>";
        break;
      case LineEntry::Kind::Bound:
        o << "<line x1=\"" << num(x) << "\" y1=\"" << num(yc) << "\" x2=\"" << num(x + 24) << "\" y2=\"" << num(yc)
          << "\" stroke=\"" << col << "\" stroke-width=\"2.6\""
          << (e.bound->dash.empty() ? "" : " stroke-dasharray=\"" + e.bound->dash + "\"") << "/><circle cx=\""
          << num(x + 12) << "\" cy=\"" << num(yc) << "\" r=\"4\" fill=\"" << col
          << "\" stroke=\"#fff\" stroke-width=\"1.5\"/>";
        break;
      case LineEntry::Kind::Infinite:
      case LineEntry::Kind::Off:
        o << "<polygon points=\"" << triangle(x + 12, yc, 0, 6) << "\" fill=\""
          << (e.kind == LineEntry::Kind::Infinite ? col : std::string("#fff")) << "\" stroke=\""
          << (e.kind == LineEntry::Kind::Infinite ? std::string("#fff") : col) << "\" stroke-width=\"1.5\"/>";
        break;
    }
    for (std::size_t k = 0; k < e.lines.size(); ++k)
      o << "<text x=\"" << num(x + 30) << "\" y=\"" << num(y + 10 + kEntryLinePx * double(k))
        << "\" class=\"tick\">" << escape(e.lines[k]) << "</text>";
    o << "</g>";
    y += kEntryLinePx * double(std::max<std::size_t>(1, e.lines.size())) + 8;
  }
  o << "</g>";
  return o.str();
}
}  // namespace

MapLayout layout_of(const MapSpec& spec) {
  const int nx = std::max<int>(1, int(spec.x_labels.size())), ny = std::max<int>(1, int(spec.y_labels.size()));
  MapLayout L{};
  L.cell_w = std::clamp(std::floor(double(spec.target_width_px) / nx), 10.0, 96.0);
  L.cell_h = std::clamp(std::floor(double(spec.target_height_px) / ny), 10.0, 64.0);
  L.left = std::ceil(std::max(60.0, max_text_width(spec.y_labels) + 36.0));
  L.top = 24;
  const bool rot = rotate_x_labels(spec.x_labels, L.cell_w);
  const double bottom = (rot ? 0.72 * max_text_width(spec.x_labels) + 18 : 20) + 28;
  const double grid_h = L.cell_h * ny;
  const auto entries = line_entries(spec);
  L.width = std::ceil(L.left + L.cell_w * nx + 24 + std::max(legend_width(spec.legend), entries_width(entries)));
  L.height = std::ceil(L.top + std::max(grid_h, spec.legend.continuous ? 120.0 : 20.0 * spec.legend.categories.size()) +
                       bottom);
  if (!entries.empty())
    L.height = std::max(L.height, std::ceil(L.top + 14 + legend_height(spec.legend, grid_h) + 22 + entries_height(entries)));
  return L;
}

std::vector<Segment> region_edges(const std::vector<bool>& in, int nx, int ny) {
  std::vector<Segment> out;
  auto at = [&](int i, int j) { return i >= 0 && i < nx && j >= 0 && j < ny && in[std::size_t(i * ny + j)]; };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (!at(i, j)) continue;
      const double x = i, y = j;
      if (!at(i - 1, j)) out.push_back({x, y, x, y + 1});
      if (!at(i + 1, j)) out.push_back({x + 1, y, x + 1, y + 1});
      if (!at(i, j - 1)) out.push_back({x, y, x + 1, y});
      if (!at(i, j + 1)) out.push_back({x, y + 1, x + 1, y + 1});
    }
  return out;
}

std::string render_map(const MapSpec& spec) {
  const MapLayout L = layout_of(spec);
  const int nx = int(spec.x_labels.size()), ny = int(spec.y_labels.size());
  const double grid_w = L.cell_w * nx, grid_h = L.cell_h * ny;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << escape(spec.id) << "\" class=\"" << escape(spec.css_class)
    << "\" width=\"" << num(L.width) << "\" height=\"" << num(L.height) << "\" data-nx=\"" << nx << "\" data-ny=\""
    << ny << "\" data-grid-left=\"" << num(L.left) << "\" data-grid-top=\"" << num(L.top) << "\" data-cell-w=\""
    << num(L.cell_w) << "\" data-cell-h=\"" << num(L.cell_h) << "\" role=\"img\">";
  o << "<title>" << escape(spec.title) << "</title>";
  const std::string hatch = spec.id + "-few";
  o << "<defs><pattern id=\"" << escape(hatch)
    << "\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" patternTransform=\"rotate(45)\">"
       "<line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"#fff\" stroke-width=\"2.2\" stroke-opacity=\"0.85\"/>"
       "<line x1=\"3\" y1=\"0\" x2=\"3\" y2=\"6\" stroke=\"#000\" stroke-width=\"1\" stroke-opacity=\"0.55\"/>"
       "</pattern></defs>";
  // Cell texts: all or none, so that a missing number never looks like a missing value.
  bool texts_fit = true;
  for (const auto& c : spec.cells) {
    const auto lines = split_lines(c.text);
    for (const auto& l : lines) texts_fit &= text_width(l) * 10.0 / 11.0 <= L.cell_w - 4;
    texts_fit &= 12.0 * double(lines.size()) <= L.cell_h - 2;
  }
  // Cells.
  o << "<g class=\"cells\">";
  for (const auto& c : spec.cells) {
    const double x = L.left + c.x_bin * L.cell_w, y = L.top + (ny - 1 - c.y_bin) * L.cell_h;
    if (!c.href.empty()) o << "<a href=\"" << escape(c.href) << "\">";
    o << "<g class=\"cell-group\">";
    o << "<rect class=\"cell" << (c.few ? " few-runs" : "") << (c.empty ? " empty" : "") << "\" x=\"" << num(x)
      << "\" y=\"" << num(y) << "\" width=\"" << num(L.cell_w) << "\" height=\"" << num(L.cell_h) << "\" fill=\""
      << (c.empty ? std::string("#ffffff") : hex(c.fill)) << "\"" << data_attrs(c.data) << "><title>"
      << escape(c.tooltip) << "</title></rect>";
    if (!c.empty && !c.stack.empty()) {
      double xx = x;
      for (const auto& [frac, col] : c.stack) {
        const double w = frac * L.cell_w;
        if (w <= 0) continue;
        o << "<rect x=\"" << num(xx) << "\" y=\"" << num(y) << "\" width=\"" << num(w) << "\" height=\""
          << num(L.cell_h) << "\" fill=\"" << hex(col) << "\" pointer-events=\"none\"/>";
        xx += w;
      }
      o << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(L.cell_w) << "\" height=\""
        << num(L.cell_h) << "\" fill=\"none\" stroke=\"#fff\" stroke-width=\"1.5\" pointer-events=\"none\"/>";
    }
    if (c.empty) {
      o << "<path d=\"M" << num(x + 3) << " " << num(y + 3) << "L" << num(x + L.cell_w - 3) << " "
        << num(y + L.cell_h - 3) << "M" << num(x + L.cell_w - 3) << " " << num(y + 3) << "L" << num(x + 3) << " "
        << num(y + L.cell_h - 3) << "\" stroke=\"#bbb\" stroke-width=\"1\" pointer-events=\"none\"/>";
    }
    if (c.few && !c.empty)
      o << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(L.cell_w) << "\" height=\""
        << num(L.cell_h) << "\" fill=\"url(#" << escape(hatch) << ")\" pointer-events=\"none\"/>";
    const auto lines = split_lines(c.text);
    const double line_h = 12;
    if (texts_fit && !lines.empty()) {
      const bool dark = c.empty || !c.stack.empty() ? false : luminance(c.fill) < 0.28;
      const double y0 = y + L.cell_h / 2 - line_h * (double(lines.size()) - 1) / 2 + 3.5;
      o << "<text class=\"cell-text" << (dark ? " on-dark" : "") << "\" x=\"" << num(x + L.cell_w / 2) << "\" y=\""
        << num(y0) << "\" text-anchor=\"middle\" pointer-events=\"none\">";
      for (std::size_t k = 0; k < lines.size(); ++k)
        o << "<tspan x=\"" << num(x + L.cell_w / 2) << "\" y=\"" << num(y0 + line_h * double(k)) << "\">"
          << escape(lines[k]) << "</tspan>";
      o << "</text>";
    }
    o << "</g>";
    if (!c.href.empty()) o << "</a>";
  }
  o << "</g>";
  // Frame.
  o << "<rect x=\"" << num(L.left) << "\" y=\"" << num(L.top) << "\" width=\"" << num(grid_w) << "\" height=\""
    << num(grid_h) << "\" fill=\"none\" stroke=\"#333\" stroke-width=\"1\" pointer-events=\"none\"/>";
  // Regions: each outline a coloured line over a white halo, on the cell edges.
  for (const auto& r : spec.regions) {
    std::ostringstream d;
    for (const auto& s : r.edges)
      d << "M" << num(L.left + s.x0 * L.cell_w) << " " << num(L.top + (ny - s.y0) * L.cell_h) << "L"
        << num(L.left + s.x1 * L.cell_w) << " " << num(L.top + (ny - s.y1) * L.cell_h);
    o << "<g class=\"region\" data-region=\"" << escape(r.name) << "\" pointer-events=\"none\"><title>" << escape(r.name)
      << "</title><path d=\"" << d.str() << "\" fill=\"none\" stroke=\"#fff\" stroke-width=\"5\" stroke-linecap=\"square\"/>"
      << "<path class=\"region-line\" d=\"" << d.str() << "\" fill=\"none\" stroke=\"" << hex(r.colour)
      << "\" stroke-width=\"2.5\" stroke-linecap=\"square\"/></g>";
  }
  // Contour: a white halo under a black line, readable on any fill.
  if (!spec.contour.empty()) {
    std::ostringstream d;
    for (const auto& s : spec.contour) {
      auto px = [&](double i) { return L.left + (i + 0.5) * L.cell_w; };
      auto py = [&](double j) { return L.top + (ny - 1 - j + 0.5) * L.cell_h; };
      d << "M" << num(px(s.x0)) << " " << num(py(s.y0)) << "L" << num(px(s.x1)) << " " << num(py(s.y1));
    }
    o << "<g class=\"contour\" pointer-events=\"none\"><title>" << escape(spec.contour_title) << "</title>";
    o << "<path d=\"" << d.str() << "\" fill=\"none\" stroke=\"#fff\" stroke-width=\"5\" stroke-linecap=\"round\"/>";
    o << "<path class=\"contour-line\" d=\"" << d.str()
      << "\" fill=\"none\" stroke=\"#000\" stroke-width=\"2.2\" stroke-linecap=\"round\" stroke-dasharray=\"7 3\"/>";
    o << "</g>";
  }
  for (const auto& b : spec.bounds) o << render_bound(b, L, nx, ny);
  // Axes.
  const bool rot = rotate_x_labels(spec.x_labels, L.cell_w);
  o << "<g class=\"axis x-axis\">";
  const double yb = L.top + grid_h;
  for (int i = 0; i < nx; ++i) {
    const double xc = L.left + (i + 0.5) * L.cell_w;
    o << "<line x1=\"" << num(xc) << "\" y1=\"" << num(yb) << "\" x2=\"" << num(xc) << "\" y2=\"" << num(yb + 4)
      << "\" stroke=\"#333\"/>";
    if (rot)
      o << "<text class=\"tick\" text-anchor=\"end\" transform=\"translate(" << num(xc + 3) << "," << num(yb + 10)
        << ") rotate(-45)\">" << escape(spec.x_labels[std::size_t(i)]) << "</text>";
    else
      o << "<text class=\"tick\" text-anchor=\"middle\" x=\"" << num(xc) << "\" y=\"" << num(yb + 16) << "\">"
        << escape(spec.x_labels[std::size_t(i)]) << "</text>";
  }
  const double xt_y = yb + (rot ? 0.72 * max_text_width(spec.x_labels) + 18 : 20) + 18;
  o << "<text class=\"axis-title\" text-anchor=\"middle\" x=\"" << num(L.left + grid_w / 2) << "\" y=\"" << num(xt_y)
    << "\">" << escape(spec.x_title) << "</text></g>";
  o << "<g class=\"axis y-axis\">";
  for (int j = 0; j < ny; ++j) {
    const double yc = L.top + (ny - 1 - j + 0.5) * L.cell_h;
    o << "<line x1=\"" << num(L.left - 4) << "\" y1=\"" << num(yc) << "\" x2=\"" << num(L.left) << "\" y2=\""
      << num(yc) << "\" stroke=\"#333\"/>";
    o << "<text class=\"tick\" text-anchor=\"end\" x=\"" << num(L.left - 6) << "\" y=\"" << num(yc + 4) << "\">"
      << escape(spec.y_labels[std::size_t(j)]) << "</text>";
  }
  o << "<text class=\"axis-title\" text-anchor=\"middle\" transform=\"translate(14," << num(L.top + grid_h / 2)
    << ") rotate(-90)\">" << escape(spec.y_title) << "</text></g>";
  o << render_legend(spec.legend, L.left + grid_w + 24, L.top + 14, std::max(100.0, grid_h - 14));
  const auto entries = line_entries(spec);
  if (!entries.empty())
    o << render_line_entries(entries, L.left + grid_w + 24, L.top + 14 + legend_height(spec.legend, grid_h) + 22);
  o << "</svg>";
  return o.str();
}

namespace {
/// A category's label under a chart's x axis (at yb), rotated by 45° when the labels do not fit.
std::string category_label(const std::string& label, double x, double yb, bool rotated) {
  if (rotated)
    return "<text class=\"tick\" text-anchor=\"end\" transform=\"translate(" + num(x + 3) + "," + num(yb + 10) +
           ") rotate(-45)\">" + escape(label) + "</text>";
  return "<text class=\"tick\" text-anchor=\"middle\" x=\"" + num(x) + "\" y=\"" + num(yb + 16) + "\">" +
         escape(label) + "</text>";
}
/// A chart's x axis title centred at (x, y) and its y axis title, turned, centred at height y_mid.
std::string chart_titles(const std::string& x_title, const std::string& y_title, double x, double y, double y_mid) {
  return "<text class=\"axis-title\" text-anchor=\"middle\" x=\"" + num(x) + "\" y=\"" + num(y) + "\">" +
         escape(x_title) + "</text><text class=\"axis-title\" text-anchor=\"middle\" transform=\"translate(13," +
         num(y_mid) + ") rotate(-90)\">" + escape(y_title) + "</text>";
}
}  // namespace

std::vector<double> log_ticks(double lo, double hi) {
  if (!(lo > 0) || !(hi > lo)) return {lo, hi};
  const int e0 = int(std::floor(std::log10(lo))), e1 = int(std::ceil(std::log10(hi)));
  const std::vector<std::vector<double>> mantissas{{1}, {1, 2, 5}, {1, 2, 3, 4, 5, 6, 7, 8, 9}};
  for (const auto& ms : mantissas) {
    std::vector<double> t;
    for (int e = e0; e <= e1; ++e)
      for (double m : ms) {
        const double v = m * std::pow(10.0, e);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
      }
    if (t.size() > 9) {  // many decades: every k-th one
      std::vector<double> thin;
      const std::size_t k = (t.size() + 8) / 9;
      for (std::size_t i = 0; i < t.size(); i += k) thin.push_back(t[i]);
      return thin;
    }
    if (t.size() >= 3) return t;
  }
  return {lo, hi};
}

std::string render_interval_chart(const IntervalChart& ch) {
  const int n = int(ch.points.size());
  const double left = 56, top = 16, plot_h = 180;
  const bool numeric = ch.numeric.has_value();
  const double step = std::clamp(std::floor(480.0 / std::max(1, n)), 14.0, 64.0);
  const double plot_w = numeric ? 420 : step * std::max(1, n);
  // Numeric axis: position of a value, 14 px inside each end of the plot.
  auto t_of = [&](double v) {
    const NumericAxis& a = *ch.numeric;
    if (a.log) return (std::log(v) - std::log(a.lo)) / (std::log(a.hi) - std::log(a.lo));
    return (v - a.lo) / (a.hi - a.lo);
  };
  const double inset = 14;
  auto px = [&](double v) { return left + inset + (plot_w - 2 * inset) * t_of(v); };
  std::vector<std::pair<double, std::string>> ticks;  // numeric: (value, label)
  if (numeric) {
    const NumericAxis& a = *ch.numeric;
    std::vector<double> tv;
    if (a.log) tv = log_ticks(a.lo, a.hi);
    else
      for (int k = 0; k <= 4; ++k) tv.push_back(a.lo + (a.hi - a.lo) * k / 4.0);
    for (double v : tv) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3g", v);
      ticks.emplace_back(v, buf);
    }
  }
  double maxw = 0;
  if (numeric)
    for (const auto& t : ticks) maxw = std::max(maxw, text_width(t.second));
  else
    for (const auto& p : ch.points) maxw = std::max(maxw, text_width(p.label));
  const bool rot = numeric ? false : maxw > step - 4;
  const double bottom = (rot ? 0.72 * maxw + 18 : 20) + 30;
  const double W = std::ceil(left + plot_w + 20), H = std::ceil(top + plot_h + bottom);
  auto py = [&](double v) { return top + plot_h * (1 - v); };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << escape(ch.id) << "\" class=\"chart\" width=\"" << num(W)
    << "\" height=\"" << num(H) << "\" role=\"img\" data-x-scale=\""
    << (numeric ? (ch.numeric->log ? "log" : "linear") : "categorical") << "\"><title>" << escape(ch.title) << "</title>";
  for (int k = 0; k <= 4; ++k) {
    const double v = k / 4.0;
    o << "<line x1=\"" << num(left) << "\" y1=\"" << num(py(v)) << "\" x2=\"" << num(left + plot_w) << "\" y2=\""
      << num(py(v)) << "\" stroke=\"" << (k == 2 ? "#888" : "#ddd") << "\"" << (k == 2 ? " stroke-dasharray=\"4 3\"" : "")
      << "/>";
    o << "<text class=\"tick\" text-anchor=\"end\" x=\"" << num(left - 6) << "\" y=\"" << num(py(v) + 4) << "\">"
      << k * 25 << " %</text>";
  }
  o << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(plot_w) << "\" height=\""
    << num(plot_h) << "\" fill=\"none\" stroke=\"#333\"/>";
  std::ostringstream line;
  bool first = true;
  const double yb = top + plot_h;
  for (const auto& [v, label] : ticks) {
    const double x = px(v);
    o << "<line x1=\"" << num(x) << "\" y1=\"" << num(yb) << "\" x2=\"" << num(x) << "\" y2=\"" << num(yb + 4)
      << "\" stroke=\"#333\"/><text class=\"tick\" text-anchor=\"middle\" x=\"" << num(x) << "\" y=\"" << num(yb + 16)
      << "\">" << escape(label) << "</text>";
  }
  for (int i = 0; i < n; ++i) {
    const auto& p = ch.points[std::size_t(i)];
    const double x = numeric ? px(p.x) : left + (i + 0.5) * step;
    o << "<g class=\"point\"" << data_attrs(p.data) << "><title>" << escape(p.tooltip) << "</title>";
    if (p.value) {
      o << "<line x1=\"" << num(x) << "\" y1=\"" << num(py(p.lo)) << "\" x2=\"" << num(x) << "\" y2=\"" << num(py(p.hi))
        << "\" stroke=\"#0072B2\" stroke-width=\"2\"/>";
      for (double v : {p.lo, p.hi})
        o << "<line x1=\"" << num(x - 4) << "\" y1=\"" << num(py(v)) << "\" x2=\"" << num(x + 4) << "\" y2=\""
          << num(py(v)) << "\" stroke=\"#0072B2\" stroke-width=\"2\"/>";
      o << "<circle cx=\"" << num(x) << "\" cy=\"" << num(py(*p.value)) << "\" r=\"4\" fill=\"#000\"/>";
      line << (first ? "M" : "L") << num(x) << " " << num(py(*p.value));
      first = false;
    } else {
      o << "<text class=\"tick\" text-anchor=\"middle\" x=\"" << num(x) << "\" y=\"" << num(py(0.5)) << "\">–</text>";
    }
    o << "</g>";
    if (numeric) continue;  // the axis has its own ticks
    o << category_label(p.label, x, yb, rot);
  }
  if (!first)
    o << "<path d=\"" << line.str() << "\" fill=\"none\" stroke=\"#000\" stroke-width=\"1\" stroke-opacity=\"0.5\"/>";
  o << chart_titles(ch.x_title, ch.y_title, left + plot_w / 2, H - 8, top + plot_h / 2);
  o << "</svg>";
  return o.str();
}

std::string render_stacked_chart(const StackedChart& ch) {
  double maxw = 40;
  std::int64_t max_total = 1;
  for (const auto& r : ch.rows) {
    maxw = std::max(maxw, text_width(r.label));
    std::int64_t t = 0;
    for (const auto& s : r.segments) t += s.second;
    max_total = std::max(max_total, t);
  }
  const double left = std::ceil(maxw + 14), top = 10, bar_h = 18, gap = 6, plot_w = 420;
  const double plot_h = double(ch.rows.size()) * (bar_h + gap);
  const double legend_x = left + plot_w + 60;
  const double W = legend_x + 130, H = std::max(top + plot_h + 44, top + 19.0 * double(ch.categories.size()) + 20);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << escape(ch.id) << "\" class=\"chart\" width=\"" << num(W)
    << "\" height=\"" << num(H) << "\" role=\"img\"><title>" << escape(ch.title) << "</title>";
  auto colour_of = [&](const std::string& cat) {
    for (const auto& [n, c] : ch.categories)
      if (n == cat) return c;
    return outcome_colour(cat);
  };
  for (std::size_t r = 0; r < ch.rows.size(); ++r) {
    const auto& row = ch.rows[r];
    const double y = top + double(r) * (bar_h + gap);
    o << "<text class=\"tick\" text-anchor=\"end\" x=\"" << num(left - 6) << "\" y=\"" << num(y + 13) << "\">"
      << escape(row.label) << "</text>";
    double x = left;
    std::int64_t total = 0;
    for (const auto& [cat, count] : row.segments) {
      total += count;
      if (count <= 0) continue;
      const double w = plot_w * double(count) / double(max_total);
      o << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(w) << "\" height=\"" << num(bar_h)
        << "\" fill=\"" << hex(colour_of(cat)) << "\" stroke=\"#fff\" stroke-width=\"0.8\" data-category=\""
        << escape(cat) << "\" data-count=\"" << count << "\"><title>" << escape(row.label + ": " + cat + " " +
                                                                                  std::to_string(count))
        << "</title></rect>";
      x += w;
    }
    o << "<text class=\"tick\" x=\"" << num(x + 5) << "\" y=\"" << num(y + 13) << "\">" << total << "</text>";
  }
  o << "<line x1=\"" << num(left) << "\" y1=\"" << num(top - 2) << "\" x2=\"" << num(left) << "\" y2=\""
    << num(top + plot_h) << "\" stroke=\"#333\"/>";
  o << "<text class=\"axis-title\" x=\"" << num(left) << "\" y=\"" << num(top + plot_h + 20) << "\">"
    << escape(ch.x_title) << "</text>";
  Legend lg;
  lg.continuous = false;
  lg.categories = ch.categories;
  o << render_legend(lg, legend_x, top + 4, 0);
  o << "</svg>";
  return o.str();
}

std::string render_bar_chart(const BarChart& ch) {
  const int n = int(ch.bars.size());
  const double left = 56, top = 22, plot_h = 180;
  const double step = std::clamp(std::floor(640.0 / std::max(1, n)), 12.0, 48.0);
  const double plot_w = step * std::max(1, n);
  double maxw = 0, vmax = 0;
  for (const auto& b : ch.bars) {
    maxw = std::max(maxw, text_width(b.label));
    if (b.value) vmax = std::max(vmax, *b.value);
  }
  for (const auto& r : ch.ref_lines) vmax = std::max(vmax, r.first);
  // A round top for the axis: 1, 2 or 5 times a power of ten, at least 10 % above the largest value.
  double top_v = 0.1;
  if (vmax > 0) {
    const double e = std::pow(10.0, std::floor(std::log10(vmax * 1.1)));
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
      if (m * e >= vmax * 1.1) {
        top_v = m * e;
        break;
      }
  }
  const bool rot = maxw > step - 4;
  const double bottom = (rot ? 0.72 * maxw + 18 : 20) + 30;
  double ref_w = 0;
  for (const auto& r : ch.ref_lines) ref_w = std::max(ref_w, text_width(r.second) + 8);
  const double W = std::ceil(left + plot_w + 20 + ref_w), H = std::ceil(top + plot_h + bottom);
  auto py = [&](double v) { return top + plot_h * (1 - std::min(v, top_v) / top_v); };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << escape(ch.id) << "\" class=\"chart\" width=\"" << num(W)
    << "\" height=\"" << num(H) << "\" role=\"img\" data-top=\"" << num(top) << "\" data-plot-h=\"" << num(plot_h)
    << "\" data-value-top=\"" << top_v << "\"><title>" << escape(ch.title) << "</title>";
  o << "<defs><pattern id=\"" << escape(ch.id) << "-inf\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" "
       "patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\"#fff\"/><line x1=\"0\" y1=\"0\" "
       "x2=\"0\" y2=\"6\" stroke=\""
    << hex(ch.colour) << "\" stroke-width=\"3\"/></pattern></defs>";
  for (int k = 0; k <= 4; ++k) {
    const double v = top_v * k / 4.0;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    o << "<line x1=\"" << num(left) << "\" y1=\"" << num(py(v)) << "\" x2=\"" << num(left + plot_w) << "\" y2=\""
      << num(py(v)) << "\" stroke=\"#ddd\"/><text class=\"tick\" text-anchor=\"end\" x=\"" << num(left - 6)
      << "\" y=\"" << num(py(v) + 4) << "\">" << buf << "</text>";
  }
  o << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(plot_w) << "\" height=\""
    << num(plot_h) << "\" fill=\"none\" stroke=\"#333\"/>";
  const double yb = top + plot_h, bw = std::max(4.0, step * 0.7);
  for (int i = 0; i < n; ++i) {
    const Bar& b = ch.bars[std::size_t(i)];
    const double x = left + (i + 0.5) * step;
    o << "<g class=\"bar\"" << data_attrs(b.data) << "><title>" << escape(b.tooltip) << "</title>";
    if (b.missing) {
      o << "<text class=\"tick\" text-anchor=\"middle\" x=\"" << num(x) << "\" y=\"" << num(yb - 4) << "\">–</text>";
    } else if (b.value) {
      const double y = py(*b.value);
      o << "<rect x=\"" << num(x - bw / 2) << "\" y=\"" << num(y) << "\" width=\"" << num(bw) << "\" height=\""
        << num(std::max(0.0, yb - y)) << "\" fill=\"" << hex(ch.colour) << "\"/>";
    } else {
      o << "<rect x=\"" << num(x - bw / 2) << "\" y=\"" << num(top) << "\" width=\"" << num(bw) << "\" height=\""
        << num(plot_h) << "\" fill=\"url(#" << escape(ch.id) << "-inf)\" stroke=\"" << hex(ch.colour)
        << "\"/><text class=\"tick\" text-anchor=\"middle\" x=\"" << num(x) << "\" y=\"" << num(top - 5)
        << "\">∞</text>";
    }
    o << "</g>";
    o << category_label(b.label, x, yb, rot);
  }
  for (const auto& [v, label] : ch.ref_lines) {
    o << "<g class=\"ref-line\" data-value=\"" << v << "\"><line x1=\"" << num(left) << "\" y1=\"" << num(py(v))
      << "\" x2=\"" << num(left + plot_w) << "\" y2=\"" << num(py(v))
      << "\" stroke=\"#000\" stroke-width=\"1.5\" stroke-dasharray=\"6 3\"/><text class=\"tick\" x=\""
      << num(left + plot_w + 4) << "\" y=\"" << num(py(v) + 4) << "\">" << escape(label) << "</text></g>";
  }
  o << chart_titles(ch.x_title, ch.y_title, left + plot_w / 2, H - 8, top + plot_h / 2);
  o << "</svg>";
  return o.str();
}

std::string render_scatter(const ScatterChart& ch) {
  const double left = 64, top = 16, pw = 420, ph = 300;
  auto t = [](const ScatterAxis& a, double v) {
    if (a.log) return (std::log(v) - std::log(a.lo)) / (std::log(a.hi) - std::log(a.lo));
    return (v - a.lo) / (a.hi - a.lo);
  };
  auto px = [&](double v) { return left + pw * t(ch.x, v); };
  auto py = [&](double v) { return top + ph * (1 - t(ch.y, v)); };
  Legend lg;
  lg.continuous = false;
  lg.title = "outcome";
  for (const auto& o : ch.outcomes) lg.categories.push_back({o == "success" ? "success (●)" : o + " (×)", outcome_colour(o)});
  const double W = left + pw + 30 + legend_width(lg), H = top + ph + 54;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << escape(ch.id) << "\" class=\"chart\" width=\"" << num(W)
    << "\" height=\"" << num(H) << "\" role=\"img\"><title>" << escape(ch.title) << "</title>";
  o << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(pw) << "\" height=\"" << num(ph)
    << "\" fill=\"#fff\" stroke=\"#333\"/>";
  for (int k = 0; k <= 4; ++k) {
    auto value = [&](const ScatterAxis& a) {
      return a.log ? std::exp(std::log(a.lo) + (std::log(a.hi) - std::log(a.lo)) * k / 4.0) : a.lo + (a.hi - a.lo) * k / 4.0;
    };
    char buf[32];
    const double vx = value(ch.x), vy = value(ch.y);
    std::snprintf(buf, sizeof buf, "%.3g", vx);
    o << "<line x1=\"" << num(px(vx)) << "\" y1=\"" << num(top + ph) << "\" x2=\"" << num(px(vx)) << "\" y2=\""
      << num(top + ph + 4) << "\" stroke=\"#333\"/><text class=\"tick\" text-anchor=\"middle\" x=\"" << num(px(vx))
      << "\" y=\"" << num(top + ph + 16) << "\">" << buf << "</text>";
    std::snprintf(buf, sizeof buf, "%.3g", vy);
    o << "<line x1=\"" << num(left - 4) << "\" y1=\"" << num(py(vy)) << "\" x2=\"" << num(left) << "\" y2=\""
      << num(py(vy)) << "\" stroke=\"#333\"/><text class=\"tick\" text-anchor=\"end\" x=\"" << num(left - 6)
      << "\" y=\"" << num(py(vy) + 4) << "\">" << buf << "</text>";
  }
  for (const auto& p : ch.points) {
    const double x = px(p.x), y = py(p.y);
    const std::string c = hex(outcome_colour(p.outcome));
    o << "<g class=\"run\" data-outcome=\"" << escape(p.outcome) << "\"><title>" << escape(p.tooltip) << "</title>";
    if (p.outcome == "success")
      o << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y) << "\" r=\"3.5\" fill=\"" << c
        << "\" stroke=\"#000\" stroke-width=\"0.5\"/>";
    else
      o << "<path d=\"M" << num(x - 3.5) << " " << num(y - 3.5) << "L" << num(x + 3.5) << " " << num(y + 3.5) << "M"
        << num(x + 3.5) << " " << num(y - 3.5) << "L" << num(x - 3.5) << " " << num(y + 3.5) << "\" stroke=\"" << c
        << "\" stroke-width=\"2\"/>";
    o << "</g>";
  }
  o << "<text class=\"axis-title\" text-anchor=\"middle\" x=\"" << num(left + pw / 2) << "\" y=\"" << num(top + ph + 38)
    << "\">" << escape(ch.x.title) << "</text>";
  o << "<text class=\"axis-title\" text-anchor=\"middle\" transform=\"translate(14," << num(top + ph / 2)
    << ") rotate(-90)\">" << escape(ch.y.title) << "</text>";
  o << render_legend(lg, left + pw + 30, top + 14, 0);
  o << "</svg>";
  return o.str();
}

}  // namespace hexclimb::analysis::svg
