#pragma once
// Stage blending λ(t) (paper Fig. 11, SPEC §4): λ goes 0 → 1 over a stage of
// length t*, λ̇ ramps linearly up over σ = t*/4, stays constant, ramps down,
// and λ = 1 is reached at t̃1 = t0 + 0.98 t*.  We use w = 1/(σ (t̃1 − t0 − σ))
// (the paper's w = 1/(σ(t* − σ)) does not reach 1 at t̃1) so that λ and λ̇ are
// continuous.
namespace hexclimb {

struct Blend {
  double lambda;      ///< [-]
  double lambda_dot;  ///< [1/s]
};

/// `sigma_fraction` = σ / t* (the paper's 1/4); a manoeuvre may ramp faster or slower.
inline Blend blend(double t, double t0, double duration, double sigma_fraction = 0.25) {
  const double tau = t - t0;
  if (tau <= 0) return {0.0, 0.0};
  const double sigma = sigma_fraction * duration;
  const double t1 = 0.98 * duration;  // t̃1 − t0
  const double w = 1.0 / (sigma * (t1 - sigma));
  if (tau < sigma) return {w * tau * tau / 2, w * tau};
  if (tau < t1 - sigma) return {w * sigma * sigma / 2 + w * sigma * (tau - sigma), w * sigma};
  if (tau < t1) {
    const double u = tau - t1 + sigma;
    return {w * sigma * sigma / 2 + w * sigma * (tau - sigma) - w * u * u / 2, w * sigma - w * u};
  }
  return {1.0, 0.0};
}

}  // namespace hexclimb
