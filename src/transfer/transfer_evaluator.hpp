// Internal to Algorithm 2 (not installed): the transfer trajectories of one pair of boundary
// states and one shape, for any duration T, refilled in place as the searches change T.
//
// In the normalized time s = t / T, d^k/dt^k = T^-k d^k/ds^k, so the boundary systems read
// M P = diag(1, T, T^2, T^3) b with a matrix M that does not depend on T: it is factorized
// once per control point count (SplineFamily), and the trajectory of any T costs a few
// small products (ScaledCurve).
#pragma once

#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "aerograsp/transfer/bspline.hpp"
#include "aerograsp/model/flatness.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"
#include "aerograsp/transfer/transfer.hpp"

namespace aerograsp::detail {

// Constant matrices of one clamped spline family in normalized time s in [0, 1]: degree p,
// n control points, `c` derivative orders (0..c-1) imposed at each end.
struct SplineFamily {
    int degree, n, c;
    Eigen::MatrixXd start_inverse;   // c x c: first c points = start_inverse * start jet (in s)
    Eigen::MatrixXd end_inverse;     // c x c: last c points = end_inverse * end jet (in s)
    Eigen::MatrixXd free_reference;  // (n - 2c) x 2c: free points from both jets
    Eigen::VectorXd breaks;          // distinct knots in s
    // The monomial coefficients in s of every span, laid out as the columns of a
    // PiecewisePolynomial, straight from the jets and the free points' offsets: the
    // composition of the boundary solve and the spans' basis-to-monomial matrices, from
    // which ScaledCurve forms each coefficient as a polynomial in T.
    Eigen::MatrixXd coefficients_from_jets;     // 2c x spans (p+1)
    Eigen::MatrixXd coefficients_from_offsets;  // (n - 2c) x spans (p+1)

    /// `interior_breaks`: the interior knots as fractions of T (BSplineBasis; empty: uniform).
    SplineFamily(int degree_, int n_, int c_, const Eigen::VectorXd& interior_breaks = {});
    int num_free() const { return n - 2 * c; }
    int num_spans() const { return n - degree; }
};

/// Boundary jets in t: rows r, r', r'', r''' (4 x 3) and psi, psi' (2 x 1); with `orders`
/// 5 (position) or 3 (yaw) the snap or yaw_acc row too (snap-continuous ends).
Eigen::MatrixXd position_jet(const FlatState& s, int orders = 4);
Eigen::MatrixXd yaw_jet(const FlatState& s, int orders = 2);

/// The families of the transfer's position (degree 4, r..r''' at both ends, or degree 5 and
/// r..r'''' with c = 5) and yaw (degree 2, psi and psi' at both ends, or degree 3 and psi'' too
/// with c = 3) with n control points; built once per thread, n, c and degree.
const SplineFamily& position_family(int n, int c = 4, int degree = kTransferPositionDegree);
const SplineFamily& yaw_family(int n, int c = 2, int degree = kTransferYawDegree);

// One curve of a transfer (position or yaw) for any T. The jets in normalized time scale
// as T^k (row k), so each monomial coefficient in s of each span is a polynomial of degree
// c - 1 in T, plus a constant from the free points' offsets. Those polynomials are formed
// once per boundary pair; a new T then costs a Horner step per coefficient and the
// rescaling to t (the tau^k coefficient gets T^-k), instead of products per span.
class ScaledCurve {
public:
    static constexpr int kMaxOrder = 16;  // degree + 1 of the families (the transfer's: 5 and 3)

    // `end_drift` (1 x dim, or empty): the end value moves by end_drift * T, which adds to
    // the T^1 term (c >= 2 here).
    ScaledCurve(const SplineFamily& f, const Eigen::MatrixXd& start_jet, const Eigen::MatrixXd& end_jet,
                const Eigen::MatrixXd& offsets, const Eigen::MatrixXd& end_drift = {})
        : f_(f), start_(start_jet), end_(end_jet), offsets_(offsets), drift_(end_drift) {
        const int dim = static_cast<int>(start_jet.cols()), columns = f.num_spans() * (f.degree + 1);
        if (f.degree + 1 > kMaxOrder) throw std::logic_error("ScaledCurve: degree above kMaxOrder - 1");
        powers_.resize(f.c);
        for (int k = 0; k < f.c; ++k)  // outer products: jet row k meets map rows k and c + k
            powers_[k] = start_.row(k).transpose() * f.coefficients_from_jets.row(k) +
                         end_.row(k).transpose() * f.coefficients_from_jets.row(f.c + k);
        if (drift_.size() > 0) powers_[1] += drift_.transpose() * f.coefficients_from_jets.row(f.c);
        constant_ = Eigen::MatrixXd::Zero(dim, columns);
        set_offsets(offsets);
    }

    const Eigen::MatrixXd& offsets() const { return offsets_; }  // dim x free
    void set_offsets(const Eigen::MatrixXd& offsets) {
        offsets_ = offsets;
        if (offsets_.size() > 0) constant_.noalias() = offsets_ * f_.coefficients_from_offsets;
        else constant_.setZero();
    }

    PiecewisePolynomial polynomial() const {
        return PiecewisePolynomial(f_.breaks, Eigen::MatrixXd::Zero(constant_.rows(), constant_.cols()), f_.degree);
    }

