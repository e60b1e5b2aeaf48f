#include "gust/force_estimator/sliding_window_estimator.hpp"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "gust/core/math.hpp"
#include "gust/force_estimator/so3.hpp"

namespace gust::force_estimator {

using namespace layout;
using Vec3 = Eigen::Vector3d;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

const Vec3 kG(0.0, 0.0, kGravity);

bool finite_state(const KeyframeState& s) {
  for (double v : s.x)
    if (!std::isfinite(v)) return false;
  return true;
}

// Linearisation of one factor at the current states of keyframes (k-1, k) or k:
// whitened residual and Jacobian on the given tangent columns, robust loss applied as a
// reweighting (sqrt(rho'(s))).
void accumulate(const Factor& f, const double* const* x, const int* cols, Eigen::MatrixXd* h,
                Eigen::VectorXd* b) {
  const int m = f.residual_size(), n = f.num_keyframes();
  Eigen::VectorXd r(m);
  Eigen::Matrix<double, Eigen::Dynamic, kTangent, Eigen::RowMajor> j[2];
  double* jp[2] = {nullptr, nullptr};
  for (int k = 0; k < n; ++k) {
    j[k].resize(m, kTangent);
    jp[k] = cols[k] >= 0 ? j[k].data() : nullptr;
  }
  if (!f.evaluate(x, r.data(), jp)) return;
  double w = 1.0;
  if (const ceres::LossFunction* loss = f.loss()) {
    double rho[3];
    loss->Evaluate(r.squaredNorm(), rho);
    w = std::sqrt(std::max(rho[1], 0.0));
  }
  r *= w;
  for (int a = 0; a < n; ++a) {
    if (cols[a] < 0) continue;
    j[a] *= w;
    b->segment<kTangent>(cols[a]) += j[a].transpose() * r;
    for (int c = 0; c < n; ++c) {
      if (cols[c] < 0) continue;
      h->block<kTangent, kTangent>(cols[a], cols[c]) += j[a].transpose() * j[c];
    }
  }
}

}  // namespace

const char* to_string(EstimateStatus s) {
  switch (s) {
    case EstimateStatus::kInitializing: return "initializing";
    case EstimateStatus::kOk: return "ok";
    case EstimateStatus::kDegraded: return "degraded";
    case EstimateStatus::kInvalid: return "invalid";
  }
  return "unknown";
}

std::string SolveSummary::to_string() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "t=%.3f status=%s usable=%d term=%s iter=%d/%d cost=%.4g->%.4g kf=%d pose=%d "
                "dyn=%d marg=%d reprop=%d reset=%d time_ms[pre=%.3f solve=%.3f marg=%.3f "
                "cov=%.3f total=%.3f]%s%s",
                to_sec(stamp), force_estimator::to_string(status), usable ? 1 : 0,
                termination.c_str(), iterations_used, iterations_requested, initial_cost,
                final_cost, keyframes, has_pose ? 1 : 0, has_dynamics ? 1 : 0,
                marginalized ? 1 : 0, repropagated, reset ? 1 : 0, preintegration_ms, solve_ms,
                marginalization_ms, covariance_ms, total_ms, message.empty() ? "" : " msg=",
                message.c_str());
  return buf;
}

SlidingWindowEstimator::SlidingWindowEstimator(const EstimatorConfig& config)
    : config_(config), manifold_(make_state_manifold()) {
  if (const auto bad = config_.validate())
    throw std::invalid_argument("force estimator config: " + bad->key + ": " + bad->message);
  noise_.accel = config_.accel_noise_sigma * config_.accel_noise_sigma / config_.imu_rate_hz;
  noise_.gyro = config_.gyro_noise_sigma * config_.gyro_noise_sigma / config_.imu_rate_hz;
  noise_.accel_walk = config_.accel_bias_random_walk * config_.accel_bias_random_walk;
  noise_.gyro_walk = config_.gyro_bias_random_walk * config_.gyro_bias_random_walk;
  const double lat = config_.thrust_lateral_noise_sigma, ax = config_.thrust_noise_sigma;
  noise_.thrust = Vec3(lat * lat, lat * lat, ax * ax) / config_.rotor_rate_hz;
}

SlidingWindowEstimator::~SlidingWindowEstimator() = default;

