// Clamped uniform B-splines (see bspline.hpp).
#include "aerograsp/transfer/bspline.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

constexpr double kTimeTolerance = 1e-9;  // s, admitted round-off outside [0, T]

Eigen::VectorXd clamped_uniform_knots(int degree, int n, double duration) {
    const int spans = n - degree;
    Eigen::VectorXd knots(n + degree + 1);
    for (int i = 0; i < knots.size(); ++i) {
        // Knots 0..p are 0, the last p+1 are T, the interior ones are uniform. Computing
        // i * T / spans (not a running sum) keeps the last interior knot exact.
        const int j = std::clamp(i - degree, 0, spans);
        knots(i) = (j == spans) ? duration : duration * static_cast<double>(j) / spans;
    }
    return knots;
}

double factorial(int k) {
    double f = 1.0;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
}

}  // namespace

BSplineBasis::BSplineBasis(int degree, int num_control_points, double duration)
    : BSplineBasis(degree, num_control_points, duration, Eigen::VectorXd()) {}

BSplineBasis::BSplineBasis(int degree, int num_control_points, double duration, const Eigen::VectorXd& interior_breaks)
    : degree_(degree), num_control_points_(num_control_points), duration_(duration) {
    if (degree < 0) throw InvalidParameter("degree", "must be >= 0");
    if (num_control_points < degree + 1)
        throw InvalidParameter("num_control_points", "need at least degree + 1 = " +
                                                         std::to_string(degree + 1));
    if (!std::isfinite(duration) || !(duration > 0.0))
        throw InvalidParameter("duration", "must be finite and > 0 s");
    knots_ = clamped_uniform_knots(degree, num_control_points, duration);
    if (interior_breaks.size() == 0) return;
    uniform_ = false;
    const int interior = num_control_points - degree - 1;
    if (interior_breaks.size() != interior)
        throw InvalidParameter("breaks", "need n - p - 1 = " + std::to_string(interior) + " interior knots");
    for (int i = 0; i < interior; ++i) {
        const double b = interior_breaks(i), before = i == 0 ? 0.0 : interior_breaks(i - 1);
        if (!std::isfinite(b) || !(b > before) || !(b < 1.0))
            throw InvalidParameter("breaks", "interior knots must increase strictly within (0, 1)");
        knots_(degree + 1 + i) = b * duration;
    }
}

int BSplineBasis::span(double t) const {
    const int spans = num_spans();
    if (!uniform_) {  // the first interior knot above t, right-continuous at the knots
        const double* first = knots_.data() + degree_ + 1;
        const double* found = std::upper_bound(first, first + (spans - 1), t);
        return degree_ + static_cast<int>(found - first);
    }
    // Uniform interior knots: the span follows from a division, no search needed.
    int j = std::clamp(static_cast<int>(std::floor(t / duration_ * spans)), 0, spans - 1);
    // The division can round across a knot; settle on the stored knots (right-continuous).
    if (j + 1 < spans && t >= knots_(degree_ + j + 1)) ++j;
    if (j > 0 && t < knots_(degree_ + j)) --j;
    return degree_ + j;
}

