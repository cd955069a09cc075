// B-splines and piecewise polynomials, checked against independent computations: the
// Cox-de Boor recursion written out here, the derivative-of-a-B-spline formula (itself a
// B-spline of one degree less), finite differences, partition of unity, end interpolation.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "aerograsp/transfer/bspline.hpp"
#include "aerograsp/errors.hpp"
#include "independent_checker.hpp"
#include "test_support.hpp"

using namespace aerograsp;
using aerograsp::test::uniform;

namespace {

using independent::clamped_uniform_knots;
using independent::cox_de_boor;
using aerograsp::test::random_matrix;

// Value of sum_j P_j N_{j,p}(t) on knots U.
Eigen::VectorXd reference_value(const std::vector<double>& U, int p, const Eigen::MatrixXd& P, double t,
                                bool left = false) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(P.rows());
    for (int j = 0; j < P.cols(); ++j) v += P.col(j) * cox_de_boor(U, j, p, t, left);
    return v;
}

// order-th derivative by repeated application of the derivative formula:
// c' = sum_j Q_j N_{j,p-1} on U without its end knots, Q_j = p (P_{j+1} - P_j) / (U_{j+p+1} - U_{j+1}).
Eigen::VectorXd reference_derivative(std::vector<double> U, int p, Eigen::MatrixXd P, double t, int order) {
    for (int k = 0; k < order; ++k) {
        if (p == 0) return Eigen::VectorXd::Zero(P.rows());
        Eigen::MatrixXd Q(P.rows(), P.cols() - 1);
        for (int j = 0; j + 1 < P.cols(); ++j) {
            const double d = U[j + p + 1] - U[j + 1];
            Q.col(j) = d > 0.0 ? Eigen::VectorXd(p * (P.col(j + 1) - P.col(j)) / d) : Eigen::VectorXd::Zero(P.rows());
        }
        U = std::vector<double>(U.begin() + 1, U.end() - 1);
        P = Q;
        --p;
    }
    return reference_value(U, p, P, t);
}

}  // namespace

TEST_CASE("clamped uniform knots", "[bspline]") {
    const BSplineBasis b(4, 8, 2.0);
    // By hand: degree 4, 8 control points on [0, 2] has 4 spans of 0.5 s.
    REQUIRE(b.knots().size() == 13);
    for (int i = 0; i <= 4; ++i) {
        CHECK(b.knots()(i) == 0.0);
        CHECK(b.knots()(12 - i) == 2.0);
    }
    CHECK(b.knots()(5) == Approx(0.5));
    CHECK(b.knots()(6) == Approx(1.0));
    CHECK(b.knots()(7) == Approx(1.5));
    CHECK(b.num_spans() == 4);
}

TEST_CASE("B-spline values match the Cox-de Boor recursion", "[bspline]") {
    std::mt19937 rng(11);
    for (int trial = 0; trial < 60; ++trial) {
        const int p = trial % 6;
        const int n = p + 1 + static_cast<int>(uniform(rng, 0, 6.99));
        const double T = uniform(rng, 0.2, 5.0);
        const Eigen::MatrixXd P = random_matrix(rng, 2, n, 3.0);
        const BSpline c(p, T, P);
        // The reference's knots come from their definition, not from the library.
        const std::vector<double> U = clamped_uniform_knots(p, n, T);
        CHECK((c.knots() - Eigen::Map<const Eigen::VectorXd>(U.data(), n + p + 1)).norm() < 1e-14 * T);
        std::vector<double> times = {0.0, T};
        for (double u : U) times.push_back(u);  // at the knots themselves
        for (int k = 0; k < 10; ++k) times.push_back(uniform(rng, 0.0, T));
        for (double t : times) {
            const Eigen::VectorXd ref = reference_value(U, p, P, t);
            INFO("p=" << p << " n=" << n << " t=" << t << " T=" << T);
            double error = (c.evaluate(t) - ref).norm();
            // Degree 0 jumps at a knot, and the library's knot (3T/6) may be an ulp from the
            // reference's (T/2): on a knot, either one-sided limit is the value there.
            if (p == 0) error = std::min(error, (c.evaluate(t) - reference_value(U, p, P, t, true)).norm());
            CHECK(error < 1e-12 * (1.0 + ref.norm()));
        }
    }
}

