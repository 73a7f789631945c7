#include "core/statics/least_friction.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <ClpSimplex.hpp>
#include <Eigen/LU>

namespace hexclimb {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr long kLatticeMax = long(kFrictionMax / kFrictionStep + 0.5);
constexpr long kLatticeOne = long(1.0 / kFrictionStep + 0.5);

double lattice_mu(long k) { return double(k) / double(kLatticeOne); }

std::string foot_name(int leg) { return "foot " + std::to_string(leg + 1); }

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

/// Shape of one contact's columns in the LP.
enum class Form { Pyramid, Normal, HalfSpace };

}  // namespace

double pyramid_overstatement(int sides) { return 1.0 / std::cos(M_PI / sides) - 1.0; }

std::pair<Eigen::Vector3d, Eigen::Vector3d> pyramid_basis(const Eigen::Vector3d& n) {
  Eigen::Vector3d t1 = Eigen::Vector3d::UnitX() - n.x() * n;
  if (t1.norm() < 1e-6) t1 = Eigen::Vector3d::UnitY() - n.y() * n;
  t1.normalize();
  return {t1, n.cross(t1)};
}

// Column-major LP data for Clp, rebuilt per solve (the sizes are tiny); the
// ClpSimplex object and the last basis are kept, so that similar LPs in a row
// start warm.
struct StaticsSolver::Clp {
  ClpSimplex model;
  std::vector<int> shape, last_shape;  ///< what the basis below belongs to
  std::vector<unsigned char> status;
  /// The last basis whose basic solution was feasible, and its shape: in a bisection the last
  /// LP is often the infeasible end, and this one the better guess for the next μ.
  std::vector<unsigned char> feasible_status;
  std::vector<int> feasible_shape;
  /// What each column and row of the LP is (a foot's generator, a joint's torque row, …), for
  /// the LP just built and for the one `status` belongs to: a basis is carried over to an LP
  /// of another shape (another set of standing feet, a relaxed constraint) by these names.
  std::vector<int> col_id, row_id, last_col_id, last_row_id;
  std::vector<int> start, index;
  std::vector<double> value, cl, cu, obj, rl, ru;
  std::vector<int> col_contact;          ///< contact of each force column, −1: an elastic slack
  std::vector<Eigen::Vector3d> col_gen;  ///< its force per unit value [N]
  std::vector<int> slack_joint;          ///< elastic slack columns: joint index
  std::vector<double> cos_k, sin_k;      ///< the pyramid's edge directions θ_k = 2πk/K
  std::vector<double> cos_f, sin_f;      ///< its face normals' directions φ_k = 2π(k + ½)/K
  std::vector<std::vector<int>> contact_joints;  ///< per contact: joints with a torque row it loads
  Clp() {
    model.setLogLevel(0);
    model.scaling(0);  // rows are O(1) already; scaling dominated the cost of these tiny LPs
  }
};

StaticsSolver::StaticsSolver(StaticsOptions opts) : clp_(std::make_unique<Clp>()), opts_(opts) {
  if (opts_.pyramid_sides < kPyramidSides)
    throw std::logic_error("StaticsSolver: the friction pyramid needs at least 32 sides");
  for (int k = 0; k < opts_.pyramid_sides; ++k) {
    const double th = 2 * M_PI * k / opts_.pyramid_sides;
    clp_->cos_k.push_back(std::cos(th));
    clp_->sin_k.push_back(std::sin(th));
    const double ph = 2 * M_PI * (k + 0.5) / opts_.pyramid_sides;
    clp_->cos_f.push_back(std::cos(ph));
    clp_->sin_f.push_back(std::sin(ph));
  }
}
StaticsSolver::~StaticsSolver() = default;

