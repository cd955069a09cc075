// Piecewise polynomials in local time: the fast evaluation form of a B-spline.
//
// A B-spline is a polynomial on each knot span; converting it once to monomial
// coefficients per span turns every later evaluation into a Horner loop over one piece,
// with no knot search beyond a division. Feasibility checks evaluate thousands of points,
// so this form is what the hot path uses.
#pragma once

#include <algorithm>

#include <Eigen/Dense>

namespace aerograsp {

/// A vector-valued piecewise polynomial on [breaks(0), breaks(last)].
///
/// Piece k covers [breaks(k), breaks(k+1)] and is p_k(tau) = sum_j c_{k,j} tau^j in the
/// local time tau = t - breaks(k) (s). Values at a break belong to the piece on the right,
/// except at the final time, which belongs to the last piece; evaluate_piece() gives the
/// one-sided limits explicitly.
class PiecewisePolynomial {
public:
    PiecewisePolynomial() = default;

    /// `breaks`: strictly increasing times (s), at least two; `coefficients`: a
    /// dim x (pieces * (degree + 1)) matrix, block k holding the ascending-power
    /// coefficients of piece k as columns. Throws InvalidParameter on inconsistent sizes.
    PiecewisePolynomial(Eigen::VectorXd breaks, Eigen::MatrixXd coefficients, int degree);

    int degree() const { return degree_; }
    int dimension() const { return static_cast<int>(coefficients_.rows()); }
    int num_pieces() const { return static_cast<int>(breaks_.size()) - 1; }
    const Eigen::VectorXd& breaks() const { return breaks_; }
    double start_time() const { return breaks_(0); }
    double end_time() const { return breaks_(breaks_.size() - 1); }

    /// Ascending-power coefficients of piece k (dim x (degree + 1)).
    Eigen::Ref<const Eigen::MatrixXd> piece_coefficients(int k) const {
        return coefficients_.middleCols(k * (degree_ + 1), degree_ + 1);
    }
    /// Writable view, for refilling a preallocated polynomial without reallocation.
    Eigen::Ref<Eigen::MatrixXd> piece_coefficients(int k) {
        return coefficients_.middleCols(k * (degree_ + 1), degree_ + 1);
    }
    /// All coefficients, dim x (pieces * (degree + 1)), column-major (piece by piece).
    const Eigen::MatrixXd& coefficients() const { return coefficients_; }
    /// Writable breaks, for refilling in place (the caller keeps them increasing).
    Eigen::VectorXd& mutable_breaks() { return breaks_; }
    /// Writable coefficients, for refilling in place (the caller keeps their size).
    Eigen::MatrixXd& mutable_coefficients() { return coefficients_; }

    /// Index of the piece containing t (t clamped to the domain).
    int piece_index(double t) const;

    /// The `order`-th time derivative (order >= 0) of piece k at local time tau (s).
    /// Works for any tau, so tau = breaks(k+1) - breaks(k) is the left limit at a break.
    Eigen::VectorXd evaluate_piece(int k, double tau, int order = 0) const;

    /// The `order`-th derivative at t. Throws InvalidParameter "t" outside the domain.
    Eigen::VectorXd evaluate(double t, int order = 0) const;

private:
    Eigen::VectorXd breaks_;
    Eigen::MatrixXd coefficients_;
    int degree_ = 0;
};

/// Derivative of order `order` at tau of the scalar polynomial sum_j c(j) tau^j, by Horner
/// on the differentiated coefficients (falling factorials). No allocation.
template <typename Coeffs>
double polynomial_derivative(const Coeffs& c, double tau, int order) {
    const int n = static_cast<int>(c.size()) - 1;
    double value = 0.0;
    for (int j = n; j >= order; --j) {
        double falling = 1.0;  // j (j-1) ... (j-order+1)
        for (int i = 0; i < order; ++i) falling *= static_cast<double>(j - i);
        value = value * tau + falling * c(j);
    }
    return value;
}

/// Taylor coefficients d(k) = p^(k)(tau) / k!, k = 0..count-1, of the scalar polynomial
/// sum_j c[j * stride] tau^j of degree `degree`, by the nested Horner scheme (O(degree *
/// count), no allocation). Entries above the degree are zero.
inline void polynomial_taylor(const double* c, int stride, int degree, double tau, double* d, int count) {
    for (int k = 0; k < count; ++k) d[k] = 0.0;
    for (int j = degree; j >= 0; --j) {
        for (int k = std::min(degree - j, count - 1); k >= 1; --k) d[k] = d[k] * tau + d[k - 1];
        d[0] = d[0] * tau + c[j * stride];
    }
}

}  // namespace aerograsp
