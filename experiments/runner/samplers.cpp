#include "experiments/runner/samplers.hpp"

#include <cassert>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <boost/random/sobol.hpp>

#include "experiments/runner/hash.hpp"

namespace hexclimb::runner {

std::vector<std::vector<double>> sample_unit_cube(SamplerKind kind, std::uint64_t seed, std::size_t dims,
                                                  std::uint64_t count) {
  std::vector<std::vector<double>> u(count, std::vector<double>(dims, 0.0));
  switch (kind) {
    case SamplerKind::None:
    case SamplerKind::Adaptive:  // its initial design asks for sobol or lhs (adaptive.cpp)
      return {};
    case SamplerKind::Random:
      for (std::uint64_t s = 0; s < count; ++s)
        for (std::size_t d = 0; d < dims; ++d) u[s][d] = unit_interval(counter_hash(seed, "random", {s, d}));
      return u;
    case SamplerKind::Lhs:
      for (std::size_t d = 0; d < dims; ++d) {
        std::vector<std::uint64_t> perm(count);
        std::iota(perm.begin(), perm.end(), 0);
        for (std::uint64_t i = count; i > 1; --i) {
          // Multiply-shift maps the 64-bit hash to [0, i) without modulo bias worth noting (i << 2^32).
          const std::uint64_t h = counter_hash(seed, "lhs-perm", {d, i});
          const std::uint64_t j = std::uint64_t((static_cast<unsigned __int128>(h) * i) >> 64);
          std::swap(perm[i - 1], perm[j]);
        }
        for (std::uint64_t s = 0; s < count; ++s) {
          const double jitter = unit_interval(counter_hash(seed, "lhs-jitter", {s, d}));
          u[s][d] = (double(perm[s]) + jitter) / double(count);
          if (u[s][d] >= 1.0) u[s][d] = std::nextafter(1.0, 0.0);
        }
      }
      return u;
    case SamplerKind::Sobol: {
      if (dims == 0) return u;
      boost::random::sobol gen(dims);
      for (std::uint64_t s = 0; s < count; ++s)
        for (std::size_t d = 0; d < dims; ++d) u[s][d] = std::ldexp(double(gen()), -64);
      return u;
    }
  }
  return u;
}

double map_to_range(const SampledRange& r, double u) {
  double x = r.scale == AxisScale::Linear ? r.lo + (r.hi - r.lo) * u : r.lo * std::pow(r.hi / r.lo, u);
  if (x < r.lo) x = r.lo;
  if (x >= r.hi) x = std::nextafter(r.hi, r.lo);
  return x;
}

std::vector<ParamValue> point_values(const SweepSpec& spec, const std::vector<std::vector<double>>& unit_samples,
                                     std::uint64_t point) {
  const std::uint64_t per_grid = spec.samples_per_grid_point();
  std::uint64_t g = point / per_grid;
  const std::uint64_t s = point % per_grid;
  std::vector<ParamValue> out(spec.grid.size() + spec.ranges.size());
  // Mixed radix, first axis slowest.
  for (std::size_t a = spec.grid.size(); a-- > 0;) {
    const auto n = spec.grid[a].values.size();
    out[a] = spec.grid[a].values[g % n];
    g /= n;
  }
  if (spec.sampler != SamplerKind::None) {
    if (s >= unit_samples.size()) throw std::logic_error("point_values: sample index out of range");
    for (std::size_t d = 0; d < spec.ranges.size(); ++d)
      out[spec.grid.size() + d] = map_to_range(spec.ranges[d], unit_samples[s][d]);
  }
  return out;
}

}  // namespace hexclimb::runner
