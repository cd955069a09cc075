// The gradient-based shape search of transfers (see shape_search.hpp).
#include "transfer/shape_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <nlopt.h>

namespace aerograsp::detail {
namespace {

// Samples per merged piece that locate each rotor's extremum (then one parabolic step).
constexpr int kSamplesPerPiece = 8;
// A constraint this far inside its bound (squared speeds normalized) gets a zero gradient:
// it cannot become active within one SLSQP step, and its differences would cost the most.
constexpr double kInactive = -1.0;
// SLSQP keeps the sampled constraints this far inside (normalized squared speed): the
// sampling and the parabolic step underestimate an extremum by far less, so the duration
// search that follows starts from a shape that is feasible at the proposed T.
constexpr double kMargin = 1e-4;
// SLSQP runs at most this often per shape (see gradient_shape_search).
constexpr int kMaxRestarts = 4;

double signed_square(double w) { return w * std::abs(w); }

// One merged piece in normalized time: both polynomials are fixed on [a, b].
struct Piece {
    int kr, ky;
    double a, b;
};

// A constraint's current extremum: normalized time and its side value.
struct Located {
    double s = 0.0;
    double value = -1.0;
};

class ShapeProblem {
public:
    ShapeProblem(const TransferEnds& ends, const TransferShape& shape, double T0, const VehicleParams& v,
                 Counters& counters)
        : ev_(ends, shape), v_(v), counters_(counters), T0_(T0),
          num_offsets_(3 * (shape.position_control_points - kMinPositionControlPoints) +
                       (shape.yaw_control_points - kMinYawControlPoints)) {
        ev_.set_duration(1.0);
        collect_pieces();
        located_.resize(num_constraints());
        // Offsets in units of a tenth of how far the vehicle goes (m), or of how far it turns.
        const FlatState& s = ends.start;
        const FlatState g = ends.goal_at(T0);
        const double travel = (g.position - s.position).norm() + (s.velocity.norm() + g.velocity.norm()) * T0 +
                              0.5 * (s.acceleration.norm() + g.acceleration.norm()) * T0 * T0;
        const double turn = std::abs(g.yaw - s.yaw) + (std::abs(s.yaw_rate) + std::abs(g.yaw_rate)) * T0;
        scale_.resize(num_variables());
        const int position_values = 3 * (shape.position_control_points - kMinPositionControlPoints);
        for (int i = 0; i < num_offsets_; ++i) scale_[i] = i < position_values ? 0.1 * travel + 0.02 : 0.1 * turn + 0.02;
        scale_[num_offsets_] = T0;  // T in units of the initial duration
        offsets_.resize(num_offsets_);
    }

    int num_variables() const { return num_offsets_ + 1; }
    int num_constraints() const { return static_cast<int>(pieces_.size()) * 8; }  // 4 rotors, 2 sides
    double scale(int i) const { return scale_[i]; }
    TransferEvaluator& evaluator() { return ev_; }

    // Constraint values at z (scaled variables), locating every extremum; `grad` (m x n,
    // row-major) by forward differences at the located points when not null.
    void constraints(const double* z, double* c, double* grad) {
        set(z);
        locate(c);
        if (grad) gradient(z, c, grad);
    }

    void set_offsets_only(const double* z) {
        for (int i = 0; i < num_offsets_; ++i) offsets_[i] = z[i] * scale_[i];
        ev_.set_offsets(offsets_.data());
    }

private:
    void set(const double* z) {
        set_offsets_only(z);
        T_ = z[num_offsets_] * scale_[num_offsets_];
        ev_.set_duration(T_);
    }

    void collect_pieces() {
        const Eigen::VectorXd rb = ev_.position().breaks(), yb = ev_.yaw().breaks();
        constexpr double kSliver = 1e-12;
        int i = 0, j = 0;
        double a = 0.0;
        while (i < ev_.position().num_pieces() && j < ev_.yaw().num_pieces()) {
            const double b = std::min(rb(i + 1), yb(j + 1));
            if (b - a > kSliver) pieces_.push_back({i, j, a, std::min(b, 1.0)});
            if (rb(i + 1) <= b + kSliver) ++i;
            if (yb(j + 1) <= b + kSliver) ++j;
            a = std::max(a, b);
        }
    }