void SlidingWindowEstimator::reset() {
  window_.clear();
  prior_.reset();
  keyframes_since_init_ = 0;
  status_ = EstimateStatus::kInitializing;
}

// ------------------------------------------------------------------ inputs

void SlidingWindowEstimator::add_imu(const ImuMeasurement& m) {
  if (!m.accel.allFinite() || !m.gyro.allFinite()) {
    ++drops_.imu_nonfinite;
    return;
  }
  if (last_imu_ && m.stamp <= *last_imu_) {
    ++(m.stamp == *last_imu_ ? drops_.imu_duplicate : drops_.imu_out_of_order);
    return;
  }
  last_imu_ = m.stamp;
  imu_.push_back(m);
  if (!initialized()) {
    while (imu_.size() > 2 && to_sec(m.stamp - imu_.front().stamp) > config_.buffer_s) imu_.pop_front();
    return;
  }
  // Odometry: one midpoint step from odom_.stamp to m.stamp.
  if (m.stamp <= odom_.stamp) return;
  const double h = to_sec(m.stamp - odom_.stamp);
  const Vec3 w = 0.5 * (odom_imu_.gyro + m.gyro) - odom_bg_;
  const Vec3 a = 0.5 * (odom_imu_.accel + m.accel) - odom_ba_;
  const Eigen::Quaterniond qm = odom_.orientation * quat_exp(0.5 * w * h);
  const Vec3 acc = qm * a - kG;
  odom_.position += odom_.velocity * h + 0.5 * acc * h * h;
  odom_.velocity += acc * h;
  odom_.orientation = (odom_.orientation * quat_exp(w * h)).normalized();
  odom_.angular_velocity = m.gyro - odom_bg_;
  odom_.stamp = m.stamp;
  odom_imu_ = m;
}

void SlidingWindowEstimator::add_rotor_speeds(const RotorSpeedMeasurement& m) {
  if (!m.speeds.allFinite() || (m.speeds.array() < 0).any()) {
    ++drops_.rotor_invalid;
    return;
  }
  if (last_rotor_ && m.stamp <= *last_rotor_) {
    ++(m.stamp == *last_rotor_ ? drops_.rotor_duplicate : drops_.rotor_out_of_order);
    return;
  }
  push_thrust(m.stamp, config_.thrust_coefficient * m.speeds.squaredNorm() / config_.mass_kg);
}

void SlidingWindowEstimator::add_commanded_thrust(TimeNs stamp, double thrust_mps2) {
  if (!std::isfinite(thrust_mps2) || thrust_mps2 < 0) {
    ++drops_.rotor_invalid;
    return;
  }
  if (last_rotor_ && stamp <= *last_rotor_) {
    ++(stamp == *last_rotor_ ? drops_.rotor_duplicate : drops_.rotor_out_of_order);
    return;
  }
  push_thrust(stamp, thrust_mps2);
}

void SlidingWindowEstimator::push_thrust(TimeNs stamp, double thrust_mps2) {
  last_rotor_ = stamp;
  thrust_.push_back({stamp, thrust_mps2});
  if (!initialized())
    while (thrust_.size() > 2 && to_sec(stamp - thrust_.front().stamp) > config_.buffer_s) thrust_.pop_front();
}

void SlidingWindowEstimator::add_pose(const PoseMeasurement& m) {
  const double qn = m.orientation.coeffs().norm();
  if (!m.position.allFinite() || !m.orientation.coeffs().allFinite() || !(qn > 0.5 && qn < 2.0)) {
    ++drops_.pose_invalid;
    return;
  }
  if (last_pose_ && m.stamp <= *last_pose_) {
    ++(m.stamp == *last_pose_ ? drops_.pose_duplicate : drops_.pose_out_of_order);
    return;
  }
  last_pose_ = m.stamp;
  PoseMeasurement p = m;
  p.orientation.normalize();
  if (!(std::isfinite(p.position_sigma) && p.position_sigma > 0)) p.position_sigma = config_.pose_position_sigma;
  if (!(std::isfinite(p.attitude_sigma) && p.attitude_sigma > 0)) p.attitude_sigma = config_.pose_attitude_sigma;
  poses_.push_back(p);
  // Bounded: without IMU data poses cannot become keyframes.
  while (poses_.size() > 200) {
    poses_.pop_front();
    ++drops_.pose_late;
  }
}

