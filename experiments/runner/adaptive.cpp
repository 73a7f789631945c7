#include "experiments/runner/adaptive.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "experiments/runner/samplers.hpp"

namespace hexclimb::runner {

namespace {

constexpr double kChi2_95 = 5.991464547107979;  ///< 95 % quantile of chi-squared, 2 degrees of freedom (m and w jointly)
constexpr double kLogBetaMin = 0.0;             ///< slope 1/w in [1, 1e3] (t units): w from the whole range …
constexpr double kLogBetaMax = 6.907755278982137;  ///< … down to 1e-3 of it (log 1e3)

/// log σ(z), stable for large |z|.
double log_sigmoid(double z) { return z >= 0 ? -std::log1p(std::exp(-z)) : z - std::log1p(std::exp(z)); }

struct Obs {
  double t;
  bool success;
};

double log_likelihood(const std::vector<Obs>& obs, int dir, double m, double log_beta) {
  const double beta = std::exp(log_beta);
  double ll = 0;
  for (const auto& o : obs) {
    const double z = double(dir) * beta * (o.t - m);
    ll += log_sigmoid(o.success ? z : -z);
  }
  return ll;
}

/// max over the slope of the log-likelihood at 50 % point m (golden section on log β: the
/// log-likelihood is concave in β, hence unimodal in log β).
double profile(const std::vector<Obs>& obs, int dir, double m) {
  if (obs.empty()) return 0;
  const double g = 0.6180339887498949;
  double a = kLogBetaMin, b = kLogBetaMax;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = log_likelihood(obs, dir, m, c), fd = log_likelihood(obs, dir, m, d);
  for (int it = 0; it < 32; ++it) {
    if (fc >= fd) {
      b = d; d = c; fd = fc;
      c = b - g * (b - a);
      fc = log_likelihood(obs, dir, m, c);
    } else {
      a = c; c = d; fc = fd;
      d = a + g * (b - a);
      fd = log_likelihood(obs, dir, m, d);
    }
  }
  return std::max({fc, fd, log_likelihood(obs, dir, m, kLogBetaMin), log_likelihood(obs, dir, m, kLogBetaMax)});
}

struct Band {
  double lo, hi, est;
};

/// Maximum-likelihood 50 % point and its 95 % profile-likelihood band in [0, 1].
Band band_of(const std::vector<Obs>& obs, int dir) {
  if (obs.empty()) return {0, 1, 0.5};
  std::vector<double> cand;
  for (int i = 0; i <= 64; ++i) cand.push_back(double(i) / 64);
  std::vector<double> ts;
  for (const auto& o : obs) ts.push_back(o.t);
  std::sort(ts.begin(), ts.end());
  ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
  for (std::size_t i = 0; i < ts.size(); ++i) {
    cand.push_back(ts[i]);
    if (i + 1 < ts.size()) cand.push_back(0.5 * (ts[i] + ts[i + 1]));
  }
  std::sort(cand.begin(), cand.end());
  cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
  std::vector<double> pl(cand.size());
  std::size_t best = 0;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    pl[i] = profile(obs, dir, cand[i]);
    if (pl[i] > pl[best]) best = i;
  }
  const double cut = pl[best] - 0.5 * kChi2_95;
  std::size_t first = best, last = best;
  for (std::size_t i = 0; i < cand.size(); ++i)
    if (pl[i] >= cut) { first = std::min(first, i); last = std::max(last, i); }
  auto refine = [&](double in, double out) {  // the crossing of the cut between an inside and an outside candidate
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (in + out);
      (profile(obs, dir, mid) >= cut ? in : out) = mid;
    }
    return in;
  };
  Band b{cand[first], cand[last], cand[best]};
  if (first > 0) b.lo = refine(cand[first], cand[first - 1]);
  if (last + 1 < cand.size()) b.hi = refine(cand[last], cand[last + 1]);
  // Among equally likely points (noise-free outcomes: the bracket), the middle one.
  std::size_t f = best, l = best;
  while (f > 0 && pl[f - 1] >= pl[best] - 1e-12) --f;
  while (l + 1 < cand.size() && pl[l + 1] >= pl[best] - 1e-12) ++l;
  b.est = 0.5 * (cand[f] + cand[l]);
  return b;
}

std::vector<std::size_t> slice_axes(const SweepSpec& spec) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < spec.ranges.size(); ++i)
    if (spec.ranges[i].key != spec.adaptive.boundary_axis) out.push_back(i);
  return out;
}

/// Slice index per non-boundary axis (first slowest).
std::vector<int> slice_digits(const SweepSpec& spec, std::size_t slice) {
  const auto axes = slice_axes(spec);
  std::vector<int> d(axes.size());
  for (std::size_t a = axes.size(); a-- > 0;) {
    const auto n = std::size_t(spec.ranges[axes[a]].slices);
    d[a] = int(slice % n);
    slice /= n;
  }
  return d;
}

}  // namespace