    Eigen::Vector4d speeds(const Piece& p, double s) {
        ++counters_.rotor_speeds;
        return rotor_speeds_on_pieces(ev_.position(), p.kr, ev_.yaw(), p.ky, s * T_, v_);
    }

    double side(double w, bool upper) const {
        const double b = upper ? v_.rotor_speed_max : v_.rotor_speed_min;
        return upper ? (signed_square(w) - b * b) / (b * b) : (b * b - signed_square(w)) / (b * b);
    }

    // Constraint index of (piece, rotor, side).
    static int index(size_t piece, int rotor, bool upper) {
        return static_cast<int>(piece) * 8 + rotor * 2 + (upper ? 0 : 1);
    }

    void locate(double* c) {
        ++counters_.durations;
        double s[kSamplesPerPiece + 1];
        Eigen::Vector4d w[kSamplesPerPiece + 1];
        for (size_t p = 0; p < pieces_.size(); ++p) {
            const Piece& piece = pieces_[p];
            const double h = (piece.b - piece.a) / kSamplesPerPiece;
            for (int k = 0; k <= kSamplesPerPiece; ++k) {
                s[k] = k == kSamplesPerPiece ? piece.b : piece.a + k * h;
                w[k] = speeds(piece, s[k]);
            }
            for (int rotor = 0; rotor < 4; ++rotor) {
                for (int upper = 0; upper < 2; ++upper) {
                    int best = 0;
                    double value = side(w[0](rotor), upper);
                    for (int k = 1; k <= kSamplesPerPiece; ++k) {
                        const double x = side(w[k](rotor), upper);
                        if (x > value) value = x, best = k;
                    }
                    Located at{s[best], value};
                    if (best > 0 && best < kSamplesPerPiece && value > kInactive) {
                        // One parabolic step through the neighbours: a true point of the trajectory.
                        const double f0 = side(w[best - 1](rotor), upper), f2 = side(w[best + 1](rotor), upper);
                        const double curvature = f0 - 2.0 * value + f2;
                        if (curvature < 0.0) {
                            const double shift = std::clamp(0.5 * (f0 - f2) / curvature, -1.0, 1.0);
                            const double t = s[best] + shift * h;
                            const double x = side(speeds(piece, t)(rotor), upper);
                            if (x > value) at = {t, x};
                        }
                    }
                    located_[index(p, rotor, upper)] = at;
                    c[index(p, rotor, upper)] = at.value + kMargin;
                }
            }
        }
    }

    void gradient(const double* z, const double* c, double* grad) {
        const int n = num_variables(), m = num_constraints();
        std::vector<double> shifted(z, z + n);
        for (int j = 0; j < n; ++j) {
            const double h = 1e-6 * std::max(1.0, std::abs(z[j]));
            shifted[j] = z[j] + h;
            set(shifted.data());
            for (int i = 0; i < m; ++i) {
                double& g = grad[i * n + j];
                if (located_[i].value < kInactive) {
                    g = 0.0;
                    continue;
                }
                const size_t p = static_cast<size_t>(i / 8);
                const int rotor = (i % 8) / 2;
                const bool upper = i % 2 == 0;
                g = (side(speeds(pieces_[p], located_[i].s)(rotor), upper) - (c[i] - kMargin)) / h;
            }
            shifted[j] = z[j];
        }
        set(z);
    }

