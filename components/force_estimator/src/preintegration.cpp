#include "gust/force_estimator/preintegration.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "gust/force_estimator/so3.hpp"

namespace gust::force_estimator {

namespace {

template <class S, class Get>
auto interpolate(const std::vector<S>& s, TimeNs t, Get get) {
  using V = decltype(get(s.front()));
  if (t <= s.front().stamp) return V(get(s.front()));
  if (t >= s.back().stamp) return V(get(s.back()));
  auto it = std::lower_bound(s.begin(), s.end(), t,
                             [](const S& a, TimeNs tt) { return a.stamp < tt; });
  const S& b = *it;
  const S& a = *(it - 1);
  const double w = static_cast<double>(t - a.stamp) / static_cast<double>(b.stamp - a.stamp);
  return V(get(a) + w * (get(b) - get(a)));
}

}  // namespace

Eigen::Vector3d interpolate_accel(const std::vector<ImuMeasurement>& s, TimeNs t) {
  return interpolate(s, t, [](const ImuMeasurement& m) -> Eigen::Vector3d { return m.accel; });
}
Eigen::Vector3d interpolate_gyro(const std::vector<ImuMeasurement>& s, TimeNs t) {
  return interpolate(s, t, [](const ImuMeasurement& m) -> Eigen::Vector3d { return m.gyro; });
}
double interpolate_thrust(const std::vector<ThrustSample>& s, TimeNs t) {
  return interpolate(s, t, [](const ThrustSample& m) -> double { return m.thrust; });
}

Preintegration::Preintegration(TimeNs t0, TimeNs t1, std::vector<ImuMeasurement> imu,
                               std::vector<ThrustSample> thrust, double drag,
                               const PreintegrationNoise& noise)
    : t0_(t0),
      t1_(t1),
      dt_(to_sec(t1 - t0)),
      imu_(std::move(imu)),
      thrust_(std::move(thrust)),
      drag_(drag),
      noise_(noise) {
  if (!(t1 > t0) || imu_.empty() || imu_.front().stamp > t0 || imu_.back().stamp < t1) {
    std::fprintf(stderr, "Preintegration: IMU samples do not cover the interval\n");
    std::abort();
  }
  integrate(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
}

void Preintegration::integrate(const Eigen::Vector3d& ba_lin, const Eigen::Vector3d& bg_lin) {
  ba_lin_ = ba_lin;
  bg_lin_ = bg_lin;
  alpha_.setZero();
  beta_.setZero();
  alpha_t_.setZero();
  beta_t_.setZero();
  gamma_.setZero();
  a0_.setZero();
  a1_.setZero();
  b0_.setZero();
  b1_.setZero();
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  jb_.setZero();
  jb_.block<3, 3>(kBa, 0).setIdentity();
  jb_.block<3, 3>(kBg, 3).setIdentity();
  cov_.setZero();
  const Eigen::Matrix3d d = Eigen::Vector3d(drag_, drag_, 0.0).asDiagonal();
  const bool thrust_on = !thrust_.empty();

  // Step boundaries: t0, the IMU stamps strictly inside, t1.
  std::vector<TimeNs> knots;
  knots.reserve(imu_.size() + 2);
  knots.push_back(t0_);
  for (const auto& m : imu_)
    if (m.stamp > t0_ && m.stamp < t1_) knots.push_back(m.stamp);
  knots.push_back(t1_);

  Mat24 f;
  Eigen::Matrix<double, 24, 15> g;
  Eigen::Matrix<double, 15, 1> qd;  // noise variances of this step
  for (size_t k = 0; k + 1 < knots.size(); ++k) {
    const TimeNs ta = knots[k], tb = knots[k + 1];
    const double h = to_sec(tb - ta);
    const Eigen::Vector3d a =
        0.5 * (interpolate_accel(imu_, ta) + interpolate_accel(imu_, tb)) - ba_lin_;
    const Eigen::Vector3d w =
        0.5 * (interpolate_gyro(imu_, ta) + interpolate_gyro(imu_, tb)) - bg_lin_;
    const TimeNs tm = ta + (tb - ta) / 2;
    const double thrust = thrust_on ? interpolate_thrust(thrust_, tm) : 0.0;
    const Eigen::Vector3d tz(0.0, 0.0, thrust);
    const Eigen::Vector3d c = a - tz;

    const Eigen::Matrix3d e = so3_exp(w * h), eh = so3_exp(0.5 * w * h);
    const Eigen::Matrix3d jr = so3_right_jacobian(w * h), jrh = so3_right_jacobian(0.5 * w * h);
    const Eigen::Matrix3d rm = r * eh;

    // Error-state transition (all blocks reference the state before the step).
    f.setIdentity();
    g.setZero();
    const Eigen::Matrix3d ehT = eh.transpose();
    auto rot_rows = [&](int row_v, int row_p, const Eigen::Vector3d& acc) {
      // velocity-like row: + Rm acc h, position-like row: + Rm acc h^2 / 2
      const Eigen::Matrix3d ra = rm * skew(acc);
      f.block<3, 3>(row_v, kTheta) = -ra * ehT * h;
      f.block<3, 3>(row_v, kBg) = ra * jrh * (0.5 * h * h);
      g.block<3, 3>(row_v, 3) = ra * jrh * (0.5 * h * h);
      if (row_p >= 0) {
        f.block<3, 3>(row_p, row_v) = Eigen::Matrix3d::Identity() * h;
        f.block<3, 3>(row_p, kTheta) = -ra * ehT * (0.5 * h * h);
        f.block<3, 3>(row_p, kBg) = ra * jrh * (0.25 * h * h * h);
        g.block<3, 3>(row_p, 3) = ra * jrh * (0.25 * h * h * h);
      }
    };
    rot_rows(kBeta, kAlpha, a);
    f.block<3, 3>(kBeta, kBa) = -rm * h;
    f.block<3, 3>(kAlpha, kBa) = -rm * (0.5 * h * h);
    g.block<3, 3>(kBeta, 0) = -rm * h;
    g.block<3, 3>(kAlpha, 0) = -rm * (0.5 * h * h);
    f.block<3, 3>(kTheta, kTheta) = e.transpose();
    f.block<3, 3>(kTheta, kBg) = -jr * h;
    g.block<3, 3>(kTheta, 3) = -jr * h;
    g.block<3, 3>(kBa, 6).setIdentity();
    g.block<3, 3>(kBg, 9).setIdentity();
    if (thrust_on) {
      rot_rows(kBetaT, kAlphaT, tz);
      g.block<3, 3>(kBetaT, 12) = rm * h;
      g.block<3, 3>(kAlphaT, 12) = rm * (0.5 * h * h);
      rot_rows(kGamma, -1, c);
      f.block<3, 3>(kGamma, kBa) = -rm * h;
      g.block<3, 3>(kGamma, 0) = -rm * h;
      g.block<3, 3>(kGamma, 12) = -rm * h;
    }
    qd.segment<3>(0).setConstant(noise_.accel / h);
    qd.segment<3>(3).setConstant(noise_.gyro / h);
    qd.segment<3>(6).setConstant(noise_.accel_walk * h);
    qd.segment<3>(9).setConstant(noise_.gyro_walk * h);
    qd.segment<3>(12) = noise_.thrust / h;

    cov_ = f * cov_ * f.transpose() + g * qd.asDiagonal() * g.transpose();
    jb_ = f * jb_;

    // Means.
    const Eigen::Vector3d ra = rm * a;
    alpha_ += beta_ * h + 0.5 * ra * h * h;
    beta_ += ra * h;
    if (thrust_on) {
      const Eigen::Vector3d rt = rm * tz;
      alpha_t_ += beta_t_ * h + 0.5 * rt * h * h;
      beta_t_ += rt * h;
      gamma_ += rm * c * h;
    }
    if (drag_ > 0) {
      const Eigen::Matrix3d m = rm * d * rm.transpose();
      const double s = (to_sec(tm - t0_)) / dt_;
      a0_ += b0_ * h + 0.5 * m * (1.0 - s) * h * h;
      a1_ += b1_ * h + 0.5 * m * s * h * h;
      b0_ += m * (1.0 - s) * h;
      b1_ += m * s * h;
    }
    r = r * e;
  }
  dq_ = Eigen::Quaterniond(r).normalized();
  // Symmetrise against round-off.
  cov_ = 0.5 * (cov_ + cov_.transpose()).eval();
}

}  // namespace gust::force_estimator
