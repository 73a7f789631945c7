#include "analysis/feasibility.hpp"

#include <cmath>
#include <cstdio>

#include "experiments/runner/record.hpp"
#include "experiments/runner/store.hpp"

namespace hexclimb::analysis {

using runner::SqlValue;

Interval wilson_interval(std::uint64_t successes, std::uint64_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = double(n), p = double(successes) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  // At k = 0 (k = n) the exact lower (upper) bound is 0 (1); centre − half (+ half)
  // only reaches it up to rounding (e.g. 5.55e-17), so those ends are set exactly.
  const double lo = successes == 0 ? 0.0 : std::max(0.0, centre - half);
  const double hi = successes >= n ? 1.0 : std::min(1.0, centre + half);
  return {lo, hi};
}

namespace {
double t_of(runner::AxisScale s, double v) { return s == runner::AxisScale::Log ? std::log(v) : v; }
double inv_t(runner::AxisScale s, double t) { return s == runner::AxisScale::Log ? std::exp(t) : t; }
std::string g4(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}
SqlValue sql_of(const ParamValue& v) {
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<std::int64_t>(&v)) return *i;
  if (auto b = std::get_if<bool>(&v)) return std::int64_t(*b ? 1 : 0);
  if (auto s = std::get_if<std::string>(&v)) return *s;
  if (auto a = std::get_if<Vec3Value>(&v)) return to_text(*a);
  return std::monostate{};
}
std::string strip_column(const std::string& key) { return key.rfind("p_", 0) == 0 ? key.substr(2) : key; }
bool key_matches(const std::string& declared, const std::string& asked) {
  return declared == asked || runner::param_column(declared) == asked;
}
}  // namespace

int AxisBinning::bin_of(const SqlValue& v) const {
  if (exact) {
    for (std::size_t i = 0; i < values.size(); ++i)
      if (runner::same_value(values[i], v)) return int(i);
    return -1;
  }
  double x;
  if (auto d = std::get_if<double>(&v)) x = *d;
  else if (auto i = std::get_if<std::int64_t>(&v)) x = double(*i);
  else return -1;
  if (!(x >= lo && x <= hi)) return -1;
  const double f = (t_of(scale, x) - t_of(scale, lo)) / (t_of(scale, hi) - t_of(scale, lo));
  return std::clamp(int(std::floor(f * bins)), 0, bins - 1);
}

double AxisBinning::bin_lo(int b) const {
  if (exact) {
    const SqlValue& v = values[std::size_t(b)];
    if (auto d = std::get_if<double>(&v)) return *d;
    if (auto i = std::get_if<std::int64_t>(&v)) return double(*i);
    return double(b);
  }
  return inv_t(scale, t_of(scale, lo) + (t_of(scale, hi) - t_of(scale, lo)) * b / bins);
}
double AxisBinning::bin_hi(int b) const { return exact ? bin_lo(b) : bin_lo(b + 1); }
double AxisBinning::bin_center(int b) const {
  if (exact) return bin_lo(b);
  return inv_t(scale, 0.5 * (t_of(scale, bin_lo(b)) + t_of(scale, bin_hi(b))));
}
std::string AxisBinning::label(int b) const {
  if (exact) return runner::sql_text(values[std::size_t(b)]);
  // bin_of() puts v == hi in the last bin: that bin is closed on the right.
  return "[" + g4(bin_lo(b)) + ", " + g4(bin_hi(b)) + (b == bins - 1 ? "]" : ")");
}

AxisBinning binning_for(const runner::SweepSpec& spec, const std::string& key) {
  for (const auto& a : spec.grid)
    if (key_matches(a.key, key)) {
      AxisBinning b;
      b.key = a.key;
      b.exact = true;
      b.scale = a.scale;
      for (const auto& v : a.values) b.values.push_back(sql_of(v));
      return b;
    }
  for (const auto& r : spec.ranges)
    if (key_matches(r.key, key)) {
      AxisBinning b;
      b.key = r.key;
      b.exact = false;
      b.lo = r.lo;
      b.hi = r.hi;
      b.scale = r.scale;
      b.bins = r.bins;
      return b;
    }
  std::string varied;
  for (const auto& k : spec.varied_keys()) varied += (varied.empty() ? "" : ", ") + k;
  throw InputError(spec.source + ": key '" + strip_column(key) + "' is not varied by sweep '" + spec.name +
                   "' (varied: " + (varied.empty() ? "none" : varied) + ")");
}

FeasibilityTable feasibility(runner::Db& db, std::int64_t sweep, const std::string& x_key, const std::string& y_key) {
  auto row = runner::sweep_by_id(db, sweep);
  if (!row) throw InputError(db.path() + ": no sweep with id " + std::to_string(sweep));
  const runner::SweepSpec spec = runner::parse_sweep_text(row->sweep_text, "sweep '" + row->name + "' in " + db.path());
  FeasibilityTable t{binning_for(spec, x_key), binning_for(spec, y_key), {}};
  const int nx = t.x.bin_count(), ny = t.y.bin_count();
  std::vector<std::uint64_t> n(std::size_t(nx * ny), 0), k(std::size_t(nx * ny), 0);
  const std::string xc = runner::param_column(t.x.key), yc = runner::param_column(t.y.key);
  runner::Stmt s = db.prepare("SELECT r.\"" + xc + "\", r.\"" + yc +
                              "\", r.success FROM runs r JOIN sweep_runs m ON m.key = r.key "
                              "WHERE m.sweep = ?1 AND r.status IN ('done', 'error')");
  s.bind(1, sweep);
  while (s.step()) {
    const int bx = t.x.bin_of(s.column(0)), by = t.y.bin_of(s.column(1));
    if (bx < 0 || by < 0) continue;
    const std::size_t c = std::size_t(bx * ny + by);
    ++n[c];
    if (s.column_int(2) == 1) ++k[c];
  }
  for (int bx = 0; bx < nx; ++bx)
    for (int by = 0; by < ny; ++by) {
      const std::size_t c = std::size_t(bx * ny + by);
      FeasibilityCell cell;
      cell.x_bin = bx;
      cell.y_bin = by;
      cell.x_label = t.x.label(bx);
      cell.y_label = t.y.label(by);
      cell.x_center = t.x.bin_center(bx);
      cell.y_center = t.y.bin_center(by);
      cell.runs = n[c];
      cell.successes = k[c];
      cell.success_rate = n[c] ? double(k[c]) / double(n[c]) : 0.0;
      cell.ci95 = wilson_interval(k[c], n[c]);
      t.cells.push_back(cell);
    }
  return t;
}

std::int64_t latest_sweep_varying(runner::Db& db, const std::string& x_key, const std::string& y_key) {
  auto sweeps = runner::load_sweeps(db);
  for (auto it = sweeps.rbegin(); it != sweeps.rend(); ++it) {
    const auto spec = runner::parse_sweep_text(it->sweep_text, it->sweep_path);
    bool hx = false, hy = false;
    for (const auto& k : spec.varied_keys()) {
      hx |= key_matches(k, x_key);
      hy |= key_matches(k, y_key);
    }
    if (hx && hy) return it->id;
  }
  throw InputError(db.path() + ": no sweep varies both '" + strip_column(x_key) + "' and '" + strip_column(y_key) + "'");
}

}  // namespace hexclimb::analysis