namespace {

struct Built {
  int rows = 0;
  std::vector<int> joint_row;  ///< per joint: its torque row, −1 none
};

/// Fills the LP for (p, μ, relax) into `c`; `elastic` adds slack columns to the
/// torque rows whose sum (relative to U_max) is minimised.
Built build_lp(const StaticsProblem& p, const StaticsOptions& o, double mu, const Relax& relax, bool elastic,
               StaticsSolver::Clp& c) {
  Built b;
  b.rows = 6;
  b.joint_row.assign(p.joints.size(), -1);
  const bool limits = o.torque_limits && !relax.all_torque;
  if (limits || elastic)
    for (std::size_t j = 0; j < p.joints.size(); ++j)
      if (p.joints[j].contact >= 0 && int(j) != relax.joint) b.joint_row[j] = b.rows++;
  c.rl.assign(b.rows, 0);
  c.ru.assign(b.rows, 0);
  const Eigen::Vector3d weight_support = -p.mass_kg * p.world_gravity;  // Σ f = −m g
  for (int d = 0; d < 3; ++d) c.rl[d] = c.ru[d] = weight_support[d];
  for (std::size_t j = 0; j < p.joints.size(); ++j) {
    const int r = b.joint_row[j];
    if (r < 0) continue;
    const StaticsJoint& J = p.joints[j];
    // τ = g − a·f ∈ [−U, U]  ⇔  a·f ∈ [g − U, g + U]
    c.rl[r] = J.g_nm - J.u_max_nm;
    c.ru[r] = J.g_nm + J.u_max_nm;
  }
  c.start.clear();
  c.index.clear();
  c.value.clear();
  c.cl.clear();
  c.cu.clear();
  c.obj.clear();
  c.col_contact.clear();
  c.col_gen.clear();
  c.slack_joint.clear();
  c.col_id.clear();
  c.row_id.assign(b.rows, 0);
  for (int d = 0; d < 6; ++d) c.row_id[d] = d;
  for (std::size_t j = 0; j < p.joints.size(); ++j)
    if (b.joint_row[j] >= 0) c.row_id[b.joint_row[j]] = 6 + int(j);
  c.shape.assign({b.rows, int(elastic), limits ? 1 : 0, relax.joint});
  const int K = o.pyramid_sides;
  c.contact_joints.assign(p.contacts.size(), {});
  for (std::size_t j = 0; j < p.joints.size(); ++j)
    if (b.joint_row[j] >= 0) c.contact_joints[p.joints[j].contact].push_back(int(j));
  for (std::size_t i = 0; i < p.contacts.size(); ++i) {
    const StaticsContact& ct = p.contacts[i];
    const Form form = (std::isinf(mu) || int(i) == relax.cone) ? Form::HalfSpace : mu == 0 ? Form::Normal : Form::Pyramid;
    c.shape.push_back(int(form));
    const auto [t1, t2] = pyramid_basis(ct.world_n);
    const Eigen::Vector3d r = ct.world_p - p.world_com;
    int generator = 0;  // the column's place in its foot's form (its name: foot, form, place)
    auto column = [&](const Eigen::Vector3d& g, double lo, double hi) {
      c.col_id.push_back((ct.leg * 4 + int(form)) * 64 + generator++);
      c.start.push_back(int(c.index.size()));
      const Eigen::Vector3d m = r.cross(g);
      for (int d = 0; d < 3; ++d) {
        if (g[d] != 0) { c.index.push_back(d); c.value.push_back(g[d]); }
      }
      for (int d = 0; d < 3; ++d) {
        if (m[d] != 0) { c.index.push_back(3 + d); c.value.push_back(m[d]); }
      }
      for (int j : c.contact_joints[i]) {
        const double a = p.joints[j].world_a.dot(g);
        if (a != 0) { c.index.push_back(b.joint_row[j]); c.value.push_back(a); }
      }
      c.cl.push_back(lo);
      c.cu.push_back(hi);
      c.obj.push_back(0);
      c.col_contact.push_back(int(i));
      c.col_gen.push_back(g);
    };
    switch (form) {
      case Form::Pyramid:
        for (int k = 0; k < K; ++k) column(ct.world_n + mu * (c.cos_k[k] * t1 + c.sin_k[k] * t2), 0, COIN_DBL_MAX);
        break;
      case Form::Normal: column(ct.world_n, 0, COIN_DBL_MAX); break;
      case Form::HalfSpace:  // n·f ≥ 0, any tangential force (non-negative columns: Clp's dual
                             // simplex wrongly reported free-column LPs infeasible)
        column(ct.world_n, 0, COIN_DBL_MAX);
        for (const Eigen::Vector3d& t : {t1, Eigen::Vector3d(-t1), t2, Eigen::Vector3d(-t2)}) column(t, 0, COIN_DBL_MAX);
        break;
    }
  }
  if (elastic)
    for (std::size_t j = 0; j < p.joints.size(); ++j) {
      const int r = b.joint_row[j];
      if (r < 0) continue;
      const double w = 1.0 / std::max(p.joints[j].u_max_nm, 1e-3);
      for (double sign : {-1.0, 1.0}) {
        c.col_id.push_back(-1 - 2 * int(j) - (sign > 0));
        c.start.push_back(int(c.index.size()));
        c.index.push_back(r);
        c.value.push_back(sign);
        c.cl.push_back(0);
        c.cu.push_back(COIN_DBL_MAX);
        c.obj.push_back(w);
        c.col_contact.push_back(-1);
        c.col_gen.push_back(Eigen::Vector3d::Zero());
        c.slack_joint.push_back(int(j));
      }
    }
  c.start.push_back(int(c.index.size()));
  return b;
}

/// Largest violation of the LP's constraints by `forces`, relative to the weight scale.
double violation(const StaticsProblem& p, const StaticsOptions& o, const Relax& relax, double mu,
                 const std::vector<Eigen::Vector3d>& f, const StaticsSolver::Clp& c) {
  const double scale = std::max(1.0, p.mass_kg * p.world_gravity.norm());
  Eigen::Vector3d F = p.mass_kg * p.world_gravity, M = Eigen::Vector3d::Zero();
  double worst = 0;
  for (std::size_t i = 0; i < p.contacts.size(); ++i) {
    F += f[i];
    M += (p.contacts[i].world_p - p.world_com).cross(f[i]);
    const double N = p.contacts[i].world_n.dot(f[i]);
    worst = std::max(worst, -N / scale);
    if (!std::isinf(mu) && int(i) != relax.cone) {
      const Eigen::Vector3d ft = f[i] - N * p.contacts[i].world_n;
      // the polygon's inradius is μ N cos(π/K): the norm may exceed that (up to μN), so check the faces
      const auto [t1, t2] = pyramid_basis(p.contacts[i].world_n);
      const int K = o.pyramid_sides;
      const double inner = mu * std::cos(M_PI / K) * N;
      const double a = t1.dot(ft), b = t2.dot(ft);
      for (int k = 0; k < K; ++k) worst = std::max(worst, (c.cos_f[k] * a + c.sin_f[k] * b - inner) / scale);
    }
  }
  worst = std::max({worst, F.norm() / scale, M.norm() / scale});
  if (o.torque_limits && !relax.all_torque)
    for (std::size_t j = 0; j < p.joints.size(); ++j) {
      if (int(j) == relax.joint) continue;
      const StaticsJoint& J = p.joints[j];
      const double tau = J.g_nm - (J.contact >= 0 ? J.world_a.dot(f[J.contact]) : 0.0);
      worst = std::max(worst, (std::fabs(tau) - J.u_max_nm) / scale);
    }
  return worst;
}

/// The basic solution of the current LP data for the basis stored in c.status (nonbasic
/// columns at 0, nonbasic rows at the bound their status names), as contact forces; false
/// when the basis does not fit or is singular.  Whether it is feasible is for the caller
/// to check.
bool basis_certificate(const StaticsSolver::Clp& c, const std::vector<unsigned char>& status, int rows,
                       std::vector<Eigen::Vector3d>& f) {
  const int ncol = int(c.cl.size());
  if (status.size() != std::size_t(ncol + rows)) return false;
  std::vector<int> basic, row_pos(rows, -1);
  std::vector<double> rhs;
  for (int j = 0; j < ncol; ++j) {
    const int st = status[j] & 7;
    if (st == ClpSimplex::basic) basic.push_back(j);
    else if (st != ClpSimplex::atLowerBound || c.cl[j] != 0) return false;
  }
  for (int i = 0; i < rows; ++i) {
    const int st = status[ncol + i] & 7;
    if (st == ClpSimplex::basic) continue;
    double v;
    if (st == ClpSimplex::atLowerBound) v = c.rl[i];
    else if (st == ClpSimplex::atUpperBound) v = c.ru[i];
    else if (st == ClpSimplex::isFixed && c.rl[i] == c.ru[i]) v = c.rl[i];
    else return false;
    row_pos[i] = int(rhs.size());
    rhs.push_back(v);
  }
  const int m = int(basic.size());
  if (m != int(rhs.size()) || m == 0) return false;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, m);
  for (int k = 0; k < m; ++k)
    for (int e = c.start[basic[k]]; e < c.start[basic[k] + 1]; ++e)
      if (row_pos[c.index[e]] >= 0) A(row_pos[c.index[e]], k) = c.value[e];
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
  if (!(std::fabs(lu.determinant()) > 1e-300)) return false;
  const Eigen::VectorXd x = lu.solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), m));
  if (!x.allFinite()) return false;
  std::size_t contacts = 0;
  for (int cc : c.col_contact) contacts = std::max<std::size_t>(contacts, cc + 1);
  f.assign(contacts, Eigen::Vector3d::Zero());
  for (int k = 0; k < m; ++k)
    if (c.col_contact[basic[k]] >= 0) f[c.col_contact[basic[k]]] += x[k] * c.col_gen[basic[k]];
  return true;
}

