// Clamped B-splines with uniform interior knots on [0, T] (Sec. IV-B).
//
// The transfer trajectories of Algorithm 2 are B-splines: position of degree 4, yaw of
// degree 2. "Clamped" means the first and last knots are repeated degree + 1 times, so
// the curve starts at the first control point and ends at the last one, and its k-th
// derivative at either end depends only on the k + 1 control points nearest that end.
// That locality is what makes the boundary-condition systems of the transfer square and
// block-triangular (transfer.cpp).
#pragma once

#include <Eigen/Dense>

#include "aerograsp/transfer/piecewise_polynomial.hpp"

namespace aerograsp {

/// Basis functions B_j^p(t), j = 0..n-1, of a clamped B-spline on [0, duration]: knots 0
/// (p+1 times), the interior ones (uniform by default: T/(n-p), 2T/(n-p), ...), T (p+1 times).
class BSplineBasis {
public:
    /// Throws InvalidParameter unless degree >= 0, num_control_points >= degree + 1 and
    /// duration > 0 is finite.
    BSplineBasis(int degree, int num_control_points, double duration);
    /// Clamped with the given interior knots, as fractions of the duration: n - p - 1
    /// strictly increasing values in (0, 1) (empty for n = p + 1); an empty vector for
    /// n > p + 1 means uniform. Throws InvalidParameter "breaks" otherwise (and as above).
    BSplineBasis(int degree, int num_control_points, double duration, const Eigen::VectorXd& interior_breaks);

    int degree() const { return degree_; }
    int num_control_points() const { return num_control_points_; }
    int num_spans() const { return num_control_points_ - degree_; }
    double duration() const { return duration_; }  ///< s
    const Eigen::VectorXd& knots() const { return knots_; }  ///< n + p + 1 knots, s

    /// Index s of the knot span [knots(s), knots(s+1)) holding t, in [p, n-1]; t = T
    /// belongs to the last span (the curve is continuous there from the left).
    int span(double t) const;

    /// Derivatives 0..max_order of the p + 1 basis functions that are non-zero on span s
    /// (B_{s-p} ... B_s), at t: a (max_order + 1) x (p + 1) matrix (Piegl & Tiller, A2.3).
    /// Derivatives above the degree are zero.
    Eigen::MatrixXd nonzero_basis_derivatives(int span_index, double t, int max_order) const;

    /// Row vector of all n basis functions' `order`-th derivatives at t (zeros outside the
    /// span): the row of a collocation / boundary-condition matrix.
    Eigen::RowVectorXd basis_row(double t, int order) const;

    /// Matrix mapping the p + 1 control points of span s (as rows) to the ascending-power
    /// monomial coefficients of the curve in the local time tau = t - knots(s):
    /// coefficients (p+1 x dim) = span_monomial_matrix(s) * control_points_of_span.
    Eigen::MatrixXd span_monomial_matrix(int span_index) const;

private:
    int degree_;
    int num_control_points_;
    double duration_;
    Eigen::VectorXd knots_;
    bool uniform_ = true;
};

/// A vector-valued clamped B-spline: c(t) = sum_j P_j B_j^p(t), t in [0, T].
class BSpline {
public:
    /// `control_points`: dim x n, one column per control point (units of the curve).
    /// Throws InvalidParameter on a non-finite point or an invalid basis (see BSplineBasis).
    BSpline(int degree, double duration, Eigen::MatrixXd control_points);
    /// With interior knots at the given fractions of the duration (BSplineBasis).
    BSpline(int degree, double duration, Eigen::MatrixXd control_points, const Eigen::VectorXd& interior_breaks);

    int degree() const { return basis_.degree(); }
    int dimension() const { return static_cast<int>(control_points_.rows()); }
    int num_control_points() const { return basis_.num_control_points(); }
    double duration() const { return basis_.duration(); }  ///< s
    const BSplineBasis& basis() const { return basis_; }
    const Eigen::MatrixXd& control_points() const { return control_points_; }
    const Eigen::VectorXd& knots() const { return basis_.knots(); }

    /// The `order`-th time derivative (0 <= order) at t in [0, T] (units / s^order).
    /// Throws InvalidParameter "t" outside [0, T] (1e-9 s tolerance).
    Eigen::VectorXd evaluate(double t, int order = 0) const;

    /// Derivatives 0..max_order at t as the columns of a dim x (max_order + 1) matrix.
    Eigen::MatrixXd derivatives(double t, int max_order) const;

    /// The same curve as one polynomial per knot span (breaks = distinct knots).
    PiecewisePolynomial to_piecewise() const;

private:
    BSplineBasis basis_;
    Eigen::MatrixXd control_points_;
};

}  // namespace aerograsp