    TransferEvaluator ev_;
    const VehicleParams& v_;
    Counters& counters_;
    double T0_, T_ = 1.0;
    int num_offsets_;
    std::vector<Piece> pieces_;
    std::vector<Located> located_;
    std::vector<double> scale_, offsets_;
};

struct Solve {
    ShapeProblem* problem;
    std::vector<double> best_z;  // the shortest point whose sampled constraints all hold
    double best_T = std::numeric_limits<double>::infinity();
};

double objective(unsigned n, const double* z, double* grad, void*) {
    if (grad) {
        std::fill(grad, grad + n, 0.0);
        grad[n - 1] = 1.0;
    }
    return z[n - 1];  // T in units of the initial duration, as its gradient says
}

void constraints(unsigned m, double* c, unsigned n, const double* z, double* grad, void* data) {
    auto* solve = static_cast<Solve*>(data);
    solve->problem->constraints(z, c, grad);
    const double T = z[n - 1] * solve->problem->scale(static_cast<int>(n) - 1);
    if (std::all_of(c, c + m, [](double x) { return x <= 0.0; }) && T < solve->best_T) {
        solve->best_T = T;
        solve->best_z.assign(z, z + n);
    }
}

// The certified minimum duration of the evaluator's current shape near T.
std::optional<ShapedTransfer> certified_minimum(TransferEvaluator& ev, const TransferShape& shape, double T,
                                                const VehicleParams& v, const TransferOptions& o,
                                                Counters& counters) {
    MinimumDuration m = DurationSearch(ev, v, o, counters, 0, true).minimum_near(T);
    if (!m.found) return std::nullopt;
    if (m.certified) return ShapedTransfer{shape, std::move(*m.certified), m.certified_report};
    FeasibilityOptions exact = o.feasibility;
    exact.stop_at_first_violation = false;
    exact.exact_range = true;
    for (int i = 0; i < 12; ++i) {  // as plan_transfer's certification: T grows by the tolerance
        const double trial = std::min(m.duration * (1.0 + (i == 0 ? 0.0 : o.duration_tolerance * std::pow(2.0, i - 1))),
                                      o.duration_max);
        ev.set_duration(trial);
        auto [position, yaw] = ev.splines();
        TransferTrajectory trajectory(std::move(position), std::move(yaw));
        const FeasibilityReport r = trajectory.check_rotor_speeds(v, exact);
        ++counters.durations;
        counters.rotor_speeds += r.evaluations;
        if (r.feasible && within_envelope(trajectory, v, o, &counters.rotor_speeds))
            return ShapedTransfer{shape, std::move(trajectory), r};
    }
    return std::nullopt;
}

}  // namespace

TransferShape fitted_shape(const TransferEnds& ends, const TransferTrajectory& from, TransferShape shape) {
    const double T = from.duration();
    const int free_r = shape.position_control_points - kMinPositionControlPoints;
    const int free_y = shape.yaw_control_points - kMinYawControlPoints;
    shape.position_offsets = Eigen::Matrix3Xd::Zero(3, free_r);
    shape.yaw_offsets = Eigen::VectorXd::Zero(free_y);
    TransferEvaluator reference(ends, shape);  // zero offsets: the reference points
    reference.set_duration(T);
    const auto [position, yaw] = reference.splines();
    const auto fit = [&](const BSpline& spline, int degree, int c, int free, auto&& value) -> Eigen::MatrixXd {
        if (free == 0) return Eigen::MatrixXd(spline.dimension(), 0);
        const int n = spline.num_control_points(), samples = 20 * n + 1;
        const BSplineBasis basis(degree, n, 1.0);
        Eigen::MatrixXd a(samples, free), rhs(samples, spline.dimension());
        for (int k = 0; k < samples; ++k) {
            const double s = static_cast<double>(k) / (samples - 1);
            const Eigen::RowVectorXd row = basis.basis_row(s, 0);
            a.row(k) = row.segment(c, free);
            // What the free points must add to the fixed ones (the boundary points).
            rhs.row(k) = value(s * T).transpose() -
                         row.head(c) * spline.control_points().leftCols(c).transpose() -
                         row.tail(c) * spline.control_points().rightCols(c).transpose();
        }
        const Eigen::MatrixXd points = a.colPivHouseholderQr().solve(rhs);  // free x dim
        return (points - spline.control_points().middleCols(c, free).transpose()).transpose();
    };
    shape.position_offsets = fit(position, kTransferPositionDegree, 4, free_r, [&](double t) -> Eigen::VectorXd {
        return from.position_polynomial().evaluate(std::min(t, from.duration()));
    });
    shape.yaw_offsets = fit(yaw, kTransferYawDegree, 2, free_y, [&](double t) -> Eigen::VectorXd {
        return from.yaw_polynomial().evaluate(std::min(t, from.duration()));
    }).transpose();
    return shape;
}

std::optional<ShapedTransfer> gradient_shape_search(const TransferEnds& ends, const TransferShape& initial,
                                                    double initial_duration, const VehicleParams& v,
                                                    const TransferOptions& o, Counters& counters) {
    ShapeProblem problem(ends, initial, initial_duration, v, counters);
    const int n = problem.num_variables();
    std::vector<double> z(n, 0.0), lower(n), upper(n);
    int k = 0;
    for (int j = 0; j < initial.position_offsets.cols(); ++j)
        for (int d = 0; d < 3; ++d, ++k) z[k] = initial.position_offsets(d, j) / problem.scale(k);
    for (int j = 0; j < initial.yaw_offsets.size(); ++j, ++k) z[k] = initial.yaw_offsets(j) / problem.scale(k);
    for (int i = 0; i < n - 1; ++i) lower[i] = z[i] - 50.0, upper[i] = z[i] + 50.0;
    z[n - 1] = 1.0;
    lower[n - 1] = std::max(o.duration_min / initial_duration, 0.2);
    upper[n - 1] = std::min(o.duration_max / initial_duration, 2.0);

    Solve solve{&problem, {}, std::numeric_limits<double>::infinity()};
    const std::vector<double> tolerances(problem.num_constraints(), 1e-9);
    // SLSQP stops where its linearizations stop helping, often short of feasibility (the
    // constraints are maxima over samples and switch); a restart from where it stopped
    // forgets its curvature estimate, which usually lets it move on. Restarts continue
    // while they shorten the best sampled-feasible T.
    int evaluations = 0;
    for (int restart = 0; restart < kMaxRestarts && evaluations < o.max_shape_evaluations; ++restart) {
        const double before = solve.best_T;
        nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
        nlopt_set_min_objective(opt, &objective, &solve);
        nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(problem.num_constraints()), &constraints, &solve,
                                         tolerances.data());
        nlopt_set_lower_bounds(opt, lower.data());
        nlopt_set_upper_bounds(opt, upper.data());
        nlopt_set_xtol_rel(opt, 0.1 * o.duration_tolerance);
        nlopt_set_maxeval(opt, o.max_shape_evaluations - evaluations);
        double f = 0.0;
        nlopt_optimize(opt, z.data(), &f);
        evaluations += nlopt_get_numevals(opt);
        nlopt_destroy(opt);
        if (restart > 0 && !(solve.best_T < before * (1.0 - o.duration_tolerance))) break;
    }

    // The best sampled-feasible point, else where SLSQP stopped (the duration search then
    // steps up to a feasible T of that shape).
    const std::vector<double>& best = solve.best_z.empty() ? z : solve.best_z;
    problem.set_offsets_only(best.data());
    TransferShape shape = initial;
    k = 0;
    for (int j = 0; j < shape.position_offsets.cols(); ++j)
        for (int d = 0; d < 3; ++d, ++k) shape.position_offsets(d, j) = best[k] * problem.scale(k);
    for (int j = 0; j < shape.yaw_offsets.size(); ++j, ++k) shape.yaw_offsets(j) = best[k] * problem.scale(k);
    return certified_minimum(problem.evaluator(), shape, best[n - 1] * problem.scale(n - 1), v, o, counters);
}

}  // namespace aerograsp::detail