TEST_CASE("B-splines on non-uniform knots match the Cox-de Boor recursion, also in piecewise form", "[bspline]") {
    std::mt19937 rng(12);
    for (int trial = 0; trial < 30; ++trial) {
        const int p = 1 + trial % 4;
        const int n = p + 2 + static_cast<int>(uniform(rng, 0, 5.99));
        const double T = uniform(rng, 0.2, 5.0);
        // Interior knots: sorted random fractions, kept apart.
        std::vector<double> fractions;
        for (int i = 0; i < n - p - 1; ++i) fractions.push_back(uniform(rng, 0.02, 0.98));
        std::sort(fractions.begin(), fractions.end());
        for (size_t i = 1; i < fractions.size(); ++i) fractions[i] = std::max(fractions[i], fractions[i - 1] + 0.01);
        if (!fractions.empty() && fractions.back() >= 0.995) continue;
        const Eigen::VectorXd breaks = Eigen::Map<const Eigen::VectorXd>(fractions.data(), fractions.size());
        const Eigen::MatrixXd P = random_matrix(rng, 2, n, 3.0);
        const BSpline c(p, T, P, breaks);
        std::vector<double> U(p + 1, 0.0);
        for (double f : fractions) U.push_back(f * T);
        U.insert(U.end(), p + 1, T);
        const PiecewisePolynomial pp = c.to_piecewise();
        for (int k = 0; k < 12; ++k) {
            const double t = uniform(rng, 0.0, T);
            const Eigen::VectorXd ref = reference_value(U, p, P, t);
            INFO("p=" << p << " n=" << n << " t=" << t);
            CHECK((c.evaluate(t) - ref).norm() < 1e-11 * (1.0 + ref.norm()));
            CHECK((pp.evaluate(t) - ref).norm() < 1e-10 * (1.0 + ref.norm()));
        }
    }
    CHECK_THROWS_AS(BSpline(4, 1.0, Eigen::MatrixXd::Zero(1, 7), Eigen::Vector2d(0.6, 0.4)), InvalidParameter);
    CHECK_THROWS_AS(BSpline(4, 1.0, Eigen::MatrixXd::Zero(1, 7), Eigen::Vector3d(0.2, 0.4, 0.6)), InvalidParameter);
    CHECK_THROWS_AS(BSpline(4, 1.0, Eigen::MatrixXd::Zero(1, 7), Eigen::Vector2d(0.0, 0.4)), InvalidParameter);
}

TEST_CASE("B-spline derivatives up to order 4 match the derivative formula and finite differences", "[bspline]") {
    std::mt19937 rng(12);
    for (int trial = 0; trial < 40; ++trial) {
        const int p = 2 + trial % 4;
        const int n = p + 1 + static_cast<int>(uniform(rng, 0, 5.99));
        const double T = uniform(rng, 0.5, 4.0);
        const Eigen::MatrixXd P = random_matrix(rng, 3, n);
        const BSpline c(p, T, P);
        const std::vector<double> U = clamped_uniform_knots(p, n, T);
        for (int k = 0; k < 8; ++k) {
            const double t = uniform(rng, 0.0, T);
            const Eigen::MatrixXd d = c.derivatives(t, 4);
            for (int order = 0; order <= 4; ++order) {
                const Eigen::VectorXd ref = reference_derivative(U, p, P, t, order);
                CHECK((d.col(order) - ref).norm() < 1e-8 * (1.0 + ref.norm()));
            }
            // Central difference of the (independently computed) value, away from knots.
            const double h = 1e-6;
            bool near_knot = false;
            for (double u : U) near_knot = near_knot || std::abs(u - t) < 10 * h;
            if (!near_knot && t > 2 * h && t < T - 2 * h) {
                const Eigen::VectorXd fd = (reference_value(U, p, P, t + h) - reference_value(U, p, P, t - h)) / (2 * h);
                CHECK((d.col(1) - fd).norm() < 1e-6 * (1.0 + fd.norm()));
            }
        }
    }
}