    // Monomial coefficients in t of every span of duration T, into a polynomial made by
    // polynomial() (same sizes: no allocation).
    // One pass over the coefficients (this runs at every duration a search tries): per entry
    // the Horner steps in T, the offsets' share, then the factor T^-k of its power, in the
    // order of separate passes, so the bits are theirs.
    void fill(double T, PiecewisePolynomial& pp) const {
        pp.mutable_breaks() = T * f_.breaks;
        Eigen::MatrixXd& c = pp.mutable_coefficients();
        const int order = f_.degree + 1, rows = static_cast<int>(c.rows());
        double scales[kMaxOrder];
        scales[0] = 1.0;
        for (int k = 1; k < order; ++k) scales[k] = scales[k - 1] / T;
        const double* top = powers_[f_.c - 1].data();
        const double* constant = constant_.data();
        double* out = c.data();
        for (int col = 0; col < static_cast<int>(c.cols()); ++col) {
            const int k = col % order;
            for (int r = 0; r < rows; ++r) {
                const Eigen::Index at = static_cast<Eigen::Index>(col) * rows + r;
                double x = top[at];
                for (int m = f_.c - 2; m >= 0; --m) x = x * T + powers_[m].data()[at];
                x += constant[at];
                out[at] = k == 0 ? x : x * scales[k];
            }
        }
    }

    // Control points (n x dim) of duration T.
    Eigen::MatrixXd control_points(double T) const {
        const int c = f_.c;
        Eigen::MatrixXd jets(2 * c, start_.cols());  // row k = T^k d^k y / dt^k
        double scale = 1.0;
        for (int k = 0; k < c; ++k) {
            jets.row(k) = scale * start_.row(k);
            jets.row(c + k) = scale * end_.row(k);
            scale *= T;
        }
        if (drift_.size() > 0) jets.row(c) += T * drift_;
        Eigen::MatrixXd points(f_.n, jets.cols());
        points.topRows(c).noalias() = f_.start_inverse * jets.topRows(c);
        points.bottomRows(c).noalias() = f_.end_inverse * jets.bottomRows(c);
        if (f_.num_free() > 0) {
            points.middleRows(c, f_.num_free()).noalias() = f_.free_reference * jets;
            if (offsets_.size() > 0) points.middleRows(c, f_.num_free()) += offsets_.transpose();
        }
        return points;
    }

private:
    const SplineFamily& f_;
    Eigen::MatrixXd start_, end_, offsets_;  // jets in t (c x dim) and offsets (dim x free)
    Eigen::MatrixXd drift_;                   // 1 x dim or empty
    std::vector<Eigen::MatrixXd> powers_;     // dim x columns: coefficient of T^k
    Eigen::MatrixXd constant_;                // dim x columns: the offsets' share
};

// The boundary states of a transfer of any duration T: `goal` moved by goal_drift * T
// (zero for Algorithm 2 proper; the target's velocity when the maneuver must meet a moving
// target at a fixed time after the start).
struct TransferEnds {
    FlatState start, goal;
    Eigen::Vector3d goal_drift = Eigen::Vector3d::Zero();  // m/s
    FlatState goal_at(double T) const {
        FlatState g = goal;
        g.position += goal_drift * T;
        return g;
    }
};

// Trajectories of one shape for any T, refilled in place (the search's hot loop).
class TransferEvaluator {
public:
    TransferEvaluator(const TransferEnds& ends, const TransferShape& shape)
        : breaks_(shape.position_breaks),
          family_(breaks_.size() > 0 ? std::make_shared<const SplineFamily>(shape.position_degree(),
                                                                            shape.position_control_points,
                                                                            shape.position_end_conditions(), breaks_)
                                     : nullptr),
          pos_(family_ ? *family_
                       : position_family(shape.position_control_points, shape.position_end_conditions(),
                                         shape.position_degree()),
               position_jet(ends.start, shape.position_end_conditions()),
               position_jet(ends.goal, shape.position_end_conditions()), shape.position_offsets,
               ends.goal_drift.transpose()),
          yaw_(yaw_family(shape.yaw_control_points, shape.yaw_end_conditions(), shape.yaw_degree()),
               yaw_jet(ends.start, shape.yaw_end_conditions()), yaw_jet(ends.goal, shape.yaw_end_conditions()),
               shape.yaw_offsets.transpose()),
          pos_pp_(pos_.polynomial()), yaw_pp_(yaw_.polynomial()), ends_(ends),
          position_degree_(shape.position_degree()), yaw_degree_(shape.yaw_degree()) {}

    const TransferEnds& ends() const { return ends_; }

    void set_duration(double T) {
        pos_.fill(T, pos_pp_);
        yaw_.fill(T, yaw_pp_);
        T_ = T;
    }
    void set_offsets(const double* x) {  // 3 * free position values, then free yaw values
        Eigen::MatrixXd pos = pos_.offsets(), yaw = yaw_.offsets();
        for (int j = 0; j < pos.cols(); ++j)
            for (int d = 0; d < 3; ++d) pos(d, j) = *x++;
        for (int j = 0; j < yaw.cols(); ++j) yaw(0, j) = *x++;
        pos_.set_offsets(pos);
        yaw_.set_offsets(yaw);
    }
    const PiecewisePolynomial& position() const { return pos_pp_; }
    const PiecewisePolynomial& yaw() const { return yaw_pp_; }
    // The splines of the last set_duration: only a returned trajectory needs them.
    std::pair<BSpline, BSpline> splines() const {
        return {BSpline(position_degree_, T_, pos_.control_points(T_).transpose(), breaks_),
                BSpline(yaw_degree_, T_, yaw_.control_points(T_).transpose())};
    }

private:
    Eigen::VectorXd breaks_;  // interior position knots (fractions of T), empty: uniform
    std::shared_ptr<const SplineFamily> family_;  // the position family of non-uniform knots
    ScaledCurve pos_, yaw_;
    PiecewisePolynomial pos_pp_, yaw_pp_;
    TransferEnds ends_;
    int position_degree_, yaw_degree_;
    double T_ = 0.0;
};

}  // namespace aerograsp::detail
