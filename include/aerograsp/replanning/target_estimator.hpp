// Estimation of a moving target's position and velocity from noisy position measurements:
// a constant-velocity Kalman filter.
//
// Model (per axis of W, the three axes independent and identical): the state is
// x = [p, v] (m, m/s), the target's acceleration is white noise of power spectral density q
// (m^2/s^3), so over dt the state moves by p += v dt and picks up the process covariance
//   Q(dt) = q [dt^3/3  dt^2/2; dt^2/2  dt]
// (the integral of the white acceleration over dt, twice for p). A measurement is the
// position plus white noise of standard deviation r (m): z = p + n, R = r^2 I.
// predict(dt) propagates mean and covariance; update(z) applies the Kalman gain
// K = P H^T (H P H^T + R)^-1 and the Joseph-form covariance update, which keeps P
// symmetric positive definite under round-off (the plain (I - K H) P does not).
// Larger q follows a velocity change sooner but passes more measurement noise to the
// velocity estimate. For measurements every h seconds the steady state is that of the
// continuous filter with measurement PSD r_c = r^2 h: bandwidth (q / r_c)^(1/4) rad/s and
// velocity standard deviation (sqrt(2) q^(3/4) r_c^(1/4))^(1/2). A grasp needs the velocity
// to about 1 cm/s (the gripper closes over T_g^min = 0.5 s while the target moves), which
// asks for a small q (the default: 3 mm/s at r = 1 cm, 50 Hz), and such a filter follows a
// sudden velocity change only over seconds.
//
// Maneuver detection therefore re-opens the velocity when the measurements contradict the
// model: the normalized innovation squared e = nu^T S^-1 nu (nu = z - p, S = P_pp + R) is
// chi-square with 3 degrees of freedom (mean 3) while the model holds; its running average
// e_bar <- e_bar + (e - e_bar) / n (n = maneuver_window measurements) exceeding
// maneuver_threshold resets the covariance to its initial value (keeping the mean: the
// filter fits position and velocity afresh from the next measurements, as at the start)
// and restarts the average at 3. A velocity change of 0.5 m/s moves the target 5 r off the
// prediction in 0.1 s, so it is detected within a few measurements.
#pragma once

#include <Eigen/Dense>

namespace aerograsp {

/// Options of TargetEstimator (SI units).
struct TargetEstimatorOptions {
    /// q, m^2/s^3: power spectral density of the target's white acceleration, > 0.
    double process_noise = 1e-5;
    /// r, m: standard deviation of each position measurement's noise per axis, > 0.
    double measurement_noise = 0.01;
    /// m: standard deviation of the initial position estimate per axis, > 0.
    double initial_position_std = 0.05;
    /// m/s: standard deviation of the initial velocity estimate per axis, > 0 (also after a
    /// detected maneuver, as initial_position_std).
    double initial_velocity_std = 0.5;
    /// Threshold (dimensionless, > 3) on the running average of the normalized innovation
    /// squared; +inf turns maneuver detection off. With the default window the average has
    /// mean 3 and standard deviation 0.8 while the model holds, so the default is 6 standard
    /// deviations out (false alarms: tests/cpp/test_replanning.cpp counts them).
    double maneuver_threshold = 8.0;
    /// Measurements averaged by the detector, >= 1.
    int maneuver_window = 5;
    /// Throws InvalidParameter ("estimator.<name>") unless every value is finite and > 0
    /// (maneuver_threshold > 3, may be +inf; maneuver_window >= 1).
    void validate() const;
};

/// A target estimate at one instant.
struct TargetEstimate {
    double time = 0.0;                                   ///< s
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, W
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, W
    /// Covariance of [p, v] (m^2, m^2/s, m^2/s^2), 6 x 6, order px py pz vx vy vz.
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
    /// O_T predicted at t (s) at constant velocity.
    Eigen::Vector3d position_at(double t) const { return position + velocity * (t - time); }
};

/// The constant-velocity Kalman filter described above. Every input is checked (typed
/// InvalidParameter naming it), so the estimate is always finite.
class TargetEstimator {
public:
    using Matrix6d = Eigen::Matrix<double, 6, 6>;
    using Vector6d = Eigen::Matrix<double, 6, 1>;

    /// Starts at `time` (s) with the estimate (position m, velocity m/s) and the diagonal
    /// covariance of options' initial standard deviations.
    TargetEstimator(const TargetEstimatorOptions& options, double time, const Eigen::Vector3d& position,
                    const Eigen::Vector3d& velocity);

    /// Propagates the estimate by dt (s, finite, >= 0; 0 is a no-op).
    void predict(double dt);
    /// Fuses one position measurement (m, W, finite) taken at time().
    void update(const Eigen::Vector3d& measurement);

    double time() const { return time_; }  ///< s, of the current estimate
    Eigen::Vector3d position() const { return x_.head<3>(); }  ///< m
    Eigen::Vector3d velocity() const { return x_.tail<3>(); }  ///< m/s
    const Matrix6d& covariance() const { return P_; }
    /// Innovation z - p of the last update (m); zero before the first.
    const Eigen::Vector3d& last_innovation() const { return innovation_; }
    /// Running average of the normalized innovation squared (3 before the first update).
    double average_nis() const { return average_nis_; }
    /// How many maneuvers (velocity changes) the detector has reported.
    int maneuvers_detected() const { return maneuvers_; }
    /// The current estimate.
    TargetEstimate estimate() const;
    /// The estimate predicted to t >= time() (s) without changing the filter.
    TargetEstimate estimate_at(double t) const;
    const TargetEstimatorOptions& options() const { return options_; }

private:
    void detect_maneuver(double nis);

    TargetEstimatorOptions options_;
    double time_;
    Vector6d x_;
    Matrix6d P_;
    Eigen::Vector3d innovation_ = Eigen::Vector3d::Zero();
    double average_nis_ = 3.0;
    int maneuvers_ = 0;
};

}  // namespace aerograsp