/// The contact forces of a primal solution x of the LP in `c`: each generator column's share
/// (columns of no contact — slacks, the reserve — left out).
std::vector<Eigen::Vector3d> contact_forces(const StaticsSolver::Clp& c, const double* x, std::size_t contacts) {
  std::vector<Eigen::Vector3d> f(contacts, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < c.col_contact.size(); ++k)
    if (c.col_contact[k] >= 0) f[std::size_t(c.col_contact[k])] += x[k] * c.col_gen[k];
  return f;
}

/// The last basis, mapped by name onto the LP just loaded (of another shape): columns and rows
/// it also has keep their status, new columns start at their lower bound (0), new rows basic.
/// Any basis is dual feasible for these zero-objective LPs, and Clp repairs a basis with too
/// many or too few basic variables or a singular one, so this only decides where it starts.
void carry_basis(StaticsSolver::Clp& c, int ncol, int rows) {
  auto find = [](const std::vector<int>& ids, int id) {
    const auto it = std::find(ids.begin(), ids.end(), id);
    return it == ids.end() ? -1 : int(it - ids.begin());
  };
  unsigned char* st = c.model.statusArray();
  const int last_ncol = int(c.last_col_id.size());
  for (int j = 0; j < ncol; ++j) {
    const int k = find(c.last_col_id, c.col_id[j]);
    st[j] = k >= 0 ? c.status[std::size_t(k)] : (unsigned char)ClpSimplex::atLowerBound;
  }
  for (int i = 0; i < rows; ++i) {
    const int k = find(c.last_row_id, c.row_id[i]);
    st[ncol + i] = k >= 0 ? c.status[std::size_t(last_ncol + k)] : (unsigned char)ClpSimplex::basic;
  }
}

}  // namespace

