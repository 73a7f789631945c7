// The static-bound overlay of the maps over friction: per column (row) of the map the
// largest programme bound μ* (runs.static_min_friction, SPEC §9), placed on the friction
// axis as the 50 % contour is (axis_position), and the text that says it is a lower bound.
#include <cmath>
#include <limits>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

const char* kLowerBoundText =
    "a LOWER bound on the friction needed: the LP picks the best force distribution; the servo does not";

/// The static bound over a map with friction on an axis (std::nullopt otherwise, or when no
/// run has one): per bin of the other axis, the largest programme bound (runs.static_min_friction)
/// among the runs of that column of the map, placed along the friction axis by axis_position().
std::optional<svg::BoundOverlay> static_bound_overlay(const SweepData& d, const FeasibilityTable& t,
                                                      const std::string& of) {
  if (!d.has_statics) return std::nullopt;
  const bool along_y = is_friction_key(t.y.key);
  if (!along_y && !is_friction_key(t.x.key)) return std::nullopt;
  const AxisBinning& fa = along_y ? t.y : t.x;  // the friction axis
  const AxisBinning& oa = along_y ? t.x : t.y;  // one mark per bin of this one
  if (!axis_position(fa, fa.bin_lo(0)).pos) return std::nullopt;  // a grid that is not numeric and monotonic
  const std::size_t ix = varied_index(d, t.x.key), iy = varied_index(d, t.y.key);
  struct Col {
    std::uint64_t n = 0;
    double max = -std::numeric_limits<double>::infinity();
    const ReportRun* at = nullptr;
  };
  std::vector<Col> cols(std::size_t(oa.bin_count()));
  for (const auto& r : d.runs) {
    if (std::isnan(r.static_bound)) continue;
    const int bx = t.x.bin_of(r.params[ix]), by = t.y.bin_of(r.params[iy]);
    if (bx < 0 || by < 0) continue;
    Col& c = cols[std::size_t(along_y ? bx : by)];
    ++c.n;
    if (r.static_bound > c.max) {
      c.max = r.static_bound;
      c.at = &r;
    }
  }
  svg::BoundOverlay b;
  b.along_y = along_y;
  b.title = "static bound" + of + ": the largest programme bound μ* among the runs at each " + oa.key + " — " +
            kLowerBoundText;
  b.legend_lines = {"static bound μ*" + of + ":", "a LOWER bound on the", "friction needed (the LP",
                    "picks the best force", "distribution; the servo", "does not)"};
  for (int k = 0; k < oa.bin_count(); ++k) {
    const Col& c = cols[std::size_t(k)];
    if (!c.n) continue;
    svg::BoundMark m;
    m.bin = k;
    const bool inf = std::isinf(c.max);
    const AxisPosition ap = inf ? AxisPosition{} : axis_position(fa, c.max);
    m.kind = inf ? svg::BoundMark::Kind::Infinite
             : ap.pos ? svg::BoundMark::Kind::Inside
             : ap.below ? svg::BoundMark::Kind::Below
                        : svg::BoundMark::Kind::Above;
    if (ap.pos) m.pos = *ap.pos;
    const std::string value = inf ? std::string("∞ (no friction is enough)") : g4(c.max);
    m.tooltip = "static bound" + of + " μ* = " + value + " at " + oa.key + " = " + display_label(oa, k) +
                "\nthe largest programme bound of the " + std::to_string(c.n) + " run" + (c.n == 1 ? "" : "s") +
                " in this " + (along_y ? "column" : "row") +
                (m.kind == svg::BoundMark::Kind::Below   ? "\n(below the " + fa.key + " axis)"
                 : m.kind == svg::BoundMark::Kind::Above ? "\n(above the " + fa.key + " axis)"
                                                         : "") +
                (c.at->static_reason.empty() ? "" : "\n" + c.at->static_reason) + "\n" + kLowerBoundText;
    m.data = {{"bin", std::to_string(k)},
              {"bound", inf ? std::string("inf") : format_double(c.max)},
              {"pos", ap.pos ? format_double(*ap.pos) : std::string()},
              {"runs", std::to_string(c.n)},
              {"key", c.at->key}};
    b.marks.push_back(std::move(m));
  }
  if (b.marks.empty()) return std::nullopt;
  return b;
}

}  // namespace hexclimb::analysis::report_detail

namespace hexclimb::analysis {

using namespace report_detail;

bool is_friction_key(const std::string& key) { return key.find("friction") != std::string::npos; }

AxisPosition axis_position(const AxisBinning& b, double v) {
  AxisPosition out;
  const bool log = b.scale == runner::AxisScale::Log;
  auto t = [&](double x) { return log ? std::log(x) : x; };
  auto place = [&](double pos, double n) {
    if (pos < -0.5) out.below = true;
    else if (pos > n - 0.5) out.above = true;
    else out.pos = pos;
  };
  if (!b.exact) {
    if (!(b.hi > b.lo) || (log && !(b.lo > 0))) return out;
    if (log && !(v > 0)) {
      out.below = true;
      return out;
    }
    place((t(v) - t(b.lo)) / (t(b.hi) - t(b.lo)) * b.bins - 0.5, b.bins);
    return out;
  }
  std::vector<double> c;  // the values' centres, transformed
  for (const auto& x : b.values) {
    const double r = as_real(x);
    if (!std::isfinite(r) || (log && !(r > 0))) return out;
    c.push_back(t(r));
  }
  if (c.empty()) return out;
  if (c.size() == 1) {  // no spacing to scale by: only the value itself is on the axis
    if (!(log && !(v > 0)) && t(v) == c[0]) out.pos = 0;
    else (v < b.bin_lo(0) ? out.below : out.above) = true;
    return out;
  }
  const double sign = c[1] > c[0] ? 1 : -1;
  for (std::size_t k = 1; k < c.size(); ++k)
    if (!(sign * (c[k] - c[k - 1]) > 0)) return out;  // not strictly monotonic
  if (log && !(v > 0)) {
    (sign > 0 ? out.below : out.above) = true;
    return out;
  }
  const double tv = t(v);
  const std::size_t n = c.size();
  double pos;
  if (sign * (tv - c[0]) <= 0) pos = (tv - c[0]) / (c[1] - c[0]);
  else if (sign * (tv - c[n - 1]) >= 0) pos = double(n - 1) + (tv - c[n - 1]) / (c[n - 1] - c[n - 2]);
  else {
    std::size_t k = 1;
    while (sign * (tv - c[k]) > 0) ++k;
    pos = double(k - 1) + (tv - c[k - 1]) / (c[k] - c[k - 1]);
  }
  place(pos, double(n));
  return out;
}

}  // namespace hexclimb::analysis
