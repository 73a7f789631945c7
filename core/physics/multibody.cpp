#include "core/physics/multibody.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <Eigen/Dense>

namespace hexclimb {

namespace {
btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// Solid cylinder of radius r, length L along a local axis (0 x, 1 y, 2 z).
btVector3 cylinder_inertia(double m, double r, double L, int axis) {
  const double along = m * r * r / 2, across = m * (3 * r * r + L * L) / 12;
  btVector3 I(across, across, across);
  I[axis] = along;
  return I;
}
}  // namespace

struct Multibody::Scratch {
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;
};

void Multibody::Deleter::operator()(btMultiBody* mb) const { delete mb; }

Multibody::Multibody(const RobotModel& model, bool fixed_base) : model_(model), scratch_(std::make_unique<Scratch>()) {
  const RobotParams& p = model.p;
  const double box_mass = p.body_mass - kLegs * p.hip_mass;
  const btVector3 box_I(box_mass * (p.b * p.b + p.c * p.c) / 12, box_mass * (p.a * p.a + p.c * p.c) / 12,
                        box_mass * (p.a * p.a + p.b * p.b) / 12);
  mb_.reset(new btMultiBody(kJoints, box_mass, box_I, fixed_base, /*canSleep=*/false));
  const btQuaternion ident(0, 0, 0, 1);
  for (int leg = 0; leg < kLegs; ++leg) {
    const double s = model.side[leg];
    const int hip = 3 * leg, thigh = hip + 1, shank = hip + 2;
    // α: child turned by α about (0, 0, −s) — swings the leg forward for α > 0 on both sides.
    mb_->setupRevolute(hip, p.hip_mass, cylinder_inertia(p.hip_mass, p.hip_radius, 2 * p.hip_radius, 2), -1, ident,
                       btVector3(0, 0, -s), bt(model.body_p_attach[leg]), btVector3(0, 0, 0), true);
    // β: about (s, 0, 0) — lifts the thigh for β > 0.
    mb_->setupRevolute(thigh, p.thigh_mass, cylinder_inertia(p.thigh_mass, p.thigh_radius, p.l1, 1), hip, ident,
                       btVector3(s, 0, 0), btVector3(0, 0, 0), btVector3(0, s * p.l1 / 2, 0), true);
    // γ: about (−s, 0, 0) — bends the shank down for γ > 0.
    mb_->setupRevolute(shank, p.shank_mass, cylinder_inertia(p.shank_mass, p.shank_radius, p.l2, 1), thigh, ident,
                       btVector3(-s, 0, 0), btVector3(0, s * p.l1 / 2, 0), btVector3(0, s * p.l2 / 2, 0), true);
  }
  mb_->setLinearDamping(0);
  mb_->setAngularDamping(0);
  mb_->setMaxCoordinateVelocity(1e6);
  mb_->setCanSleep(false);
  mb_->setHasSelfCollision(false);
  mb_->setUseGyroTerm(true);
  mb_->finalizeMultiDof();
}

Multibody::~Multibody() = default;

void Multibody::set_state(const BaseState& b, const std::array<double, kJoints>& q, const std::array<double, kJoints>& qd) {
  mb_->setBasePos(bt(b.world_p));
  const Eigen::Quaterniond inv = b.world_q.conjugate();  // Bullet stores world → base
  mb_->setWorldToBaseRot(btQuaternion(inv.x(), inv.y(), inv.z(), inv.w()));
  mb_->setBaseVel(bt(b.world_v));
  mb_->setBaseOmega(bt(b.world_w));
  for (int j = 0; j < kJoints; ++j) {
    mb_->setJointPos(j, q[j]);
    mb_->setJointVel(j, qd[j]);
  }
}

BaseState Multibody::base() const {
  BaseState b;
  b.world_p = eig(mb_->getBasePos());
  const btQuaternion w2b = mb_->getWorldToBaseRot();
  b.world_q = Eigen::Quaterniond(w2b.w(), w2b.x(), w2b.y(), w2b.z()).conjugate();
  b.world_v = eig(mb_->getBaseVel());
  b.world_w = eig(mb_->getBaseOmega());
  return b;
}

double Multibody::q(int j) const { return mb_->getJointPos(j); }
double Multibody::qd(int j) const { return mb_->getJointVel(j); }

void Multibody::add_body_force(const Eigen::Vector3d& f) { mb_->addBaseForce(bt(f)); }

void Multibody::add_link_force_at(int link, const Eigen::Vector3d& f, const Eigen::Vector3d& p,
                                  const Eigen::Vector3d& p_com) {
  // Bullet applies link forces at the centre of mass, in world coordinates.
  mb_->addLinkForce(link, bt(f));
  mb_->addLinkTorque(link, bt((p - p_com).cross(f)));
}

void Multibody::add_joint_torque(int j, double tau) { mb_->addJointTorque(j, tau); }

void Multibody::step(double dt) {
  free_velocity_update(dt);
  advance_positions(dt);
}

void Multibody::free_velocity_update(double dt) {
  const btVector3 g(0, 0, -kGravity);
  mb_->addBaseForce(mb_->getBaseMass() * g);
  for (int i = 0; i < kJoints; ++i) mb_->addLinkForce(i, mb_->getLinkMass(i) * g);
  mb_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt, scratch_->r, scratch_->v, scratch_->m, false, false,
                                                            false);
  mb_->clearForcesAndTorques();
}