bool StaticsSolver::feasible(const StaticsProblem& p, double mu, const Relax& relax,
                             std::vector<Eigen::Vector3d>* forces) {
  Clp& c = *clp_;
  if (p.contacts.empty()) return false;
  // Joints loaded by no contact force hold only their own leg: τ = g, no unknown.
  if (opts_.torque_limits && !relax.all_torque)
    for (std::size_t j = 0; j < p.joints.size(); ++j)
      if (p.joints[j].contact < 0 && int(j) != relax.joint && std::fabs(p.joints[j].g_nm) > p.joints[j].u_max_nm)
        return false;
  const Built b = build_lp(p, opts_, mu, relax, false, c);
  auto solve = [&](bool warm) {
    ++lps_;
    const int ncol = int(c.cl.size());
    c.model.loadProblem(ncol, b.rows, c.start.data(), c.index.data(), c.value.data(), c.cl.data(), c.cu.data(),
                        c.obj.data(), c.rl.data(), c.ru.data());
    if (warm && c.shape == c.last_shape && c.status.size() == std::size_t(ncol + b.rows))
      std::memcpy(c.model.statusArray(), c.status.data(), c.status.size());
    else if (warm && !c.last_col_id.empty())
      carry_basis(c, ncol, b.rows);
    c.model.dual(0, 0);
    const int st = c.model.status();
    c.status.assign(c.model.statusArray(), c.model.statusArray() + ncol + b.rows);
    c.last_shape = c.shape;
    c.last_col_id = c.col_id;
    c.last_row_id = c.row_id;
    return st;
  };
  auto extract = [&](std::vector<Eigen::Vector3d>& f) { f = contact_forces(c, c.model.primalColumnSolution(), p.contacts.size()); };
  std::vector<Eigen::Vector3d> f;
  // The last basis, if it has the same shape, may still be feasible for this LP (a nearby
  // stance, or the same stance at a nearby μ): its basic solution, checked against every
  // constraint, is then a certificate and Clp is not called; so may the last basis that was
  // feasible (in a bisection, the upper end's).  Otherwise Clp solves, warm.
  auto certified = [&](const std::vector<unsigned char>& status) {
    return basis_certificate(c, status, b.rows, f) && violation(p, opts_, relax, mu, f, c) <= 1e-9;
  };
  const bool from_last = c.shape == c.last_shape && certified(c.status);
  if (from_last || (c.shape == c.feasible_shape && c.feasible_status != c.status && certified(c.feasible_status))) {
    ++certified_;
    if (!from_last) c.status = c.feasible_status;  // the basis that holds goes on
    c.last_shape = c.shape;
    c.last_col_id = c.col_id;
    c.last_row_id = c.row_id;
    c.feasible_status = c.status;
    c.feasible_shape = c.shape;
    if (forces) *forces = std::move(f);
    return true;
  }
  int st = solve(true);
  if (st == 0) {
    extract(f);
    // A warm start that ends on a bad point is retried cold (never seen; cheap insurance).
    if (violation(p, opts_, relax, mu, f, c) > 1e-6) {
      st = solve(false);
      if (st == 0) extract(f);
    }
  } else if (st != 1) {
    st = solve(false);
    if (st == 0) extract(f);
  }
  if (st != 0 && st != 1) throw std::logic_error("Clp returned status " + std::to_string(st) + " on a statics LP");
  if (st == 0) {
    c.feasible_status = c.status;
    c.feasible_shape = c.shape;
    if (forces) *forces = std::move(f);
  }
  return st == 0;
}