TEST_CASE("basis: partition of unity, derivative rows sum to zero, end interpolation", "[bspline]") {
    std::mt19937 rng(13);
    for (int trial = 0; trial < 30; ++trial) {
        const int p = trial % 5;
        const int n = p + 1 + trial % 7;
        const double T = uniform(rng, 0.1, 3.0);
        const BSplineBasis b(p, n, T);
        for (int k = 0; k < 10; ++k) {
            const double t = k == 0 ? 0.0 : (k == 1 ? T : uniform(rng, 0.0, T));
            CHECK(b.basis_row(t, 0).sum() == Approx(1.0).epsilon(1e-13));
            CHECK((b.basis_row(t, 0).array() >= -1e-15).all());
            for (int order = 1; order <= p; ++order)
                CHECK(std::abs(b.basis_row(t, order).sum()) < 1e-9 * std::pow(n / T, order));
        }
        const Eigen::MatrixXd P = random_matrix(rng, 2, n);
        const BSpline c(p, T, P);
        CHECK((c.evaluate(0.0) - P.col(0)).norm() < 1e-14);
        CHECK((c.evaluate(T) - P.col(n - 1)).norm() < 1e-13);
    }
}

TEST_CASE("piecewise form equals the B-spline, with one-sided limits at knots", "[bspline]") {
    std::mt19937 rng(14);
    for (int trial = 0; trial < 30; ++trial) {
        const int p = 1 + trial % 5;
        const int n = p + 1 + trial % 6;
        const double T = uniform(rng, 0.3, 6.0);
        const BSpline c(p, T, random_matrix(rng, 3, n));
        const PiecewisePolynomial pp = c.to_piecewise();
        REQUIRE(pp.num_pieces() == n - p);
        CHECK(pp.start_time() == 0.0);
        CHECK(pp.end_time() == T);
        for (int k = 0; k < 20; ++k) {
            const double t = uniform(rng, 0.0, T);
            for (int order = 0; order <= 4; ++order) {
                const Eigen::VectorXd a = pp.evaluate(t, order), b = c.evaluate(t, order);
                CHECK((a - b).norm() < 1e-9 * (1.0 + b.norm()));
            }
        }
        // Left limit of piece k at its end = the B-spline's left-continuous value there.
        for (int k = 0; k + 1 < pp.num_pieces(); ++k) {
            const double tb = pp.breaks()(k + 1), h = pp.breaks()(k + 1) - pp.breaks()(k);
            for (int order = 0; order < p; ++order) {  // C^{p-1} across a simple knot
                const Eigen::VectorXd left = pp.evaluate_piece(k, h, order);
                const Eigen::VectorXd right = pp.evaluate_piece(k + 1, 0.0, order);
                CHECK((left - right).norm() < 1e-8 * (1.0 + right.norm()) * std::pow(n / T, order));
            }
            CHECK((pp.evaluate(tb, 0) - c.evaluate(tb, 0)).norm() < 1e-12 * (1.0 + c.evaluate(tb).norm()));
        }
    }
}

TEST_CASE("B-spline and piecewise polynomial reject bad input", "[bspline]") {
    CHECK_THROWS_AS(BSplineBasis(-1, 3, 1.0), InvalidParameter);
    CHECK_THROWS_AS(BSplineBasis(3, 3, 1.0), InvalidParameter);
    CHECK_THROWS_AS(BSplineBasis(2, 4, 0.0), InvalidParameter);
    CHECK_THROWS_AS(BSplineBasis(2, 4, std::nan("")), InvalidParameter);
    std::mt19937 rng(15);
    const BSpline c(2, 1.0, random_matrix(rng, 1, 4));
    CHECK_THROWS_AS(c.evaluate(1.1), InvalidParameter);
    CHECK_THROWS_AS(c.evaluate(-0.1), InvalidParameter);
    CHECK_NOTHROW(c.evaluate(1.0 + 1e-12));
    CHECK_THROWS_AS(c.to_piecewise().evaluate(1.5), InvalidParameter);
    Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(1, 4);
    bad(0, 2) = std::nan("");
    CHECK_THROWS_AS(BSpline(2, 1.0, bad), InvalidParameter);
    CHECK_THROWS_AS(PiecewisePolynomial(Eigen::Vector2d(0.0, 0.0), Eigen::MatrixXd::Zero(1, 3), 2), InvalidParameter);
    CHECK_THROWS_AS(PiecewisePolynomial(Eigen::Vector2d(0.0, 1.0), Eigen::MatrixXd::Zero(1, 4), 2), InvalidParameter);
}
