// The one-parameter views: success rate against each varied key with 95 % Wilson
// intervals, to scale for log and unequally spaced grid axes.
#include <cmath>
#include <limits>
#include <sstream>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

std::string one_parameter_chart(const SweepData& d, const std::string& key) {
  const AxisBinning b = binning_for(d.spec, key);
  const std::size_t ix = varied_index(d, b.key);
  std::vector<std::uint64_t> n(std::size_t(b.bin_count()), 0), k(std::size_t(b.bin_count()), 0);
  for (const auto& r : d.runs) {
    const int bin = b.bin_of(r.params[ix]);
    if (bin < 0) continue;
    ++n[std::size_t(bin)];
    if (r.success) ++k[std::size_t(bin)];
  }
  svg::IntervalChart ch;
  ch.id = "one-param-" + runner::param_column(b.key).substr(2);
  ch.title = "Success rate against " + b.key + " with 95 % Wilson intervals";
  ch.x_title = axis_title(b.key, unit_of(d, b.key));
  ch.y_title = "success rate";
  // A log axis (scale = "log" in the sweep file, stored in sweep_params.scale) is drawn to
  // scale: grid values at their values, sampled bins at their geometric centres.
  if (scale_of(d, b.key) == runner::AxisScale::Log) {
    svg::NumericAxis ax{std::numeric_limits<double>::infinity(), 0, true};
    for (int i = 0; i < b.bin_count(); ++i) {
      const double lo = b.exact ? b.bin_center(i) : b.bin_lo(i), hi = b.exact ? b.bin_center(i) : b.bin_hi(i);
      ax.lo = std::min(ax.lo, lo);
      ax.hi = std::max(ax.hi, hi);
    }
    if (ax.lo > 0 && std::isfinite(ax.hi)) {
      if (!(ax.hi > ax.lo)) {  // a single value
        ax.lo /= 2;
        ax.hi *= 2;
      }
      ch.numeric = ax;
      ch.x_title += " (log scale)";
    }
  } else if (b.exact && grid_spacing(b, runner::AxisScale::Linear) == Spacing::Uneven) {
    // Unequally spaced grid values: at their values (equal spacing would misstate the trend).
    svg::NumericAxis ax{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), false};
    for (int i = 0; i < b.bin_count(); ++i) {
      ax.lo = std::min(ax.lo, b.bin_center(i));
      ax.hi = std::max(ax.hi, b.bin_center(i));
    }
    if (ax.hi > ax.lo) ch.numeric = ax;
  }
  for (int i = 0; i < b.bin_count(); ++i) {
    svg::IntervalPoint p;
    p.label = display_label(b, i);
    p.x = b.bin_center(i);
    const auto ci = wilson_interval(k[std::size_t(i)], n[std::size_t(i)]);
    p.lo = ci.lo;
    p.hi = ci.hi;
    if (n[std::size_t(i)]) p.value = double(k[std::size_t(i)]) / double(n[std::size_t(i)]);
    p.tooltip = b.key + " = " + p.label + "\n" +
                (p.value ? "success " + std::to_string(k[std::size_t(i)]) + " of " + std::to_string(n[std::size_t(i)]) +
                               " = " + pct(*p.value) + "\n95 % Wilson interval [" + pct(ci.lo) + ", " + pct(ci.hi) + "]"
                         : std::string("no runs"));
    p.data = {{"value", b.label(i)}, {"n", std::to_string(n[std::size_t(i)])}, {"k", std::to_string(k[std::size_t(i)])}};
    ch.points.push_back(std::move(p));
  }
  return svg::render_interval_chart(ch);
}

std::string one_parameter_section(const SweepData& d) {
  std::ostringstream o;
  o << "<h2 id=\"one-parameter\">One parameter at a time</h2>\n<p class=\"note\">Success rate against each varied "
       "parameter over all other values, with 95 % Wilson intervals.</p>\n<div class=\"row\">\n";
  for (const auto& key : d.varied) o << "<figure>" << one_parameter_chart(d, key) << "</figure>\n";
  o << "</div>\n";
  return o.str();
}

}  // namespace hexclimb::analysis::report_detail
