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
  const btVector3 g(0, 0, -kGravity);
  mb_->addBaseForce(mb_->getBaseMass() * g);
  for (int i = 0; i < kJoints; ++i) mb_->addLinkForce(i, mb_->getLinkMass(i) * g);
  mb_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt, scratch_->r, scratch_->v, scratch_->m, false, false,
                                                            false);
  mb_->stepPositionsMultiDof(dt);
  mb_->clearForcesAndTorques();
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