void Multibody::advance_positions(double dt) { mb_->stepPositionsMultiDof(dt); }

Eigen::Matrix<double, 6 + kJoints, 1> Multibody::velocity() const {
  Eigen::Matrix<double, 6 + kJoints, 1> v;
  v.segment<3>(0) = eig(mb_->getBaseVel());
  v.segment<3>(3) = eig(mb_->getBaseOmega());
  for (int j = 0; j < kJoints; ++j) v[6 + j] = mb_->getJointVel(j);
  return v;
}

void Multibody::set_velocity(const Eigen::Matrix<double, 6 + kJoints, 1>& v) {
  mb_->setBaseVel(btVector3(v[0], v[1], v[2]));
  mb_->setBaseOmega(btVector3(v[3], v[4], v[5]));
  for (int j = 0; j < kJoints; ++j) mb_->setJointVel(j, v[6 + j]);
}

namespace {
Eigen::Matrix3d rot(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix(); }
Eigen::Matrix3d skew(const Eigen::Vector3d& c) {
  Eigen::Matrix3d S;
  S << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  return S;
}
/// A rigid body's inertia in the coordinates (v, ω) of a reference point: mass m, centre of
/// mass c from the point, world inertia Ic about its centre.
Eigen::Matrix<double, 6, 6> body_inertia(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
  const Eigen::Matrix3d C = skew(c);
  Eigen::Matrix<double, 6, 6> I;
  I.topLeftCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  I.topRightCorner<3, 3>() = -m * C;
  I.bottomLeftCorner<3, 3>() = m * C;
  I.bottomRightCorner<3, 3>() = Ic - m * C * C;
  return I;
}
}  // namespace

Multibody::MassBlocks Multibody::mass_blocks() const {
  MassBlocks b;
  const Eigen::Matrix3d Rb = rot(mb_->getWorldToBaseRot()).transpose();
  b.base_p = eig(mb_->getBasePos());
  b.fixed_base = mb_->hasFixedBase();
  const btVector3& Ib = mb_->getBaseInertia();
  b.base = body_inertia(mb_->getBaseMass(), Eigen::Vector3d::Zero(),
                        Rb * Eigen::Vector3d(Ib.x(), Ib.y(), Ib.z()).asDiagonal() * Rb.transpose());
  for (int leg = 0; leg < kLegs; ++leg) {
    // World frames of the leg's three links (the chain base → α → β → γ).
    std::array<Eigen::Matrix<double, 6, 6>, 3> inertia;
    std::array<Eigen::Matrix<double, 6, 1>, 3> s;  // each joint's motion at the base point, (v, ω)
    Eigen::Matrix3d R = Rb;
    Eigen::Vector3d com = b.base_p;
    for (int k = 0; k < 3; ++k) {
      const int i = 3 * leg + k;
      const btMultibodyLink& L = mb_->getLink(i);
      R = R * rot(mb_->getParentToLocalRot(i)).transpose();
      com += R * eig(mb_->getRVector(i));
      b.axis[i] = R * eig(L.getAxisTop(0));
      b.pivot[i] = com - R * eig(L.m_dVector);
      const btVector3& I = mb_->getLinkInertia(i);
      inertia[k] = body_inertia(mb_->getLinkMass(i), com - b.base_p,
                                R * Eigen::Vector3d(I.x(), I.y(), I.z()).asDiagonal() * R.transpose());
      s[k].head<3>() = b.axis[i].cross(b.base_p - b.pivot[i]);
      s[k].tail<3>() = b.axis[i];
    }
    // Composite inertias of the subtrees below each joint: γ {shank}, β {thigh, shank}, α {all three}.
    std::array<Eigen::Matrix<double, 6, 6>, 3> comp;
    comp[2] = inertia[2];
    comp[1] = inertia[1] + comp[2];
    comp[0] = inertia[0] + comp[1];
    b.base += comp[0];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Matrix<double, 6, 1> Is = comp[k] * s[k];
      b.coupling[leg].col(k) = Is;
      for (int r = 0; r <= k; ++r) b.legs[leg](r, k) = b.legs[leg](k, r) = s[r].dot(Is);
    }
  }
  return b;
}