double wilson_half_width(int k, int n) {
  if (n <= 0) return 1;
  const double z = 1.959963984540054, p = double(k) / n, z2n = z * z / n;
  return z * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n)) / (1 + z2n);
}

std::size_t boundary_axis_index(const SweepSpec& spec) {
  for (std::size_t i = 0; i < spec.ranges.size(); ++i)
    if (spec.ranges[i].key == spec.adaptive.boundary_axis) return i;
  throw std::logic_error("adaptive sweep without its boundary axis");
}

std::size_t slice_count(const SweepSpec& spec) {
  std::size_t n = 1;
  for (auto a : slice_axes(spec)) n *= std::size_t(spec.ranges[a].slices);
  return n;
}

double slice_value(const SampledRange& r, int i) {
  const double t = r.slices <= 1 ? 0.5 : double(i) / double(r.slices - 1);
  if (r.slices > 1 && i == r.slices - 1) return r.hi;
  if (r.slices > 1 && i == 0) return r.lo;
  return boundary_value(r, t);
}

double boundary_value(const SampledRange& r, double t) {
  if (t <= 0) return r.lo;
  if (t >= 1) return r.hi;
  return r.scale == AxisScale::Linear ? r.lo + (r.hi - r.lo) * t : r.lo * std::pow(r.hi / r.lo, t);
}

double boundary_position(const SampledRange& r, double v) {
  return r.scale == AxisScale::Linear ? (v - r.lo) / (r.hi - r.lo) : std::log(v / r.lo) / std::log(r.hi / r.lo);
}

std::vector<double> design_values(const SweepSpec& spec, const DesignRun& run) {
  std::vector<double> v(spec.ranges.size());
  const auto axes = slice_axes(spec);
  const auto digits = slice_digits(spec, run.slice);
  for (std::size_t a = 0; a < axes.size(); ++a) v[axes[a]] = slice_value(spec.ranges[axes[a]], digits[a]);
  v[boundary_axis_index(spec)] = boundary_value(spec.ranges[boundary_axis_index(spec)], run.t);
  return v;
}

std::vector<DesignRun> initial_design(const SweepSpec& spec) {
  const auto& a = spec.adaptive;
  const std::size_t by = boundary_axis_index(spec);
  const auto axes = slice_axes(spec);
  const std::size_t slices = slice_count(spec);
  std::vector<std::pair<std::size_t, double>> points;  // (slice, t)
  if (a.initial == "grid") {
    const std::size_t per = std::size_t(a.initial_count) / slices;
    for (std::size_t s = 0; s < slices; ++s)
      for (std::size_t j = 0; j < per; ++j) points.emplace_back(s, (double(j) + 0.5) / double(per));
  } else {
    const auto u = sample_unit_cube(a.initial == "lhs" ? SamplerKind::Lhs : SamplerKind::Sobol, spec.seed,
                                    spec.ranges.size(), std::uint64_t(a.initial_count));
    for (const auto& row : u) {
      std::size_t s = 0;
      for (auto ax : axes) {
        const int n = spec.ranges[ax].slices;
        s = s * std::size_t(n) + std::size_t(std::min(n - 1, int(row[ax] * n)));
      }
      points.emplace_back(s, row[by]);
    }
  }
  std::vector<DesignRun> out;
  for (std::size_t p = 0; p < points.size(); ++p)
    for (std::int64_t r = 0; r < spec.replicates; ++r) {
      DesignRun d;
      d.run_index = out.size();
      d.point = p;
      d.replicate = std::uint64_t(r);
      d.round = 0;
      d.slice = points[p].first;
      d.t = points[p].second;
      out.push_back(d);
    }
  return out;
}