// ------------------------------------------------------------------ scheduling

bool SlidingWindowEstimator::ready_pose(PoseMeasurement* pose) {
  while (!poses_.empty()) {
    const PoseMeasurement& p = poses_.front();
    if (!initialized()) {
      if (imu_.empty() || imu_.front().stamp > p.stamp) {
        if (!imu_.empty()) {  // older than all IMU data: can never be integrated from
          poses_.pop_front();
          ++drops_.pose_late;
          continue;
        }
        return false;
      }
    } else {
      const TimeNs newest = window_.back().stamp;
      if (p.stamp <= newest) {
        poses_.pop_front();
        ++drops_.pose_late;
        continue;
      }
      if (to_sec(p.stamp - newest) < config_.min_keyframe_interval_s) {
        poses_.pop_front();
        ++drops_.pose_too_close;
        continue;
      }
    }
    if (!last_imu_ || *last_imu_ < p.stamp) return false;
    const bool rotor_ok = last_rotor_ && *last_rotor_ >= p.stamp;
    if (!rotor_ok && to_sec(*last_imu_ - p.stamp) < config_.max_rotor_wait_s) return false;
    *pose = p;
    poses_.pop_front();
    return true;
  }
  return false;
}

bool SlidingWindowEstimator::pose_less_due(TimeNs* t) {
  if (!initialized() || !last_imu_) return false;
  const TimeNs newest = window_.back().stamp;
  if (to_sec(*last_imu_ - newest) <= config_.pose_timeout_s) return false;
  const TimeNs next = newest + from_sec(config_.keyframe_period_s);
  // A pose that is waiting for data and not later than `next` keeps the window waiting.
  if (!poses_.empty() && poses_.front().stamp <= next) return false;
  *t = next;
  return true;
}

int SlidingWindowEstimator::process(std::vector<ForceEstimate>* estimates,
                                    std::vector<SolveSummary>* summaries) {
  int n = 0;
  for (;;) {
    PoseMeasurement pose;
    TimeNs t = 0;
    std::optional<PoseMeasurement> kf_pose;
    if (ready_pose(&pose)) {
      t = pose.stamp;
      kf_pose = pose;
    } else if (!pose_less_due(&t)) {
      break;
    }
    ForceEstimate est;
    SolveSummary sum;
    add_keyframe(t, kf_pose, &est, &sum);
    if (estimates) estimates->push_back(est);
    if (summaries) summaries->push_back(sum);
    ++n;
  }
  return n;
}

// ------------------------------------------------------------------ keyframes

bool SlidingWindowEstimator::build_interval(TimeNs t0, TimeNs t1, std::vector<ImuMeasurement>* imu,
                                            std::vector<ThrustSample>* thrust) const {
  imu->clear();
  thrust->clear();
  // IMU: from the last sample <= t0 to the first sample >= t1.
  auto first = std::upper_bound(imu_.begin(), imu_.end(), t0,
                                [](TimeNs t, const ImuMeasurement& m) { return t < m.stamp; });
  if (first == imu_.begin()) return false;
  --first;
  for (auto it = first; it != imu_.end(); ++it) {
    if (!imu->empty() && to_sec(it->stamp - imu->back().stamp) > config_.max_imu_gap_s) return false;
    imu->push_back(*it);
    if (it->stamp >= t1) break;
  }
  if (imu->back().stamp < t1) return false;
  // Thrust: samples within max_rotor_gap_s of the interval, no larger gap inside.
  const TimeNs gap = from_sec(config_.max_rotor_gap_s);
  for (const auto& s : thrust_)
    if (s.stamp >= t0 - gap && s.stamp <= t1 + gap) thrust->push_back(s);
  bool covered = !thrust->empty() && thrust->front().stamp <= t0 + gap / 2 &&
                 thrust->back().stamp >= t1 - gap / 2;
  for (size_t k = 1; covered && k < thrust->size(); ++k)
    covered = (*thrust)[k].stamp - (*thrust)[k - 1].stamp <= gap;
  if (!covered) thrust->clear();
  return true;
}

