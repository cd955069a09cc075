// The reference flown while plans are replaced in flight: each adopted plan takes over
// from the reference flown so far over a short window, so that the reference stays
// continuous up to the snap (and the yaw up to its second derivative).
//
// A plan adopted at t_k starts from the flown reference's flat state at t_k (position up to
// jerk, yaw and yaw rate; Replanner plans it that way), so the difference D(t) = plan_k(t) -
// ref_{k-1}(t) and its first three derivatives vanish at t_k. The blended reference
//     ref_k(t) = ref_{k-1}(t) + w((t - t_k) / T) D(t),   w(s) = 1 - (1 - s)^5 on [0, 1],
// has the derivatives sum_j C(n, j) w^(j) D^(n-j): at t_k every term but w(0) D^(n) = 0
// vanishes, so ref_k meets ref_{k-1} up to the snap; at t_k + T, w = 1 and w' .. w'''' = 0,
// so ref_k meets plan_k up to the snap and is plan_k from then on. T = 0 switches at once
// (continuous up to jerk only, the behaviour before blending).
#pragma once

#include <vector>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/planning/plan.hpp"

namespace aerograsp {

/// The flown reference of a sequence of adopted plans (see the comment above).
class ReferenceBlend {
public:
    /// Starts with `first` flown alone; `blend_time` (s, >= 0) is the window T above.
    ReferenceBlend(const GraspPlan& first, double blend_time);

    /// `plan` takes over from time t (s, >= the last adoption time) over the window.
    void adopt(const GraspPlan& plan, double t);

    /// The flown reference at t (s): the plans clamped to their [start, end] and blended.
    FlatState at(double t) const;

    /// Drops the plans no longer needed at times >= t (every blend finished before t).
    void forget_before(double t);

    double blend_time() const { return blend_time_; }

private:
    struct Entry {
        GraspPlan plan;
        double start;
    };
    std::vector<Entry> entries_;
    double blend_time_;
};

}  // namespace aerograsp
