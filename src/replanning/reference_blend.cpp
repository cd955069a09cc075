#include "aerograsp/replanning/reference_blend.hpp"

#include <algorithm>
#include <array>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

// w(s) = 1 - (1 - s)^5 and its time derivatives up to the fourth, for s = (t - t0) / T.
std::array<double, 5> weight(double t, double t0, double T) {
    if (t <= t0) return {0.0, 0.0, 0.0, 0.0, 0.0};
    if (T <= 0.0 || t >= t0 + T) return {1.0, 0.0, 0.0, 0.0, 0.0};
    const double q = 1.0 - (t - t0) / T;  // 1 - s
    const double q2 = q * q;
    return {1.0 - q2 * q2 * q, 5.0 * q2 * q2 / T, -20.0 * q2 * q / (T * T), 60.0 * q2 / (T * T * T),
            -120.0 * q / (T * T * T * T)};
}

FlatState of_plan(const GraspPlan& p, double t) { return p.flat_state(std::clamp(t, p.start_time(), p.end_time())); }

// a + w D with D = b - a, derivative by derivative (Leibniz rule).
FlatState blend(const FlatState& a, const FlatState& b, const std::array<double, 5>& w) {
    const std::array<Eigen::Vector3d, 5> d = {b.position - a.position, b.velocity - a.velocity,
                                              b.acceleration - a.acceleration, b.jerk - a.jerk, b.snap - a.snap};
    auto derivative = [&](int n) {  // sum_j C(n, j) w^(j) D^(n - j)
        static constexpr int kBinomial[5][5] = {{1}, {1, 1}, {1, 2, 1}, {1, 3, 3, 1}, {1, 4, 6, 4, 1}};
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int j = 0; j <= n; ++j)
            sum += kBinomial[n][j] * w[static_cast<std::size_t>(j)] * d[static_cast<std::size_t>(n - j)];
        return sum;
    };
    FlatState r = a;
    r.position += derivative(0);
    r.velocity += derivative(1);
    r.acceleration += derivative(2);
    r.jerk += derivative(3);
    r.snap += derivative(4);
    const double y0 = b.yaw - a.yaw, y1 = b.yaw_rate - a.yaw_rate, y2 = b.yaw_acc - a.yaw_acc;
    r.yaw += w[0] * y0;
    r.yaw_rate += w[0] * y1 + w[1] * y0;
    r.yaw_acc += w[0] * y2 + 2.0 * w[1] * y1 + w[2] * y0;
    return r;
}

}  // namespace

ReferenceBlend::ReferenceBlend(const GraspPlan& first, double blend_time) : blend_time_(blend_time) {
    require_finite(blend_time, "replanner.blend_time");
    if (blend_time < 0.0) throw InvalidParameter("replanner.blend_time", "must be >= 0");
    entries_.push_back({first, first.start_time()});
}

void ReferenceBlend::adopt(const GraspPlan& plan, double t) {
    require_finite(t, "t");
    if (t < entries_.back().start) throw InvalidParameter("t", "must not precede the last adoption");
    entries_.push_back({plan, t});
}

FlatState ReferenceBlend::at(double t) const {
    FlatState r = of_plan(entries_.front().plan, t);
    for (std::size_t k = 1; k < entries_.size(); ++k) {
        const Entry& e = entries_[k];
        if (t <= e.start) break;  // later plans start later still
        r = blend(r, of_plan(e.plan, t), weight(t, e.start, blend_time_));
    }
    return r;
}

void ReferenceBlend::forget_before(double t) {
    // The last plan whose blend had finished by t is flown alone from then on.
    std::size_t keep = 0;
    for (std::size_t k = 0; k < entries_.size(); ++k)
        if (entries_[k].start + (k == 0 ? 0.0 : blend_time_) <= t) keep = k;
    entries_.erase(entries_.begin(), entries_.begin() + static_cast<std::ptrdiff_t>(keep));
}

}  // namespace aerograsp
