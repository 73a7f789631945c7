#pragma once
// The least friction a stance needs (SPEC §9): a linear feasibility programme
// solved with Clp, bisected on the friction coefficient μ.
//
// Unknowns: the contact force f_i on each standing foot (world frame, on the
// foot, from the surface).  Constraints:
//   friction   f_i in the pyramid of K ≥ 32 sides inscribed in the cone
//              |f_t| ≤ μ n·f; its edges are n + μ e_k, e_k = cos θ_k t1 + sin θ_k t2,
//              θ_k = 2πk/K (t1: the world x axis projected on the tangent plane,
//              or y where n ∥ x).  Inscribed, so μ* is never optimistic; it
//              overstates the cone's μ* by at most 1/cos(π/K) − 1 (0.48 % at K = 32).
//   unilateral n·f_i ≥ 0 (implied by the pyramid; explicit where a cone is relaxed)
//   balance    Σ f_i + m g = 0,  Σ (p_i − c) × f_i = 0   (c: centre of mass of every link)
//   torque     |g_j − a_j·f_leg(j)| ≤ U_max,j for every joint j: τ = g_leg(φ) − Jᵀ f
//              at rest (M = U), a_j = J column of the contact point in world
//              coordinates; joints of legs with no standing foot have τ = g_j.
//
// μ* is the least μ on the lattice μ_k = k · 1e-4 at which the LP is feasible
// (feasibility is monotone in μ: the pyramid only grows), so the true infimum
// lies in (μ* − 1e-4, μ*].  μ* = ∞ where no friction is enough; the reason then
// names the binding constraint group, found by relaxing one group at a time.
//
// What μ* means: the LP picks the best force distribution; the servo does not
// get to choose one.  μ* is a lower bound on the friction the robot needs.
#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hexclimb {

constexpr int kPyramidSides = 32;       ///< K, sides of the friction pyramid (≥ 32)
constexpr double kFrictionStep = 1e-4;  ///< lattice of μ* [-]
constexpr double kFrictionMax = 100.0;  ///< μ* above this is reported as ∞ [-]

/// By how much the inscribed K-sided pyramid overstates μ* at worst: 1/cos(π/K) − 1.
double pyramid_overstatement(int sides = kPyramidSides);

struct StaticsContact {
  int leg;                  ///< 0..5 (names "foot N" in reasons)
  Eigen::Vector3d world_p;  ///< contact point, on the surface [m]
  Eigen::Vector3d world_n;  ///< outward unit normal of the surface [-]
};

struct StaticsJoint {
  std::string name;         ///< e.g. "leg 3 beta"
  int contact = -1;         ///< index into contacts whose force loads this joint, −1 none
  Eigen::Vector3d world_a = Eigen::Vector3d::Zero();  ///< τ = g − a·f_contact [m]
  double g_nm = 0;          ///< drive torque holding the leg's links against gravity (f = 0) [N·m]
  double u_max_nm = 0;      ///< |τ| ≤ u_max [N·m]
};

/// One stance as a linear programme (robot-independent; see core/statics/stance.hpp).
struct StaticsProblem {
  std::vector<StaticsContact> contacts;
  std::vector<StaticsJoint> joints;
  double mass_kg = 0;
  Eigen::Vector3d world_com = Eigen::Vector3d::Zero();                  ///< [m]
  Eigen::Vector3d world_gravity = Eigen::Vector3d(0, 0, -9.81);       ///< [m/s²]
};

struct StaticsOptions {
  int pyramid_sides = kPyramidSides;
  bool torque_limits = true;  ///< false: the drives are unlimited (tests, the squeeze infimum)
};

/// What one LP may leave out (binding-constraint search).
struct Relax {
  int cone = -1;          ///< this contact's pyramid becomes the half-space n·f ≥ 0
  int joint = -1;         ///< this joint's torque limit is dropped
  bool all_torque = false;
};

