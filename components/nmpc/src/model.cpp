#include "gust/nmpc/model.hpp"

#include <cmath>

namespace gust::nmpc {

namespace {

// r3 = R e3 and its partials d r3 / d(roll, pitch, yaw) as the columns of dr.
void body_z_and_partials(double roll, double pitch, double yaw, Eigen::Vector3d* r3,
                         Eigen::Matrix3d* dr) {
  const double cf = std::cos(roll), sf = std::sin(roll);
  const double ct = std::cos(pitch), st = std::sin(pitch);
  const double cp = std::cos(yaw), sp = std::sin(yaw);
  *r3 << cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf;
  if (dr) {
    dr->col(0) << -cp * st * sf + sp * cf, -sp * st * sf - cp * cf, -ct * sf;
    dr->col(1) << cp * ct * cf, sp * ct * cf, -st * cf;
    dr->col(2) << -sp * st * cf + cp * sf, cp * st * cf + sp * sf, 0.0;
  }
}

// The non-trivial blocks of df/dx: dv'/dv (3x3) and dv'/deuler (3x3); dv'/dT = r3.
struct JacBlocks {
  Eigen::Matrix3d dv_dv;
  Eigen::Matrix3d dv_de;
  Eigen::Vector3d r3;
};

JacBlocks jac_blocks(const ModelParams& m, const State& x, const Input& u) {
  JacBlocks j;
  Eigen::Matrix3d dr;
  body_z_and_partials(x[kRoll], x[kPitch], x[kYaw], &j.r3, &dr);
  const Eigen::Vector3d v = x.segment<3>(kVel);
  const double r3v = j.r3.dot(v);
  j.dv_dv = -m.drag * (Eigen::Matrix3d::Identity() - j.r3 * j.r3.transpose());
  // d/de of [T r3 - kd (v - r3 (r3.v))] = T dr + kd (dr (r3.v) + r3 (dr^T v)^T)
  j.dv_de = u[kThrust] * dr + m.drag * (dr * r3v + j.r3 * (dr.transpose() * v).transpose());
  return j;
}

// Product J * M for the structured continuous Jacobian J = df/dx (rows p: [0 I 0],
// rows v: [0 dv_dv dv_de], rows euler: 0), M with kNx rows.
template <int C>
Eigen::Matrix<double, kNx, C> apply_jx(const JacBlocks& j, const Eigen::Matrix<double, kNx, C>& mat) {
  Eigen::Matrix<double, kNx, C> out;
  out.template topRows<3>() = mat.template middleRows<3>(kVel);
  out.template middleRows<3>(kVel).noalias() =
      j.dv_dv * mat.template middleRows<3>(kVel) + j.dv_de * mat.template bottomRows<3>();
  out.template bottomRows<3>().setZero();
  return out;
}

// df/du: rows v: [0 0 0 r3], rows euler: [I 0].
MatB ju(const JacBlocks& j) {
  MatB b = MatB::Zero();
  b.block<3, 1>(kVel, kThrust) = j.r3;
  b.block<3, 3>(kRoll, 0).setIdentity();
  return b;
}

}  // namespace

Eigen::Vector3d body_z(double roll, double pitch, double yaw) {
  Eigen::Vector3d r3;
  body_z_and_partials(roll, pitch, yaw, &r3, nullptr);
  return r3;
}

State dynamics(const ModelParams& m, const State& x, const Input& u, const Eigen::Vector3d& b_ext) {
  const Eigen::Vector3d r3 = body_z(x[kRoll], x[kPitch], x[kYaw]);
  const Eigen::Vector3d v = x.segment<3>(kVel);
  State f;
  f.segment<3>(kPos) = v;
  f.segment<3>(kVel) = u[kThrust] * r3 - m.drag * (v - r3 * r3.dot(v)) + b_ext;
  f[kVel + 2] -= m.gravity;
  f.segment<3>(kRoll) = u.head<3>();
  return f;
}

void dynamics_jacobians(const ModelParams& m, const State& x, const Input& u, MatA* a, MatB* b) {
  const JacBlocks j = jac_blocks(m, x, u);
  if (a) {
    a->setZero();
    a->block<3, 3>(kPos, kVel).setIdentity();
    a->block<3, 3>(kVel, kVel) = j.dv_dv;
    a->block<3, 3>(kVel, kRoll) = j.dv_de;
  }
  if (b) *b = ju(j);
}

State rk4_step(const ModelParams& m, const State& x, const Input& u, const Eigen::Vector3d& b_ext,
               MatA* a, MatB* b) {
  const double h = m.ts;
  const State k1 = dynamics(m, x, u, b_ext);
  const State x2 = x + 0.5 * h * k1;
  const State k2 = dynamics(m, x2, u, b_ext);
  const State x3 = x + 0.5 * h * k2;
  const State k3 = dynamics(m, x3, u, b_ext);
  const State x4 = x + h * k3;
  const State k4 = dynamics(m, x4, u, b_ext);
  const State next = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  if (a || b) {
    // Sensitivities of the stages: dk_i = J_x(x_i) dx_i + J_u(x_i) du, with
    // dx_i = dx + c_i h dk_{i-1}. Carried as [d/dx | d/du] (9 x 13).
    using Sens = Eigen::Matrix<double, kNx, kNx + kNu>;
    Sens id = Sens::Zero();
    id.leftCols<kNx>().setIdentity();
    const JacBlocks j1 = jac_blocks(m, x, u);
    const JacBlocks j2 = jac_blocks(m, x2, u);
    const JacBlocks j3 = jac_blocks(m, x3, u);
    const JacBlocks j4 = jac_blocks(m, x4, u);
    Sens d1 = apply_jx(j1, id);
    d1.rightCols<kNu>() += ju(j1);
    Sens d2 = apply_jx<kNx + kNu>(j2, id + 0.5 * h * d1);
    d2.rightCols<kNu>() += ju(j2);
    Sens d3 = apply_jx<kNx + kNu>(j3, id + 0.5 * h * d2);
    d3.rightCols<kNu>() += ju(j3);
    Sens d4 = apply_jx<kNx + kNu>(j4, id + h * d3);
    d4.rightCols<kNu>() += ju(j4);
    const Sens total = id + (h / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
    if (a) *a = total.leftCols<kNx>();
    if (b) *b = total.rightCols<kNu>();
  }
  return next;
}

double hover_thrust(const ModelParams& m, const Eigen::Vector3d& b_ext) {
  return (Eigen::Vector3d(0, 0, m.gravity) - b_ext).norm();
}

}  // namespace gust::nmpc