void SlidingWindowEstimator::add_keyframe(TimeNs t, const std::optional<PoseMeasurement>& pose,
                                          ForceEstimate* est, SolveSummary* sum) {
  const auto t_start = Clock::now();
  sum->stamp = t;
  sum->has_pose = pose.has_value();
  sum->iterations_requested = config_.max_iterations;

  Keyframe kf;
  kf.stamp = t;
  if (pose) kf.pose = std::make_unique<PoseFactor>(pose->position, pose->orientation,
                                                   pose->position_sigma, pose->attitude_sigma);
  if (window_.empty()) {
    // Initialisation from the first pose: zero velocity, biases and force, loose prior.
    kf.state.p() = pose->position;
    kf.state.q() = pose->orientation;
    kf.state.v().setZero();
    kf.state.ba().setZero();
    kf.state.bg().setZero();
    kf.state.f().setZero();
    Eigen::Matrix<double, 18, 1> sigma;
    sigma << Vec3::Constant(config_.init_position_sigma), Vec3::Constant(config_.init_attitude_sigma),
        Vec3::Constant(config_.init_velocity_sigma), Vec3::Constant(config_.init_accel_bias_sigma),
        Vec3::Constant(config_.init_gyro_bias_sigma), Vec3::Constant(config_.init_force_sigma);
    prior_ = PriorFactor::diagonal(kf.state, sigma);
  } else {
    const auto t_pre = Clock::now();
    const Keyframe& prev = window_.back();
    std::vector<ImuMeasurement> imu;
    std::vector<ThrustSample> thrust;
    if (!build_interval(prev.stamp, t, &imu, &thrust)) {
      // An IMU gap: the interval cannot be integrated. Start over at this keyframe if
      // it has a pose (else at the next pose).
      reset();
      ++resets_;
      sum->reset = true;
      sum->message = "IMU gap: window reset";
      if (!pose) {
        sum->status = EstimateStatus::kInvalid;
        est->stamp = t;
        est->status = EstimateStatus::kInvalid;
        sum->total_ms = ms_since(t_start);
        return;
      }
      add_keyframe(t, pose, est, sum);
      sum->reset = true;
      return;
    }
    sum->has_dynamics = !thrust.empty();
    kf.pre = std::make_unique<Preintegration>(prev.stamp, t, std::move(imu), std::move(thrust),
                                              config_.drag_coefficient, noise_);
    kf.pre->integrate(prev.state.ba(), prev.state.bg());
    kf.imu = std::make_unique<ImuFactor>(kf.pre.get());
    if (kf.pre->has_thrust()) kf.dyn = std::make_unique<DynamicsFactor>(kf.pre.get());
    kf.walk = std::make_unique<ForceWalkFactor>(kf.pre->dt(), config_.force_random_walk,
                                                config_.force_huber);
    // Initial guess: IMU propagation of the previous keyframe.
    const Eigen::Quaterniond qi = prev.state.q();
    const double dt = kf.pre->dt();
    kf.state = prev.state;
    kf.state.p() = prev.state.p() + prev.state.v() * dt - 0.5 * kG * dt * dt + qi * kf.pre->alpha();
    kf.state.v() = prev.state.v() - kG * dt + qi * kf.pre->beta();
    kf.state.q() = (qi * kf.pre->delta_q()).normalized();
    sum->preintegration_ms = ms_since(t_pre);
  }
  window_.push_back(std::move(kf));
  ++keyframes_since_init_;
  sum->keyframes = window_size();

  solve(sum);
  if (sum->usable) repropagate(sum);

  // Status of the newest keyframe.
  EstimateStatus status;
  if (!sum->usable) status = EstimateStatus::kInvalid;
  else if (keyframes_since_init_ < config_.valid_min_keyframes) status = EstimateStatus::kInitializing;
  else status = pose ? EstimateStatus::kOk : EstimateStatus::kDegraded;

  const auto t_cov = Clock::now();
  Eigen::Matrix<double, 18, 18> cov;
  const bool cov_ok = newest_covariance(&cov);
  sum->covariance_ms = ms_since(t_cov);

  const Keyframe& nk = window_.back();
  est->stamp = t;
  est->force = nk.state.f();
  est->accel_bias = nk.state.ba();
  est->gyro_bias = nk.state.bg();
  est->position = nk.state.p();
  est->velocity = nk.state.v();
  est->orientation = nk.state.q().normalized();
  est->has_pose = pose.has_value();
  est->window_size = window_size();
  if (cov_ok) {
    const Eigen::Matrix<double, 18, 1> d = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
    est->force_sigma = d.segment<3>(kDf);
    est->accel_bias_sigma = d.segment<3>(kDba);
    est->position_sigma = d.segment<3>(kDp);
    est->velocity_sigma = d.segment<3>(kDv);
    kf_pos_var_ = cov.diagonal().segment<3>(kDp);
    kf_vel_var_ = cov.diagonal().segment<3>(kDv);
  } else {
    est->force_sigma.setConstant(std::numeric_limits<double>::infinity());
    if (status != EstimateStatus::kInitializing) status = EstimateStatus::kInvalid;
  }
  est->status = status;
  est->valid = (status == EstimateStatus::kOk || status == EstimateStatus::kDegraded) &&
               est->force.allFinite() &&
               est->force_sigma.maxCoeff() <= config_.valid_max_force_sigma;
  status_ = status;
  sum->status = status;

  rebase_odometry();

  if (window_size() >= config_.window_size) {
    const auto t_marg = Clock::now();
    marginalize_oldest();
    sum->marginalized = true;
    sum->marginalization_ms = ms_since(t_marg);
  }
  prune_buffers();

  if (!finite_state(window_.back().state)) {
    reset();
    ++resets_;
    sum->reset = true;
    sum->message = "non-finite state: window reset";
  }
  sum->total_ms = ms_since(t_start);
  est->solve_ms = sum->total_ms;
}