double StaticsSolver::max_reserve(const StaticsProblem& p, double mu, double r_max,
                                 std::vector<Eigen::Vector3d>* forces) {
  if (p.contacts.empty()) return -1;
  Clp& c = *clp_;
  const Built b = build_lp(p, opts_, mu, {}, false, c);
  // One more column, R ∈ [0, r_max], maximised: R n_i on every foot enters the balance and
  // the torque rows of the joints that foot loads.
  c.start.pop_back();
  c.start.push_back(int(c.index.size()));
  Eigen::Vector3d fsum = Eigen::Vector3d::Zero(), msum = Eigen::Vector3d::Zero();
  for (const StaticsContact& ct : p.contacts) {
    fsum += ct.world_n;
    msum += (ct.world_p - p.world_com).cross(ct.world_n);
  }
  for (int d = 0; d < 3; ++d)
    if (fsum[d] != 0) { c.index.push_back(d); c.value.push_back(fsum[d]); }
  for (int d = 0; d < 3; ++d)
    if (msum[d] != 0) { c.index.push_back(3 + d); c.value.push_back(msum[d]); }
  for (std::size_t j = 0; j < p.joints.size(); ++j) {
    const int r = b.joint_row[j];
    if (r < 0) continue;
    const double a = p.joints[j].world_a.dot(p.contacts[std::size_t(p.joints[j].contact)].world_n);
    if (a != 0) { c.index.push_back(r); c.value.push_back(a); }
  }
  c.cl.push_back(0);
  c.cu.push_back(r_max);
  c.obj.push_back(-1);
  c.start.push_back(int(c.index.size()));
  ++lps_;
  const int ncol = int(c.cl.size());
  c.model.loadProblem(ncol, b.rows, c.start.data(), c.index.data(), c.value.data(), c.cl.data(), c.cu.data(),
                      c.obj.data(), c.rl.data(), c.ru.data());
  c.model.primal(0);
  c.last_shape.clear();  // this LP's basis is no start for the feasibility LPs
  c.last_col_id.clear();
  c.feasible_shape.clear();
  if (c.model.status() != 0) return -1;
  const double* x = c.model.primalColumnSolution();
  const double R = x[ncol - 1];
  if (forces) {
    *forces = contact_forces(c, x, p.contacts.size());
    for (std::size_t i = 0; i < p.contacts.size(); ++i) (*forces)[i] += R * p.contacts[i].world_n;
  }
  return R;
}