Eigen::MatrixXd BSplineBasis::nonzero_basis_derivatives(int s, double t, int max_order) const {
    // Piegl & Tiller, The NURBS Book, algorithm A2.3. `ndu` holds the basis functions
    // (upper triangle) and the knot differences (lower triangle) of the triangular
    // Cox-de Boor recursion; the derivatives are combinations of lower-degree bases.
    const int p = degree_;
    const Eigen::VectorXd& U = knots_;
    Eigen::MatrixXd ders = Eigen::MatrixXd::Zero(max_order + 1, p + 1);
    Eigen::MatrixXd ndu(p + 1, p + 1);
    Eigen::VectorXd left(p + 1), right(p + 1);
    ndu(0, 0) = 1.0;
    for (int j = 1; j <= p; ++j) {
        left(j) = t - U(s + 1 - j);
        right(j) = U(s + j) - t;
        double saved = 0.0;
        for (int r = 0; r < j; ++r) {
            ndu(j, r) = right(r + 1) + left(j - r);
            const double temp = ndu(r, j - 1) / ndu(j, r);
            ndu(r, j) = saved + right(r + 1) * temp;
            saved = left(j - r) * temp;
        }
        ndu(j, j) = saved;
    }
    for (int j = 0; j <= p; ++j) ders(0, j) = ndu(j, p);

    const int n = std::min(max_order, p);  // higher derivatives of a degree-p piece vanish
    Eigen::MatrixXd a(2, p + 1);
    for (int r = 0; r <= p; ++r) {
        int s1 = 0, s2 = 1;
        a(0, 0) = 1.0;
        for (int k = 1; k <= n; ++k) {
            double d = 0.0;
            const int rk = r - k, pk = p - k;
            if (r >= k) {
                a(s2, 0) = a(s1, 0) / ndu(pk + 1, rk);
                d = a(s2, 0) * ndu(rk, pk);
            }
            const int j1 = (rk >= -1) ? 1 : -rk;
            const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
            for (int j = j1; j <= j2; ++j) {
                a(s2, j) = (a(s1, j) - a(s1, j - 1)) / ndu(pk + 1, rk + j);
                d += a(s2, j) * ndu(rk + j, pk);
            }
            if (r <= pk) {
                a(s2, k) = -a(s1, k - 1) / ndu(pk + 1, r);
                d += a(s2, k) * ndu(r, pk);
            }
            ders(k, r) = d;
            std::swap(s1, s2);
        }
    }
    double factor = p;
    for (int k = 1; k <= n; ++k) {
        ders.row(k) *= factor;
        factor *= (p - k);
    }
    return ders;
}

Eigen::RowVectorXd BSplineBasis::basis_row(double t, int order) const {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(num_control_points_);
    const int s = span(t);
    const Eigen::MatrixXd d = nonzero_basis_derivatives(s, t, order);
    row.segment(s - degree_, degree_ + 1) = d.row(order);
    return row;
}

Eigen::MatrixXd BSplineBasis::span_monomial_matrix(int s) const {
    // On span s the curve is a degree-p polynomial; its Taylor coefficients at the span
    // start are the basis derivatives there divided by k!.
    const Eigen::MatrixXd d = nonzero_basis_derivatives(s, knots_(s), degree_);
    Eigen::MatrixXd m(degree_ + 1, degree_ + 1);
    for (int k = 0; k <= degree_; ++k) m.row(k) = d.row(k) / factorial(k);
    return m;
}

BSpline::BSpline(int degree, double duration, Eigen::MatrixXd control_points)
    : BSpline(degree, duration, std::move(control_points), Eigen::VectorXd()) {}

BSpline::BSpline(int degree, double duration, Eigen::MatrixXd control_points, const Eigen::VectorXd& interior_breaks)
    : basis_(degree, static_cast<int>(control_points.cols()), duration, interior_breaks),
      control_points_(std::move(control_points)) {
    if (control_points_.rows() < 1) throw InvalidParameter("control_points", "need dimension >= 1");
    if (!control_points_.allFinite()) throw InvalidParameter("control_points", "must be finite");
}

Eigen::MatrixXd BSpline::derivatives(double t, int max_order) const {
    if (max_order < 0) throw InvalidParameter("order", "must be >= 0");
    if (!(t >= -kTimeTolerance && t <= duration() + kTimeTolerance))
        throw InvalidParameter("t", "time " + std::to_string(t) + " s outside [0, " +
                                        std::to_string(duration()) + "] s");
    const int p = degree();
    const int s = basis_.span(t);
    const Eigen::MatrixXd d = basis_.nonzero_basis_derivatives(s, t, max_order);
    // dim x (p+1) control points of the span times (p+1) x (orders) basis derivatives.
    return control_points_.middleCols(s - p, p + 1) * d.transpose();
}

Eigen::VectorXd BSpline::evaluate(double t, int order) const {
    return derivatives(t, order).col(order);
}

PiecewisePolynomial BSpline::to_piecewise() const {
    const int p = degree();
    const int spans = basis_.num_spans();
    Eigen::VectorXd breaks = knots().segment(p, spans + 1);
    Eigen::MatrixXd coefficients(dimension(), spans * (p + 1));
    for (int j = 0; j < spans; ++j) {
        const int s = p + j;
        const Eigen::MatrixXd m = basis_.span_monomial_matrix(s);
        coefficients.middleCols(j * (p + 1), p + 1) =
            control_points_.middleCols(s - p, p + 1) * m.transpose();
    }
    return PiecewisePolynomial(std::move(breaks), std::move(coefficients), p);
}

}  // namespace aerograsp