std::vector<const Factor*> SlidingWindowEstimator::factors_between(size_t k) const {
  std::vector<const Factor*> f;
  const Keyframe& kf = window_[k];
  if (kf.imu) f.push_back(kf.imu.get());
  if (kf.dyn) f.push_back(kf.dyn.get());
  if (kf.walk) f.push_back(kf.walk.get());
  return f;
}

void SlidingWindowEstimator::solve(SolveSummary* sum) {
  const auto t0 = Clock::now();
  std::vector<KeyframeState> backup;
  backup.reserve(window_.size());
  for (const auto& kf : window_) backup.push_back(kf.state);

  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);
  std::vector<std::unique_ptr<FactorCostFunction>> costs;
  auto add = [&](const Factor* f, double* a, double* b) {
    costs.push_back(std::make_unique<FactorCostFunction>(f));
    if (b) problem.AddResidualBlock(costs.back().get(), f->loss(), a, b);
    else problem.AddResidualBlock(costs.back().get(), f->loss(), a);
  };
  for (auto& kf : window_) problem.AddParameterBlock(kf.state.x.data(), kAmbient, manifold_.get());
  add(prior_.get(), window_.front().state.x.data(), nullptr);
  for (size_t k = 0; k < window_.size(); ++k) {
    Keyframe& kf = window_[k];
    if (kf.pose) add(kf.pose.get(), kf.state.x.data(), nullptr);
    if (k == 0) continue;
    for (const Factor* f : factors_between(k)) add(f, window_[k - 1].state.x.data(), kf.state.x.data());
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.trust_region_strategy_type =
      config_.trust_region == "dogleg" ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  so.max_num_iterations = config_.max_iterations;
  so.max_solver_time_in_seconds = config_.max_solve_time_s;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);

  sum->termination = ceres::TerminationTypeToString(cs.termination_type);
  sum->message = cs.message;
  sum->iterations_used = static_cast<int>(cs.iterations.size()) - 1;
  sum->initial_cost = cs.initial_cost;
  sum->final_cost = cs.final_cost;
  sum->hit_time_cap = cs.message.find("time") != std::string::npos &&
                      cs.termination_type == ceres::NO_CONVERGENCE;
  bool ok = cs.IsSolutionUsable();
  for (const auto& kf : window_) ok = ok && finite_state(kf.state);
  sum->usable = ok;
  if (!ok)
    for (size_t k = 0; k < window_.size(); ++k) window_[k].state = backup[k];
  for (auto& kf : window_) kf.state.q().normalize();
  sum->solve_ms = ms_since(t0);
}

