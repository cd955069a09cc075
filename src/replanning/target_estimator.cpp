#include "aerograsp/replanning/target_estimator.hpp"

#include <cmath>
#include <string>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

using Matrix6d = TargetEstimator::Matrix6d;

void require_positive(double value, const std::string& field) {
    require_finite(value, field);
    if (!(value > 0.0)) throw InvalidParameter(field, "must be > 0");
}

void require_finite_vector(const Eigen::Vector3d& v, const std::string& field) {
    for (int i = 0; i < 3; ++i) require_finite(v[i], field);
}

// State transition of the constant-velocity model over dt: p += v dt.
Matrix6d transition(double dt) {
    Matrix6d F = Matrix6d::Identity();
    F.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
    return F;
}

// Covariance a white acceleration of PSD q adds over dt (the header's Q(dt)).
Matrix6d process_covariance(double q, double dt) {
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    Matrix6d Q;
    Q.topLeftCorner<3, 3>() = (q * dt * dt * dt / 3.0) * I;
    Q.topRightCorner<3, 3>() = (q * dt * dt / 2.0) * I;
    Q.bottomLeftCorner<3, 3>() = (q * dt * dt / 2.0) * I;
    Q.bottomRightCorner<3, 3>() = (q * dt) * I;
    return Q;
}

Matrix6d initial_covariance(const TargetEstimatorOptions& o) {
    const double pp = o.initial_position_std * o.initial_position_std;
    const double vv = o.initial_velocity_std * o.initial_velocity_std;
    Matrix6d P = Matrix6d::Zero();
    P.diagonal() << pp, pp, pp, vv, vv, vv;
    return P;
}

}  // namespace

void TargetEstimatorOptions::validate() const {
    require_positive(process_noise, "estimator.process_noise");
    require_positive(measurement_noise, "estimator.measurement_noise");
    require_positive(initial_position_std, "estimator.initial_position_std");
    require_positive(initial_velocity_std, "estimator.initial_velocity_std");
    if (std::isnan(maneuver_threshold) || !(maneuver_threshold > 3.0))
        throw InvalidParameter("estimator.maneuver_threshold", "must be > 3 (the mean of the statistic) or +inf");
    if (maneuver_window < 1) throw InvalidParameter("estimator.maneuver_window", "must be >= 1");
}

TargetEstimator::TargetEstimator(const TargetEstimatorOptions& options, double time, const Eigen::Vector3d& position,
                                 const Eigen::Vector3d& velocity)
    : options_(options), time_(time) {
    options_.validate();
    require_finite(time, "estimator.time");
    require_finite_vector(position, "estimator.position");
    require_finite_vector(velocity, "estimator.velocity");
    x_ << position, velocity;
    P_ = initial_covariance(options_);
}

void TargetEstimator::predict(double dt) {
    require_finite(dt, "dt");
    if (dt < 0.0) throw InvalidParameter("dt", "must be >= 0 (the filter does not run backwards)");
    if (dt == 0.0) return;
    const Matrix6d F = transition(dt);
    x_ = F * x_;
    P_ = F * P_ * F.transpose() + process_covariance(options_.process_noise, dt);
    P_ = 0.5 * (P_ + P_.transpose());
    time_ += dt;
}

void TargetEstimator::update(const Eigen::Vector3d& z) {
    require_finite_vector(z, "measurement");
    // H = [I 0]: H P H^T is the position block, P H^T the first three columns.
    const double r2 = options_.measurement_noise * options_.measurement_noise;
    const Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + r2 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 6, 3> PHt = P_.leftCols<3>();
    // S >= r^2 I > 0, so the Cholesky factorization always exists.
    const Eigen::Matrix<double, 6, 3> K = S.llt().solve(PHt.transpose()).transpose();
    innovation_ = z - x_.head<3>();
    const double nis = innovation_.dot(S.llt().solve(innovation_));
    x_ += K * innovation_;
    Matrix6d IKH = Matrix6d::Identity();
    IKH.leftCols<3>() -= K;
    P_ = IKH * P_ * IKH.transpose() + r2 * K * K.transpose();
    P_ = 0.5 * (P_ + P_.transpose());
    detect_maneuver(nis);
}

void TargetEstimator::detect_maneuver(double nis) {
    average_nis_ += (nis - average_nis_) / options_.maneuver_window;
    if (!(average_nis_ > options_.maneuver_threshold)) return;
    // The model no longer explains the measurements: restart from the current mean with the
    // initial covariance. Re-opening the velocity alone is not enough: the position has
    // absorbed part of the change before the detection, and a position believed to the
    // millimetre would bias the new velocity by (that error) / (time since), for seconds.
    P_ = initial_covariance(options_);
    average_nis_ = 3.0;  // one maneuver is reported once
    ++maneuvers_;
}

TargetEstimate TargetEstimator::estimate() const {
    TargetEstimate e;
    e.time = time_;
    e.position = position();
    e.velocity = velocity();
    e.covariance = P_;
    return e;
}

TargetEstimate TargetEstimator::estimate_at(double t) const {
    require_finite(t, "t");
    if (t < time_) throw InvalidParameter("t", "must be >= the estimate's time");
    TargetEstimator copy = *this;
    copy.predict(t - time_);
    return copy.estimate();
}

}  // namespace aerograsp