std::string StaticsSolver::infinite_reason(const StaticsProblem& p) {
  if (p.contacts.empty()) return "no standing foot";
  if (opts_.torque_limits) {
    std::vector<std::string> own;  // swing legs that cannot hold themselves
    for (const StaticsJoint& j : p.joints)
      if (j.contact < 0 && std::fabs(j.g_nm) > j.u_max_nm) own.push_back(j.name + " torque");
    if (!own.empty()) return join(own, ", ") + " (its leg's own weight)";
    std::vector<std::string> alone;
    for (std::size_t j = 0; j < p.joints.size(); ++j) {
      if (p.joints[j].contact < 0) continue;
      Relax r;
      r.joint = int(j);
      if (feasible(p, kInf, r)) alone.push_back(p.joints[j].name + " torque");
    }
    if (!alone.empty()) return join(alone, " or ");
    Relax all;
    all.all_torque = true;
    if (feasible(p, kInf, all)) {
      // No single limit is to blame: the least total excess names the joints together.
      Clp& c = *clp_;
      const Built b = build_lp(p, opts_, kInf, {}, true, c);
      ++lps_;
      c.model.loadProblem(int(c.cl.size()), b.rows, c.start.data(), c.index.data(), c.value.data(), c.cl.data(),
                          c.cu.data(), c.obj.data(), c.rl.data(), c.ru.data());
      c.model.dual(0, 0);
      c.last_shape.clear();
      std::vector<std::string> over;
      if (c.model.status() == 0) {
        const double* x = c.model.primalColumnSolution();
        std::vector<double> excess(p.joints.size(), 0.0);
        const std::size_t first = c.col_contact.size() - c.slack_joint.size();
        for (std::size_t k = 0; k < c.slack_joint.size(); ++k) excess[c.slack_joint[k]] += x[first + k];
        for (std::size_t j = 0; j < p.joints.size(); ++j)
          if (excess[j] > 1e-6 * std::max(1.0, p.joints[j].u_max_nm)) over.push_back(p.joints[j].name);
      }
      return "torque limits together: " + (over.empty() ? std::string("several joints") : join(over, " + "));
    }
  }
  return "balance (pushing forces at the standing feet cannot carry the weight and its moment)";
}

LeastFriction StaticsSolver::least_friction(const StaticsProblem& p, long hint, long first_step) {
  LeastFriction r;
  const int lps0 = lps_;
  auto finish = [&](LeastFriction& out) -> LeastFriction& {
    out.lps = lps_ - lps0;
    return out;
  };
  auto at = [&](long k, std::vector<Eigen::Vector3d>* f) { return feasible(p, lattice_mu(k), {}, f); };
  auto infinite = [&]() -> LeastFriction& {
    r.reason = infinite_reason(p);
    return finish(r);
  };
  if (p.contacts.empty()) return infinite();
  std::vector<Eigen::Vector3d> f;
  long lo = 0, hi = -1, step = kLatticeOne;
  if (hint >= 0) {
    // The common case of a caller after the largest μ*: one LP at the hint.
    hint = std::min(hint, kLatticeMax);
    if (at(hint, &f)) {
      r.mu = lattice_mu(hint);
      r.lattice = hint;
      r.at_most = hint > 0;
      r.forces = std::move(f);
      return finish(r);
    }
    lo = hint;
    step = std::max(1L, first_step);
  } else {
    if (!feasible(p, kInf)) return infinite();
    if (at(0, &f)) {
      r.mu = 0;
      r.lattice = 0;
      r.forces = std::move(f);
      return finish(r);
    }
  }
  std::vector<Eigen::Vector3d> f_hi;
  // Gallop up from lo (infeasible) until a feasible lattice point, then bisect.  From a
  // hint, whether any friction is enough is asked only once a few steps found none.
  bool bounded = hint < 0;
  for (int steps = 0; hi < 0; ++steps) {
    if (!bounded && steps == 4) {
      if (!feasible(p, kInf)) return infinite();
      bounded = true;
    }
    if (lo >= kLatticeMax) {
      r.reason = "needs friction above " + std::to_string(int(kFrictionMax));
      return finish(r);
    }
    const long k = std::min(lo + step, kLatticeMax);
    if (at(k, &f)) {
      hi = k;
      f_hi = f;
    } else {
      lo = k;
      step *= 2;
    }
  }
  while (hi - lo > 1) {
    const long mid = lo + (hi - lo) / 2;
    if (at(mid, &f)) {
      hi = mid;
      f_hi = f;
    } else {
      lo = mid;
    }
  }
  r.lattice = hi;
  r.mu = lattice_mu(hi);
  r.forces = std::move(f_hi);
  return finish(r);
}