BoundaryEstimate estimate_boundary(const SweepSpec& spec, const std::vector<DesignRun>& runs,
                                   const std::vector<Outcome>& outcomes) {
  if (runs.size() != outcomes.size()) throw std::logic_error("estimate_boundary: runs and outcomes differ in length");
  const auto& a = spec.adaptive;
  const SampledRange& by = spec.ranges[boundary_axis_index(spec)];
  const auto axes = slice_axes(spec);
  BoundaryEstimate e;
  // Direction: success grows along the axis where the successes lie higher on average.
  double ts = 0, tf = 0;
  int ns = 0, nf = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (outcomes[i] == 1) { ts += runs[i].t; ++ns; }
    if (outcomes[i] == 0) { tf += runs[i].t; ++nf; }
  }
  e.direction = ns > 0 && nf > 0 && ts / ns < tf / nf ? -1 : 1;
  const std::size_t slices = slice_count(spec);
  std::vector<std::vector<Obs>> obs(slices);
  // Per slice: outcomes per design point (t → {runs, successes}).
  std::vector<std::map<double, std::pair<int, int>>> points(slices);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (outcomes[i] < 0) continue;
    obs[runs[i].slice].push_back({runs[i].t, outcomes[i] == 1});
    auto& pt = points[runs[i].slice][runs[i].t];
    ++pt.first;
    pt.second += outcomes[i] == 1;
  }
  e.target_met = true;
  for (std::size_t s = 0; s < slices; ++s) {
    SliceBoundary b;
    b.slice = s;
    const auto digits = slice_digits(spec, s);
    for (std::size_t k = 0; k < axes.size(); ++k) b.slice_values.push_back(slice_value(spec.ranges[axes[k]], digits[k]));
    for (const auto& o : obs[s]) { ++b.runs; b.successes += o.success; }
    const Band band = band_of(obs[s], e.direction);
    b.t_lo = band.lo;
    b.t_hi = band.hi;
    b.t_est = band.est;
    b.band_lo = boundary_value(by, band.lo);
    b.band_hi = boundary_value(by, band.hi);
    b.estimate = boundary_value(by, band.est);
    b.half_width = 0.5 * (b.band_hi - b.band_lo);
    b.at_edge = band.lo <= 0 || band.hi >= 1;
    double nearest = 2;
    for (const auto& [t, c] : points[s])
      if (std::abs(t - band.est) < nearest) {
        nearest = std::abs(t - band.est);
        b.boundary_point = boundary_value(by, t);
        b.boundary_point_runs = c.first;
        b.wilson_half_width = wilson_half_width(c.second, c.first);
      }
    if (a.resolution > 0) b.score = std::max(b.score, b.half_width / a.resolution);
    if (a.wilson_half_width > 0) b.score = std::max(b.score, b.wilson_half_width / a.wilson_half_width);
    b.done = b.score <= 1;
    e.target_met = e.target_met && b.done;
    e.worst_half_width = std::max(e.worst_half_width, b.half_width);
    e.worst_wilson = std::max(e.worst_wilson, b.wilson_half_width);
    e.slices.push_back(std::move(b));
  }
  return e;
}

std::vector<DesignRun> next_round(const SweepSpec& spec, const std::vector<DesignRun>& runs,
                                  const std::vector<Outcome>& outcomes, std::int64_t round) {
  const auto& a = spec.adaptive;
  const std::int64_t left = a.budget - std::int64_t(runs.size());
  if (left <= 0) return {};
  const BoundaryEstimate e = estimate_boundary(spec, runs, outcomes);
  std::vector<const SliceBoundary*> need;
  for (const auto& s : e.slices)
    if (!s.done) need.push_back(&s);
  if (need.empty()) return {};
  std::stable_sort(need.begin(), need.end(), [](const SliceBoundary* x, const SliceBoundary* y) { return x->score > y->score; });
  const std::int64_t n = std::min(a.batch, left);
  std::vector<int> count(need.size(), 0);
  for (std::int64_t i = 0; i < n; ++i) ++count[std::size_t(i) % need.size()];

  std::uint64_t next_point = 0;
  std::map<std::pair<std::size_t, double>, std::pair<std::uint64_t, std::uint64_t>> known;  // (slice, t) → (point, replicates)
  for (const auto& r : runs) {
    next_point = std::max(next_point, r.point + 1);
    auto& k = known[{r.slice, r.t}];
    k.first = r.point;
    k.second = std::max(k.second, r.replicate + 1);
  }
  std::vector<DesignRun> out;
  auto add = [&](std::size_t slice, double t) {
    DesignRun d;
    d.run_index = runs.size() + out.size();
    d.round = round;
    d.slice = slice;
    d.t = t;
    auto it = known.find({slice, t});
    if (it != known.end()) {  // the same point again: a replicate
      d.point = it->second.first;
      d.replicate = it->second.second++;
    } else {
      d.point = next_point++;
      d.replicate = 0;
      known[{slice, t}] = {d.point, 1};
    }
    out.push_back(d);
  };
  for (std::size_t i = 0; i < need.size(); ++i) {
    const SliceBoundary& s = *need[i];
    const int k = count[i];
    if (k == 0) continue;
    const bool band_at_target = a.resolution <= 0 || s.half_width <= a.resolution;
    if (band_at_target && s.boundary_point_runs > 0) {
      const double t = boundary_position(spec.ranges[boundary_axis_index(spec)], s.boundary_point);
      // The stored point's exact t (the value round trip may differ in the last bit).
      double exact = t, best = 2;
      for (const auto& r : runs)
        if (r.slice == s.slice && std::abs(r.t - t) < best) { best = std::abs(r.t - t); exact = r.t; }
      for (int j = 0; j < k; ++j) add(s.slice, exact);
    } else {
      for (int j = 0; j < k; ++j) add(s.slice, s.t_lo + (s.t_hi - s.t_lo) * double(j + 1) / double(k + 1));
    }
  }
  return out;
}

}  // namespace hexclimb::runner