void SlidingWindowEstimator::repropagate(SolveSummary* sum) {
  for (size_t k = 1; k < window_.size(); ++k) {
    Keyframe& kf = window_[k];
    const KeyframeState& s = window_[k - 1].state;
    if ((s.ba() - kf.pre->ba_lin()).norm() > config_.repropagate_accel_bias ||
        (s.bg() - kf.pre->bg_lin()).norm() > config_.repropagate_gyro_bias) {
      kf.pre->integrate(s.ba(), s.bg());
      kf.imu->update_weight();
      if (kf.dyn) kf.dyn->update_weight();
      ++sum->repropagated;
    }
  }
}

void SlidingWindowEstimator::marginalize_oldest() {
  // H, b over [keyframe 0 | keyframe 1] from every factor touching keyframe 0.
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(2 * kTangent, 2 * kTangent);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * kTangent);
  const double* x0 = window_[0].state.x.data();
  const double* x01[2] = {x0, window_[1].state.x.data()};
  const int c0[1] = {0};
  const int c01[2] = {0, kTangent};
  accumulate(*prior_, &x0, c0, &h, &b);
  if (window_[0].pose) accumulate(*window_[0].pose, &x0, c0, &h, &b);
  for (const Factor* f : factors_between(1)) accumulate(*f, x01, c01, &h, &b);

  // Schur complement onto keyframe 1.
  const Eigen::MatrixXd hmm = 0.5 * (h.topLeftCorner<kTangent, kTangent>() +
                                     h.topLeftCorner<kTangent, kTangent>().transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(hmm);
  const double eps = 1e-10 * std::max(es.eigenvalues().maxCoeff(), 1e-300);
  const Eigen::VectorXd inv = (es.eigenvalues().array() > eps)
                                  .select(es.eigenvalues().array().inverse(), 0.0);
  const Eigen::MatrixXd hmm_inv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  const Eigen::MatrixXd hrm = h.bottomLeftCorner<kTangent, kTangent>();
  Eigen::MatrixXd hp = h.bottomRightCorner<kTangent, kTangent>() - hrm * hmm_inv * hrm.transpose();
  const Eigen::VectorXd bp = b.tail<kTangent>() - hrm * hmm_inv * b.head<kTangent>();
  hp = 0.5 * (hp + hp.transpose()).eval();

  // Hp = V S V^T -> J = S^1/2 V^T, r0 = S^-1/2 V^T bp (so that J^T r0 = bp).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ep(hp);
  const double eps_p = 1e-10 * std::max(ep.eigenvalues().maxCoeff(), 1e-300);
  int rank = 0;
  for (int i = 0; i < kTangent; ++i) rank += ep.eigenvalues()[i] > eps_p;
  Eigen::MatrixXd j(rank, kTangent);
  Eigen::VectorXd r0(rank);
  int row = 0;
  for (int i = 0; i < kTangent; ++i) {
    const double s = ep.eigenvalues()[i];
    if (!(s > eps_p)) continue;
    j.row(row) = std::sqrt(s) * ep.eigenvectors().col(i).transpose();
    r0[row] = ep.eigenvectors().col(i).dot(bp) / std::sqrt(s);
    ++row;
  }
  prior_ = std::make_unique<PriorFactor>(window_[1].state, j, r0);
  window_.pop_front();
  Keyframe& front = window_.front();
  front.imu.reset();
  front.dyn.reset();
  front.walk.reset();
  front.pre.reset();
}