std::vector<std::string> StaticsSolver::binding(const StaticsProblem& p, const LeastFriction& r) {
  std::vector<std::string> out;
  if (r.lattice <= 0 || r.at_most) return out;
  const double below = lattice_mu(r.lattice - 1);
  // Candidates: a binding constraint is (all but) active at every force distribution at μ*,
  // so only those within 1 % of their limit at r.forces are tried.
  const std::vector<Slack> slack = constraint_slack(p, r.forces, r.mu, opts_);
  for (std::size_t i = 0; i < p.contacts.size(); ++i) {
    if (slack.size() == p.contacts.size() + p.joints.size() && slack[i].relative > 0.01) continue;
    Relax rx;
    rx.cone = int(i);
    if (feasible(p, below, rx)) out.push_back(foot_name(p.contacts[i].leg) + " cone");
  }
  if (opts_.torque_limits)
    for (std::size_t j = 0; j < p.joints.size(); ++j) {
      if (p.joints[j].contact < 0) continue;
      if (slack.size() == p.contacts.size() + p.joints.size() && slack[p.contacts.size() + j].relative > 0.01) continue;
      Relax rx;
      rx.joint = int(j);
      if (feasible(p, below, rx)) out.push_back(p.joints[j].name + " torque");
    }
  return out;
}

std::vector<Slack> constraint_slack(const StaticsProblem& p, const std::vector<Eigen::Vector3d>& f, double mu,
                                    const StaticsOptions& o) {
  std::vector<Slack> out;
  if (f.size() != p.contacts.size()) return out;
  const int K = o.pyramid_sides;
  for (std::size_t i = 0; i < p.contacts.size(); ++i) {
    const Eigen::Vector3d& n = p.contacts[i].world_n;
    const double N = n.dot(f[i]);
    const Eigen::Vector3d ft = f[i] - N * n;
    const auto [t1, t2] = pyramid_basis(n);
    double worst = -kInf;  // the largest face value d_k·f_t − μ cos(π/K) N
    for (int k = 0; k < K; ++k) {
      const double ph = 2 * M_PI * (k + 0.5) / K;
      worst = std::max(worst, (std::cos(ph) * t1 + std::sin(ph) * t2).dot(ft) - mu * std::cos(M_PI / K) * N);
    }
    const double cap = mu * std::cos(M_PI / K) * N;  // the face's reach: slack relative to it
    out.push_back({foot_name(p.contacts[i].leg) + " cone", cap > 0 ? -worst / cap : (worst >= -1e-9 ? 0.0 : kInf)});
  }
  for (const StaticsJoint& J : p.joints) {
    const double tau = J.g_nm - (J.contact >= 0 ? J.world_a.dot(f[J.contact]) : 0.0);
    out.push_back({J.name + " torque", o.torque_limits ? (J.u_max_nm - std::fabs(tau)) / std::max(J.u_max_nm, 1e-9) : kInf});
  }
  return out;
}

std::vector<std::string> active_constraints(const StaticsProblem& p, const std::vector<Eigen::Vector3d>& f, double mu,
                                            const StaticsOptions& o) {
  std::vector<std::string> out;
  for (const Slack& s : constraint_slack(p, f, mu, o))
    if (s.relative <= 1e-6) out.push_back(s.name);
  return out;
}

}  // namespace hexclimb