Eigen::Matrix<double, 3, 9> Multibody::MassBlocks::point_jacobian(int leg, const Eigen::Vector3d& x) const {
  Eigen::Matrix<double, 3, 9> J;
  J.leftCols<3>().setIdentity();
  J.block<3, 3>(0, 3) = -skew(x - base_p);
  for (int k = 0; k < 3; ++k) J.col(6 + k) = axis[3 * leg + k].cross(x - pivot[3 * leg + k]);
  return J;
}

Eigen::MatrixXd Multibody::MassBlocks::dense() const {
  const int n = 6 + kJoints;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  M.topLeftCorner<6, 6>() = base;
  for (int leg = 0; leg < kLegs; ++leg) {
    M.block<6, 3>(0, 6 + 3 * leg) = coupling[leg];
    M.block<3, 6>(6 + 3 * leg, 0) = coupling[leg].transpose();
    M.block<3, 3>(6 + 3 * leg, 6 + 3 * leg) = legs[leg];
  }
  return M;
}

Eigen::MatrixXd Multibody::inverse_mass_matrix() {
  const BaseState saved = base();
  std::array<double, kJoints> q{}, qd{}, zero{};
  for (int j = 0; j < kJoints; ++j) {
    q[j] = mb_->getJointPos(j);
    qd[j] = mb_->getJointVel(j);
  }
  const int n = 6 + kJoints;
  Eigen::MatrixXd Minv(n, n);
  for (int i = 0; i < n; ++i) {
    set_state({saved.world_p, saved.world_q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, q, zero);
    mb_->clearForcesAndTorques();
    if (i < 3) {
      btVector3 f(0, 0, 0);
      f[i] = 1;
      mb_->addBaseForce(f);
    } else if (i < 6) {
      btVector3 t(0, 0, 0);
      t[i - 3] = 1;
      mb_->addBaseTorque(t);
    } else {
      mb_->addJointTorque(i - 6, 1.0);
    }
    mb_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(1.0, scratch_->r, scratch_->v, scratch_->m, false, false,
                                                              false);
    const BaseState b = base();
    Minv.block<3, 1>(0, i) = b.world_v;
    Minv.block<3, 1>(3, i) = b.world_w;
    for (int j = 0; j < kJoints; ++j) Minv(6 + j, i) = mb_->getJointVel(j);
  }
  mb_->clearForcesAndTorques();
  set_state(saved, q, qd);
  return Minv;
}

Eigen::Vector3d Multibody::link_point_world(int link, const Eigen::Vector3d& local) const {
  return eig(mb_->localPosToWorld(link, bt(local)));
}

Eigen::Vector3d Multibody::shank_tip_local(int leg) const {
  return Eigen::Vector3d(0, model_.side[leg] * model_.p.l2 / 2, 0);
}

double Multibody::energy() const {
  const int n = kJoints + 1;
  std::vector<btVector3> omega(n), vel(n);
  mb_->compTreeLinkVelocities(omega.data(), vel.data());
  auto ke = [](double m, const btVector3& I, const btVector3& w, const btVector3& v) {
    return 0.5 * m * v.length2() + 0.5 * (I.x() * w.x() * w.x() + I.y() * w.y() * w.y() + I.z() * w.z() * w.z());
  };
  double e = ke(mb_->getBaseMass(), mb_->getBaseInertia(), omega[0], vel[0]);
  e += mb_->getBaseMass() * kGravity * mb_->getBasePos().z();
  for (int i = 0; i < kJoints; ++i) {
    e += ke(mb_->getLinkMass(i), mb_->getLinkInertia(i), omega[i + 1], vel[i + 1]);
    e += mb_->getLinkMass(i) * kGravity * mb_->localPosToWorld(i, btVector3(0, 0, 0)).z();
  }
  return e;
}

}  // namespace hexclimb
