// Piecewise polynomials in local time (see piecewise_polynomial.hpp).
#include "aerograsp/transfer/piecewise_polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "aerograsp/errors.hpp"

namespace aerograsp {

PiecewisePolynomial::PiecewisePolynomial(Eigen::VectorXd breaks, Eigen::MatrixXd coefficients,
                                         int degree)
    : breaks_(std::move(breaks)), coefficients_(std::move(coefficients)), degree_(degree) {
    if (degree_ < 0) throw InvalidParameter("degree", "must be >= 0");
    if (breaks_.size() < 2) throw InvalidParameter("breaks", "need at least two break times");
    for (Eigen::Index k = 0; k + 1 < breaks_.size(); ++k) {
        if (!(breaks_(k + 1) > breaks_(k)))
            throw InvalidParameter("breaks", "must be finite and strictly increasing");
    }
    if (coefficients_.cols() != num_pieces() * (degree_ + 1))
        throw InvalidParameter("coefficients", "need pieces * (degree + 1) = " +
                                                   std::to_string(num_pieces() * (degree_ + 1)) +
                                                   " columns, got " +
                                                   std::to_string(coefficients_.cols()));
    if (!coefficients_.allFinite()) throw InvalidParameter("coefficients", "must be finite");
}

int PiecewisePolynomial::piece_index(double t) const {
    // upper_bound finds the first break > t; the piece starts one before it. Clamping
    // puts t = end_time (and beyond) into the last piece.
    const double* first = breaks_.data();
    const double* last = first + breaks_.size();
    const auto it = std::upper_bound(first, last, t);
    const int k = static_cast<int>(it - first) - 1;
    return std::clamp(k, 0, num_pieces() - 1);
}

Eigen::VectorXd PiecewisePolynomial::evaluate_piece(int k, double tau, int order) const {
    if (k < 0 || k >= num_pieces()) throw InvalidParameter("piece", "index out of range");
    if (order < 0) throw InvalidParameter("order", "must be >= 0");
    const auto c = piece_coefficients(k);
    Eigen::VectorXd out(dimension());
    for (int d = 0; d < dimension(); ++d) out(d) = polynomial_derivative(c.row(d), tau, order);
    return out;
}

Eigen::VectorXd PiecewisePolynomial::evaluate(double t, int order) const {
    constexpr double kTolerance = 1e-9;  // s: round-off of callers computing t = k * dt
    if (!(t >= start_time() - kTolerance && t <= end_time() + kTolerance))
        throw InvalidParameter("t", "time " + std::to_string(t) + " s outside [" +
                                        std::to_string(start_time()) + ", " +
                                        std::to_string(end_time()) + "] s");
    const int k = piece_index(t);
    return evaluate_piece(k, t - breaks_(k), order);
}

}  // namespace aerograsp
