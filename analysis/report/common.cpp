// Pieces every part of the report page shares: number formatting, the failure modes
// in page order, per-cell aggregates over the feasibility table's binning, bin labels
// and units (analysis/report/internal.hpp).
#include <cstdio>
#include <ctime>
#include <set>
#include <stdexcept>

#include "analysis/report/internal.hpp"

namespace hexclimb::analysis::report_detail {

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}
std::string pct(double x) { return fmt("%.1f", 100.0 * x) + " %"; }
std::string pct0(double x) { return fmt("%.0f", 100.0 * x) + " %"; }
std::string g4(double x) { return fmt("%.4g", x); }
std::string esc(const std::string& s) { return svg::escape(s); }

double as_real(const SqlValue& v, double fallback) {
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<std::int64_t>(&v)) return double(*i);
  return fallback;
}
std::string as_text(const SqlValue& v) {
  if (std::holds_alternative<std::monostate>(v)) return "";
  return runner::sql_text(v);
}

std::uint64_t count_success(const std::vector<ReportRun>& runs) {
  std::uint64_t k = 0;
  for (const auto& r : runs) k += r.success ? 1 : 0;
  return k;
}

/// Failure modes in the order the page lists them (SPEC §7), then any other alphabetically.
const std::vector<std::string>& known_modes() {
  static const std::vector<std::string> m{"slip", "fall", "collision", "unreachable", "timeout", "numerical", "error"};
  return m;
}
std::vector<std::string> modes_present(const std::vector<ReportRun>& runs) {
  std::set<std::string> seen;
  for (const auto& r : runs)
    if (!r.success) seen.insert(r.outcome);
  std::vector<std::string> out;
  for (const auto& m : known_modes())
    if (seen.erase(m)) out.push_back(m);
  for (const auto& m : seen) out.push_back(m);
  return out;
}

/// Seconds since the epoch of "YYYY-MM-DDTHH:MM:SS(.mmm)Z"; NaN if it does not parse.
double parse_utc(const std::string& s) {
  int Y, M, D, h, m;
  double sec;
  if (std::sscanf(s.c_str(), "%d-%d-%dT%d:%d:%lfZ", &Y, &M, &D, &h, &m, &sec) != 6)
    return std::numeric_limits<double>::quiet_NaN();
  std::tm tm{};
  tm.tm_year = Y - 1900;
  tm.tm_mon = M - 1;
  tm.tm_mday = D;
  tm.tm_hour = h;
  tm.tm_min = m;
  return double(timegm(&tm)) + sec;
}

std::string duration_text(double s) {
  if (!std::isfinite(s)) return "–";
  if (s < 120) return fmt("%.1f s", s);
  if (s < 7200) return fmt("%.1f min", s / 60);
  return fmt("%.2f h", s / 3600);
}

/// A map cell at c's bins, marked empty (no runs) or few (fewer than min_runs).
svg::MapCell cell_frame(const FeasibilityCell& c, std::uint64_t runs, int min_runs) {
  svg::MapCell mc;
  mc.x_bin = c.x_bin;
  mc.y_bin = c.y_bin;
  mc.empty = runs == 0;
  mc.few = runs > 0 && runs < std::uint64_t(min_runs);
  return mc;
}

/// Index of a varied key in data.varied.  @pre the key is varied (binning_for checked it)
std::size_t varied_index(const SweepData& d, const std::string& key) {
  for (std::size_t i = 0; i < d.varied.size(); ++i)
    if (d.varied[i] == key) return i;
  throw std::logic_error("report: key '" + key + "' missing from the varied keys");
}

/// Per-cell aggregates over the feasibility table's cells, binned by the table's own
/// AxisBinning::bin_of.  Checks that its counts equal the table's (one binning, one count).
std::vector<CellAgg> aggregate(const SweepData& d, const FeasibilityTable& t) {
  const int nx = t.x.bin_count(), ny = t.y.bin_count();
  std::vector<CellAgg> agg(std::size_t(nx * ny));
  const std::size_t ix = varied_index(d, t.x.key), iy = varied_index(d, t.y.key);
  for (const auto& r : d.runs) {
    const int bx = t.x.bin_of(r.params[ix]), by = t.y.bin_of(r.params[iy]);
    if (bx < 0 || by < 0) continue;
    CellAgg& a = agg[std::size_t(bx * ny + by)];
    ++a.runs;
    if (!r.variant.empty()) {
      ++a.variants[r.variant];
      if (r.success) ++a.variant_successes[r.variant];
    }
    if (r.success) {
      ++a.successes;
      for (int k = 0; k < 3; ++k) a.torque[k].add(r.torque_peak_norm[k]);
      a.slip.add(r.slip_total_m);
      a.saturation.add(r.saturation_s);
    } else {
      ++a.failures[r.outcome];
      ++a.stages[r.failure_stage.empty() ? "(none)" : r.failure_stage];
    }
  }
  for (const auto& c : t.cells) {
    const CellAgg& a = agg[std::size_t(c.x_bin * ny + c.y_bin)];
    if (a.runs != c.runs || a.successes != c.successes)
      throw std::logic_error("report: cell (" + c.x_label + ", " + c.y_label + ") counts " + std::to_string(a.runs) +
                             "/" + std::to_string(a.successes) + " runs but feasibility() counts " +
                             std::to_string(c.runs) + "/" + std::to_string(c.successes));
  }
  return agg;
}

/// Label of a bin as shown on axes and in tooltips: numeric grid values to 6 significant
/// digits (0.36000000000000004 shows as 0.36); data-* attributes keep the exact label().
std::string display_label(const AxisBinning& b, int bin) {
  if (b.exact) {
    const SqlValue& v = b.values[std::size_t(bin)];
    if (std::holds_alternative<double>(v)) return fmt("%.6g", std::get<double>(v));
  }
  return b.label(bin);
}

std::vector<std::string> bin_labels(const AxisBinning& b) {
  std::vector<std::string> out;
  for (int i = 0; i < b.bin_count(); ++i) out.push_back(b.label(i));
  return out;
}
std::vector<std::string> display_labels(const AxisBinning& b) {
  std::vector<std::string> out;
  for (int i = 0; i < b.bin_count(); ++i) out.push_back(display_label(b, i));
  return out;
}

std::string unit_of(const SweepData& d, const std::string& key) {
  auto it = d.units.find(key);
  return it == d.units.end() ? known_unit(key) : it->second;
}
runner::AxisScale scale_of(const SweepData& d, const std::string& key) {
  auto it = d.scales.find(key);
  return it == d.scales.end() ? runner::AxisScale::Linear : it->second;
}

std::string cell_where(const FeasibilityTable& t, const FeasibilityCell& c) {
  return t.x.key + " = " + display_label(t.x, c.x_bin) + ", " + t.y.key + " = " + display_label(t.y, c.y_bin);
}

std::string failures_text(const CellAgg& a, const std::vector<std::string>& modes) {
  std::string s;
  for (const auto& m : modes) {
    auto it = a.failures.find(m);
    if (it != a.failures.end()) s += (s.empty() ? "" : ", ") + m + " " + std::to_string(it->second);
  }
  return s.empty() ? "none" : s;
}

std::string outcome_of(const ReportRun& r) {
  if (r.success) return "success";
  return r.outcome + (r.failure_stage.empty() ? "" : " in " + r.failure_stage) +
         (std::isfinite(r.failure_time_s) ? " at " + fmt("%.2f", r.failure_time_s) + " s" : "");
}

}  // namespace hexclimb::analysis::report_detail
