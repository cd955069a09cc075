// The transfer trajectories of any duration (see transfer_evaluator.hpp).
#include "transfer/transfer_evaluator.hpp"

#include <map>
#include <tuple>

namespace aerograsp::detail {
namespace {

// Rows k = 0..c-1 of the boundary system at s = end (0 or 1), restricted to the c columns
// starting at `first`. On a clamped spline the other columns of these rows are zero.
Eigen::MatrixXd end_system(const BSplineBasis& basis, double s, int first, int c) {
    Eigen::MatrixXd m(c, c);
    for (int k = 0; k < c; ++k) m.row(k) = basis.basis_row(s, k).segment(first, c);
    return m;
}

// Reference free points: least-squares fit (on a dense grid in s) of the minimal spline
// with the same boundary jets, so that zero offsets mean "the minimal trajectory, as well
// as this knot vector can represent it".
Eigen::MatrixXd fitted_free_reference(const BSplineBasis& basis, const Eigen::MatrixXd& start_inverse,
                                      const Eigen::MatrixXd& end_inverse, int c, int samples_per_point) {
    const int degree = basis.degree(), n = basis.num_control_points(), free = n - 2 * c;
    const BSplineBasis minimal(degree, 2 * c, 1.0);
    Eigen::MatrixXd minimal_system(2 * c, 2 * c);
    minimal_system.setZero();
    minimal_system.topLeftCorner(c, c) = end_system(minimal, 0.0, 0, c);
    minimal_system.bottomRightCorner(c, c) = end_system(minimal, 1.0, c, c);
    const Eigen::MatrixXd minimal_inverse = minimal_system.inverse();  // points = inv * jets

    const int samples = samples_per_point * n + 1;
    Eigen::MatrixXd a_free(samples, free), a_fixed(samples, 2 * c), target(samples, 2 * c);
    Eigen::MatrixXd fixed_map = Eigen::MatrixXd::Zero(2 * c, 2 * c);  // jets -> fixed points
    fixed_map.topLeftCorner(c, c) = start_inverse;
    fixed_map.bottomRightCorner(c, c) = end_inverse;
    for (int k = 0; k < samples; ++k) {
        const double s = static_cast<double>(k) / (samples - 1);
        const Eigen::RowVectorXd row = basis.basis_row(s, 0);
        a_fixed.row(k) << row.head(c), row.tail(c);
        a_free.row(k) = row.segment(c, free);
        target.row(k) = minimal.basis_row(s, 0) * minimal_inverse;
    }
    return a_free.colPivHouseholderQr().solve(target - a_fixed * fixed_map);
}

// The families live as long as the thread: std::map never moves its elements, so the
// references handed out stay valid. Built once per (degree, n): the "factorization".
const SplineFamily& spline_family(int degree, int n, int c) {
    thread_local std::map<std::tuple<int, int, int>, SplineFamily> cache;
    const auto key = std::make_tuple(degree, n, c);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, SplineFamily(degree, n, c)).first;
    return it->second;
}

}  // namespace

SplineFamily::SplineFamily(int degree_, int n_, int c_, const Eigen::VectorXd& interior_breaks)
    : degree(degree_), n(n_), c(c_) {
    const BSplineBasis basis(degree, n, 1.0, interior_breaks);
    // Triangular (derivative k involves k+1 points) with non-zero diagonal: invertible.
    start_inverse = end_system(basis, 0.0, 0, c).inverse();
    end_inverse = end_system(basis, 1.0, n - c, c).inverse();
    breaks = basis.knots().segment(degree, n - degree + 1);
    // Uniform families are built once per thread and count; free knots build one per knot
    // vector the search tries, where a sparser fit (still 8 samples per control point, a
    // well-posed least-squares problem) keeps the rebuild cheap.
    const int samples_per_point = interior_breaks.size() > 0 ? 8 : 40;
    free_reference = num_free() > 0 ? fitted_free_reference(basis, start_inverse, end_inverse, c, samples_per_point)
                                    : Eigen::MatrixXd(0, 2 * c);

    Eigen::MatrixXd points_from_jets = Eigen::MatrixXd::Zero(n, 2 * c);
    points_from_jets.topLeftCorner(c, c) = start_inverse;
    points_from_jets.middleRows(c, num_free()) = free_reference;
    points_from_jets.bottomRightCorner(c, c) = end_inverse;
    Eigen::MatrixXd points_from_offsets = Eigen::MatrixXd::Zero(n, num_free());
    points_from_offsets.middleRows(c, num_free()).setIdentity();
    coefficients_from_jets.resize(2 * c, num_spans() * (degree + 1));
    coefficients_from_offsets.resize(num_free(), num_spans() * (degree + 1));
    for (int j = 0; j < num_spans(); ++j) {
        const Eigen::MatrixXd monomials = basis.span_monomial_matrix(degree + j);  // span's points -> coefficients
        coefficients_from_jets.middleCols(j * (degree + 1), degree + 1) =
            (monomials * points_from_jets.middleRows(j, degree + 1)).transpose();
        coefficients_from_offsets.middleCols(j * (degree + 1), degree + 1) =
            (monomials * points_from_offsets.middleRows(j, degree + 1)).transpose();
    }
}

const SplineFamily& position_family(int n) { return spline_family(kTransferPositionDegree, n, 4); }
const SplineFamily& yaw_family(int n) { return spline_family(kTransferYawDegree, n, 2); }

Eigen::MatrixXd position_jet(const FlatState& s) {
    Eigen::MatrixXd jet(4, 3);
    jet << s.position.transpose(), s.velocity.transpose(), s.acceleration.transpose(), s.jerk.transpose();
    return jet;
}

Eigen::MatrixXd yaw_jet(const FlatState& s) {
    Eigen::MatrixXd jet(2, 1);
    jet << s.yaw, s.yaw_rate;
    return jet;
}

}  // namespace aerograsp::detail