struct LeastFriction {
  double mu = std::numeric_limits<double>::infinity();  ///< μ* on the lattice; +inf: none
  long lattice = -1;         ///< μ* = lattice · kFrictionStep; −1 for ∞
  bool at_most = false;      ///< only "μ* ≤ the hint" was established (mu, lattice = the hint)
  std::string reason;        ///< ∞: the binding group ("no standing foot", "leg 3 beta torque", "balance", …)
  std::vector<Eigen::Vector3d> forces;  ///< a feasible force distribution at mu (per contact) [N]
  int lps = 0;               ///< LPs solved
};

/// A Clp model kept across solves, so that a run of similar LPs starts from the
/// previous basis.  Not shared between threads; results depend only on the
/// sequence of problems given to it (create one per pure computation).
class StaticsSolver {
 public:
  explicit StaticsSolver(StaticsOptions opts = {});
  ~StaticsSolver();
  StaticsSolver(const StaticsSolver&) = delete;
  StaticsSolver& operator=(const StaticsSolver&) = delete;

  const StaticsOptions& options() const { return opts_; }

  /// Is the stance feasible at friction μ (μ = +inf: cones replaced by half-spaces)?
  /// `forces` (optional) receives a feasible distribution.
  bool feasible(const StaticsProblem& p, double mu, const Relax& relax = {},
                std::vector<Eigen::Vector3d>* forces = nullptr);

  /// μ* of a stance.  With `hint_lattice` ≥ 0: if the stance is feasible at that
  /// lattice point, stop there (at_most = true unless the hint is 0, where μ* = 0
  /// exactly): a caller after the largest μ* over many stances needs no more.
  /// Above the hint the answer is the lattice point a full bisection gives; the search
  /// gallops up from the hint, `first_step` lattice points first (e.g. the last rise).
  LeastFriction least_friction(const StaticsProblem& p, long hint_lattice = -1, long first_step = 1);

  /// Constraint groups binding at a finite μ* > 0 (lattice point k): those whose
  /// relaxation alone makes lattice point k − 1 feasible — "foot 3 cone",
  /// "leg 3 beta torque".  Empty when none does alone (see active_constraints).
  std::vector<std::string> binding(const StaticsProblem& p, const LeastFriction& r);

  /// The distribution at friction μ that gives every standing foot the largest common
  /// reserve R ≤ r_max (as with_reserve: f_i = R n_i + f'_i, f'_i in the cone at μ): the
  /// stance's forces (not the f'_i) in `forces`, R returned; −1 where μ admits none (R ≥ 0).
  double max_reserve(const StaticsProblem& p, double mu, double r_max, std::vector<Eigen::Vector3d>* forces);

  int lps() const { return lps_; }            ///< LPs Clp solved
  int certified() const { return certified_; } ///< feasibility shown by the last basis, without Clp

  struct Clp;  ///< the Clp model and the LP arrays (opaque)

 private:
  std::string infinite_reason(const StaticsProblem& p);
  std::unique_ptr<Clp> clp_;
  StaticsOptions opts_;
  int lps_ = 0;
  int certified_ = 0;
};

/// How far each constraint is from its limit at a force distribution, relative to
/// the limit (cones: to μ cos(π/K) N, torques: to U_max): contacts in order, then joints.
struct Slack {
  std::string name;  ///< "foot 3 cone", "leg 3 beta torque"
  double relative;   ///< 0: at the limit; +inf: unlimited
};
std::vector<Slack> constraint_slack(const StaticsProblem& p, const std::vector<Eigen::Vector3d>& forces, double mu,
                                    const StaticsOptions& opts = {});

/// Constraints active (within 1e-6 relative) at a force distribution: the
/// fall-back description of what binds when no single relaxation helps.
std::vector<std::string> active_constraints(const StaticsProblem& p, const std::vector<Eigen::Vector3d>& forces,
                                            double mu, const StaticsOptions& opts = {});

/// Tangent basis (t1, t2) of the pyramid at normal n (t1: x projected, or y where n ∥ x).
std::pair<Eigen::Vector3d, Eigen::Vector3d> pyramid_basis(const Eigen::Vector3d& n);

}  // namespace hexclimb