bool SlidingWindowEstimator::newest_covariance(Eigen::Matrix<double, 18, 18>* cov) const {
  // The window's information matrix is block tridiagonal (a chain): eliminate the
  // keyframes oldest first (Schur complement per pair); the last block left is the
  // marginal information of the newest keyframe.
  using Mat18 = Eigen::Matrix<double, kTangent, kTangent>;
  const int n = window_size();
  Eigen::MatrixXd h1 = Eigen::MatrixXd::Zero(kTangent, kTangent);
  Eigen::VectorXd b1 = Eigen::VectorXd::Zero(kTangent);
  const int c0[1] = {0};
  {
    const double* x0 = window_[0].state.x.data();
    accumulate(*prior_, &x0, c0, &h1, &b1);
    if (window_[0].pose) accumulate(*window_[0].pose, &x0, c0, &h1, &b1);
  }
  Mat18 cur = h1;
  Eigen::MatrixXd h2(2 * kTangent, 2 * kTangent);
  Eigen::VectorXd b2(2 * kTangent);
  const int c01[2] = {0, kTangent};
  const int c1[1] = {kTangent};
  for (int k = 1; k < n; ++k) {
    h2.setZero();
    b2.setZero();
    h2.topLeftCorner<kTangent, kTangent>() = cur;
    const double* x2[2] = {window_[k - 1].state.x.data(), window_[k].state.x.data()};
    for (const Factor* f : factors_between(k)) accumulate(*f, x2, c01, &h2, &b2);
    if (window_[k].pose) accumulate(*window_[k].pose, &x2[1], c1, &h2, &b2);
    const Mat18 a = h2.topLeftCorner<kTangent, kTangent>();
    Eigen::LLT<Mat18> llt(a);
    if (llt.info() != Eigen::Success) return false;
    const Mat18 c = h2.bottomLeftCorner<kTangent, kTangent>();
    cur = h2.bottomRightCorner<kTangent, kTangent>() - c * llt.solve(c.transpose());
    cur = 0.5 * (cur + cur.transpose()).eval();
  }
  Eigen::LLT<Mat18> llt(cur);
  if (llt.info() != Eigen::Success) return false;
  *cov = llt.solve(Mat18::Identity());
  return cov->allFinite();
}

// ------------------------------------------------------------------ odometry

void SlidingWindowEstimator::rebase_odometry() {
  const Keyframe& kf = window_.back();
  odom_.stamp = kf.stamp;
  odom_.position = kf.state.p();
  odom_.velocity = kf.state.v();
  odom_.orientation = kf.state.q().normalized();
  odom_ba_ = kf.state.ba();
  odom_bg_ = kf.state.bg();
  odom_base_stamp_ = kf.stamp;
  std::vector<ImuMeasurement> v(imu_.begin(), imu_.end());
  odom_imu_.stamp = kf.stamp;
  odom_imu_.accel = v.empty() ? Vec3::Zero() : interpolate_accel(v, kf.stamp);
  odom_imu_.gyro = v.empty() ? Vec3::Zero() : interpolate_gyro(v, kf.stamp);
  odom_.angular_velocity = odom_imu_.gyro - odom_bg_;
  // Re-propagate through the samples already received after the keyframe.
  for (const auto& m : v) {
    if (m.stamp <= odom_.stamp) continue;
    const double h = to_sec(m.stamp - odom_.stamp);
    const Vec3 w = 0.5 * (odom_imu_.gyro + m.gyro) - odom_bg_;
    const Vec3 a = 0.5 * (odom_imu_.accel + m.accel) - odom_ba_;
    const Eigen::Quaterniond qm = odom_.orientation * quat_exp(0.5 * w * h);
    const Vec3 acc = qm * a - kG;
    odom_.position += odom_.velocity * h + 0.5 * acc * h * h;
    odom_.velocity += acc * h;
    odom_.orientation = (odom_.orientation * quat_exp(w * h)).normalized();
    odom_.angular_velocity = m.gyro - odom_bg_;
    odom_.stamp = m.stamp;
    odom_imu_ = m;
  }
}

bool SlidingWindowEstimator::odometry(OdometryEstimate* out) const {
  if (!initialized()) return false;
  *out = odom_;
  // Growth since the keyframe from the accelerometer noise alone (random walk in v).
  const double tau = to_sec(odom_.stamp - odom_base_stamp_);
  const double qa = noise_.accel;
  const Vec3 vv = kf_vel_var_.array() + qa * tau;
  const Vec3 pv = kf_pos_var_.array() + kf_vel_var_.array() * tau * tau + qa * tau * tau * tau / 3.0;
  out->velocity_sigma = vv.cwiseSqrt();
  out->position_sigma = pv.cwiseSqrt();
  out->status = status_;
  return true;
}

void SlidingWindowEstimator::prune_buffers() {
  if (!initialized()) return;
  const TimeNs newest = window_.back().stamp;
  // Keep the last IMU sample <= newest (the next interval starts there).
  while (imu_.size() > 1 && imu_[1].stamp <= newest) imu_.pop_front();
  const TimeNs keep = newest - from_sec(config_.max_rotor_gap_s);
  while (thrust_.size() > 1 && thrust_[1].stamp <= keep) thrust_.pop_front();
}

}  // namespace gust::force_estimator
