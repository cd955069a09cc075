// The gradient-based shape search of transfers (see shape_search.hpp).
#include "transfer/shape_search.hpp"

#include <algorithm>
#include <optional>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <nlopt.h>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/flatness.hpp"
#include "model/attitude_jet.hpp"

namespace aerograsp::detail {
namespace {

// A grid point whose four constraint values (squared speeds normalized) are all this far
// inside their bounds gets zero gradients: it cannot become active within
// one SLSQP step, and its differences would cost the most. (Upper sides at hover are about
// -0.5, so in practice only points far above w_min on every rotor are skipped on that side.)
constexpr double kInactive = -1.0;
// SLSQP keeps the sampled constraints this far inside (normalized squared speed): the grid
// underestimates an extremum between its points by a little, which the duration search
// that follows recovers with a slightly longer T.
constexpr double kMargin = 1e-4;
// SLSQP runs at most this often per shape (see gradient_shape_search).
constexpr int kMaxRestarts = 4;
// A grid point's rotor accelerations count as inactive below this fraction of their bound
// minus one (normalized |dw/dt| / bound - 1): far from it, as kInactive for the speeds.
constexpr double kRateInactive = -0.5;
// Central-difference step of the rotor accelerations on the grid, relative to the piece (as
// the certification's, rotor_acceleration.hpp).
constexpr double kRateStep = 1e-5;

double signed_square(double w) { return w * std::abs(w); }

// One merged piece in normalized time: both polynomials are fixed on [a, b].
struct Piece {
    int kr, ky;
    double a, b;
};

// A point of the constraint grid: a piece and a normalized time on it (its ends included,
// each evaluated on this piece: the snap, hence the torques, jump at the knots).
struct GridPoint {
    int piece;
    double s;
    double fraction;  // of the piece, from its start: free knots move the piece, not this
};

class ShapeProblem {
public:
    ShapeProblem(const TransferEnds& ends, const TransferShape& shape, double T0, const VehicleParams& v,
                 int samples_per_piece, bool free_knots, double max_rotor_acceleration, double max_end_jump,
                 Counters& counters)
        : ends_(ends), shape_(shape), v_(v), counters_(counters), T0_(T0),
          rate_bound_(max_rotor_acceleration), stride_(std::isfinite(max_rotor_acceleration) ? 8 : 4),
          jump_bound_(max_end_jump), end_constraints_(std::isfinite(max_end_jump) ? 2 : 0),
          num_offsets_(3 * shape.free_position_points() + shape.free_yaw_points()),
          position_values_(3 * shape.free_position_points()),
          num_knots_(free_knots ? shape.position_control_points - shape.position_degree() - 1 : 0) {
        if (num_knots_ > 0 && shape_.position_breaks.size() == 0) shape_.position_breaks = uniform_breaks();
        ev_.emplace(ends_, shape_);
        ev_->set_duration(1.0);
        collect_pieces();
        for (size_t p = 0; p < pieces_.size(); ++p)
            for (int k = 0; k <= samples_per_piece; ++k) {
                const double f = static_cast<double>(k) / samples_per_piece;
                grid_.push_back({static_cast<int>(p),
                                 k == samples_per_piece ? pieces_[p].b : pieces_[p].a + f * (pieces_[p].b - pieces_[p].a),
                                 f});
            }
        active_.assign(grid_.size(), true);
        if (end_constraints_ > 0) {  // the boundary states' own angular accelerations
            try {
                start_omega_dot_ = flat_to_full_state(ends.start, v).omega_dot;
                goal_omega_dot_ = flat_to_full_state(ends.goal, v).omega_dot;  // the drift moves no derivative
            } catch (const SingularConfiguration&) {
                start_omega_dot_ = goal_omega_dot_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
            }
        }
        // Offsets in units of a tenth of how far the vehicle goes (m), or of how far it turns.
        const FlatState& s = ends.start;
        const FlatState g = ends.goal_at(T0);
        const double travel = (g.position - s.position).norm() + (s.velocity.norm() + g.velocity.norm()) * T0 +
                              0.5 * (s.acceleration.norm() + g.acceleration.norm()) * T0 * T0;
        const double turn = std::abs(g.yaw - s.yaw) + (std::abs(s.yaw_rate) + std::abs(g.yaw_rate)) * T0;
        scale_.resize(num_variables());
        for (int i = 0; i < num_offsets_; ++i) scale_[i] = i < position_values_ ? 0.1 * travel + 0.02 : 0.1 * turn + 0.02;
        for (int i = 0; i < num_knots_; ++i) scale_[num_offsets_ + i] = 1.0;  // piece durations / the first's
        scale_[num_offsets_ + num_knots_] = T0;  // T in units of the initial duration
        offsets_.resize(num_offsets_);
    }

    int num_variables() const { return num_offsets_ + num_knots_ + 1; }
    int num_knots() const { return num_knots_; }
    int first_knot() const { return num_offsets_; }
    const TransferShape& shape() const { return shape_; }

    // The knot variables of `breaks` (interior knots, fractions of T): each piece's duration
    // over the first piece's.
    static std::vector<double> knot_variables(const Eigen::VectorXd& breaks) {
        std::vector<double> u;
        for (int i = 1; i <= breaks.size(); ++i)
            u.push_back(((i == breaks.size() ? 1.0 : breaks(i)) - breaks(i - 1)) / breaks(0));
        return u;
    }
    // One per rotor for the speeds, and with a rotor-acceleration bound one per rotor for it.
    // With an end-jump bound, two more: the jumps of omega_dot at both ends.
    int num_constraints() const { return static_cast<int>(grid_.size()) * stride_ + end_constraints_; }
    double scale(int i) const { return scale_[i]; }

    // Constraint values at z (scaled variables) on the grid; `grad` (m x n, row-major) by
    // forward differences when not null. Each value is a smooth function of z (the grid
    // stays put in normalized time), unlike a maximum over the samples, whose location
    // jumps: SLSQP's linearizations hold.
    void constraints(const double* z, double* c, double* grad) {
        set(z);
        evaluate(c, true);
        for (int i = 0; i < num_constraints(); ++i) c[i] += kMargin;
        if (grad) gradient(z, c, grad);
    }

    // The shape of z (offsets and, with free knots, the knots) into the evaluator.
    void set_shape_only(const double* z) {
        for (int i = 0; i < num_offsets_; ++i) offsets_[i] = z[i] * scale_[i];
        if (num_knots_ > 0) {
            const Eigen::VectorXd breaks = breaks_of(z + num_offsets_);
            if (breaks != shape_.position_breaks) {  // a new knot vector: a new spline family
                shape_.position_breaks = breaks;
                ev_.emplace(ends_, shape_);
            }
        }
        ev_->set_offsets(offsets_.data());
    }

    TransferEvaluator& evaluator() { return *ev_; }

private:
    void set(const double* z) {
        set_shape_only(z);
        T_ = z[num_offsets_ + num_knots_] * scale_[num_offsets_ + num_knots_];
        ev_->set_duration(T_);
    }

    Eigen::VectorXd uniform_breaks() const {
        const int spans = shape_.position_control_points - shape_.position_degree();
        Eigen::VectorXd b(spans - 1);
        for (int i = 0; i < spans - 1; ++i) b(i) = static_cast<double>(i + 1) / spans;
        return b;
    }

    // Interior knots from the knot variables: piece durations 1, u_1, ..., normalized.
    Eigen::VectorXd breaks_of(const double* u) const {
        Eigen::VectorXd b(num_knots_);
        double sum = 1.0;
        for (int i = 0; i < num_knots_; ++i) sum += u[i];
        double at = 1.0;
        for (int i = 0; i < num_knots_; ++i) {
            b(i) = at / sum;
            at += u[i];
        }
        return b;
    }

    void collect_pieces() {
        if (num_knots_ > 0) {  // the position's pieces; the yaw piece of each point is looked up
            for (int i = 0; i < ev_->position().num_pieces(); ++i)
                pieces_.push_back({i, 0, ev_->position().breaks()(i), ev_->position().breaks()(i + 1)});
            return;
        }
        const Eigen::VectorXd rb = ev_->position().breaks(), yb = ev_->yaw().breaks();
        constexpr double kSliver = 1e-12;
        int i = 0, j = 0;
        double a = 0.0;
        while (i < ev_->position().num_pieces() && j < ev_->yaw().num_pieces()) {
            const double b = std::min(rb(i + 1), yb(j + 1));
            if (b - a > kSliver) pieces_.push_back({i, j, a, std::min(b, 1.0)});
            if (rb(i + 1) <= b + kSliver) ++i;
            if (yb(j + 1) <= b + kSliver) ++j;
            a = std::max(a, b);
        }
    }

    double side(double w, bool upper) const {
        const double b = upper ? v_.rotor_speed_max : v_.rotor_speed_min;
        return upper ? (signed_square(w) - b * b) / (b * b) : (b * b - signed_square(w)) / (b * b);
    }

    // The four values of every grid point (only the active ones unless `all`); `all` also
    // updates which points are active. One value per rotor, the larger of its two sides:
    // the sides only trade places mid-range, where both are far inside their bounds, so
    // the value is smooth wherever it can be active, with half the constraints (SLSQP's
    // subproblem, not the flatness map, is the larger cost).
    void evaluate(double* c, bool all) {
        ++counters_.durations;
        // Where each point to evaluate lies, then the rotor speeds of two points per pass of
        // the flatness map (attitude_jet.hpp), then the values.
        points_.clear();
        for (size_t q = 0; q < grid_.size(); ++q) {
            if (!all && !active_[q]) continue;
            const Piece& piece = pieces_[static_cast<size_t>(grid_[q].piece)];
            int ky = piece.ky;
            double t = grid_[q].s * T_;
            if (num_knots_ > 0) {  // the piece moves with the knots; its end points stay on it
                const Eigen::VectorXd& breaks = ev_->position().breaks();
                const double a = breaks(piece.kr), b = breaks(piece.kr + 1), f = grid_[q].fraction;
                t = f >= 1.0 ? b : a + f * (b - a);
                const double side_of_break = (f >= 1.0 ? -1e-12 : 1e-12) * T_;
                ky = ev_->yaw().piece_index(std::clamp(t + side_of_break, 0.0, T_));
            }
            points_.push_back({q, piece.kr, ky, t, Eigen::Vector4d::Zero()});
        }
        for (size_t i = 0; i < points_.size(); i += 2) {
            EvaluatedPoint& a = points_[i];
            if (i + 1 == points_.size()) {
                a.w = rotor_speeds_on_pieces(ev_->position(), a.kr, ev_->yaw(), a.ky, a.t, v_);
                break;
            }
            EvaluatedPoint& b = points_[i + 1];
            rotor_speeds_on_pieces_pair(ev_->position(), a.kr, b.kr, ev_->yaw(), a.ky, b.ky, a.t, b.t, v_, a.w, b.w);
        }
        counters_.rotor_speeds += static_cast<int>(points_.size());
        for (const EvaluatedPoint& p : points_) {
            double largest = -std::numeric_limits<double>::infinity();
            const size_t at = p.q * static_cast<size_t>(stride_);
            for (int rotor = 0; rotor < 4; ++rotor) {
                const double x = std::max(side(p.w(rotor), true), side(p.w(rotor), false));
                c[at + static_cast<size_t>(rotor)] = x;
                largest = std::max(largest, x);
            }
            bool rate_active = false;
            if (stride_ == 8) {  // |dw_i/dt| / bound - 1 by a central difference on these pieces
                const double h = kRateStep * (ev_->position().breaks()(p.kr + 1) - ev_->position().breaks()(p.kr));
                counters_.rotor_speeds += 2;
                const Eigen::Vector4d rate =
                    (rotor_speeds_on_pieces(ev_->position(), p.kr, ev_->yaw(), p.ky, p.t + h, v_) -
                     rotor_speeds_on_pieces(ev_->position(), p.kr, ev_->yaw(), p.ky, p.t - h, v_)) / (2.0 * h);
                for (int rotor = 0; rotor < 4; ++rotor) {
                    const double x = std::abs(rate(rotor)) / rate_bound_ - 1.0;
                    c[at + 4 + static_cast<size_t>(rotor)] = std::isnan(x) ? 1.0 : x;
                    rate_active = rate_active || x > kRateInactive;
                }
            }
            if (all) active_[p.q] = largest > kInactive || rate_active;
        }
        if (end_constraints_ > 0) end_jumps(c + grid_.size() * static_cast<size_t>(stride_));
    }

    // |omega_dot(0+) - omega_dot(start)| / bound - 1 and the same at T (a singular end: 1).
    void end_jumps(double* c) {
        counters_.rotor_speeds += 2;
        const PiecewisePolynomial& r = ev_->position();
        const PiecewisePolynomial& y = ev_->yaw();
        const auto jump = [&](int kr, int ky, double t, const Eigen::Vector3d& target) {
            try {
                const double x = (flat_to_full_state(flat_state_on_pieces(r, kr, y, ky, t), v_).omega_dot - target).norm() /
                                     jump_bound_ - 1.0;
                return std::isfinite(x) ? x : 1.0;
            } catch (const SingularConfiguration&) {
                return 1.0;
            }
        };
        c[0] = jump(0, 0, 0.0, start_omega_dot_);
        c[1] = jump(r.num_pieces() - 1, y.num_pieces() - 1, T_, goal_omega_dot_);
    }

    // Whether variable j moves the curves on grid point q's piece: a control point of a
    // degree-p spline only moves the p + 1 spans it supports (T moves all of them).
    bool supports(int j, size_t q) const {
        if (j >= num_offsets_) return true;  // the knots and T move every piece
        const Piece& piece = pieces_[static_cast<size_t>(grid_[q].piece)];
        if (j < position_values_) {
            const int point = j / 3 + shape_.position_end_conditions();  // the free points follow the fixed ones
            return piece.kr >= point - shape_.position_degree() && piece.kr <= point;
        }
        if (num_knots_ > 0) return true;  // the yaw piece of a point is not fixed
        const int point = j - position_values_ + shape_.yaw_end_conditions();
        return piece.ky >= point - shape_.yaw_degree() && piece.ky <= point;
    }

    void gradient(const double* z, const double* c, double* grad) {
        const int n = num_variables(), m = num_constraints();
        std::vector<double> shifted(z, z + n), moved(static_cast<size_t>(m), 0.0);
        std::vector<bool> active = active_;
        for (int j = 0; j < n; ++j) {
            const double h = 1e-6 * std::max(1.0, std::abs(z[j]));
            shifted[j] = z[j] + h;
            set(shifted.data());
            for (size_t q = 0; q < grid_.size(); ++q) active_[q] = active[q] && supports(j, q);
            evaluate(moved.data(), false);
            // Point by point (no index division in this loop of m x n entries), then the
            // constraints after the grid's.
            const size_t stride = static_cast<size_t>(stride_), on_grid = grid_.size() * stride;
            for (size_t q = 0; q < grid_.size(); ++q) {
                const bool on = active_[q];
                for (size_t i = q * stride; i < (q + 1) * stride; ++i)
                    grad[i * static_cast<size_t>(n) + static_cast<size_t>(j)] = on ? (moved[i] - (c[i] - kMargin)) / h
                                                                                 : 0.0;
            }
            for (size_t i = on_grid; i < static_cast<size_t>(m); ++i)
                grad[i * static_cast<size_t>(n) + static_cast<size_t>(j)] = (moved[i] - (c[i] - kMargin)) / h;
            shifted[j] = z[j];
        }
        active_ = active;
        set(z);
    }

    TransferEnds ends_;
    TransferShape shape_;  // counts and, with free knots, the current knots
    std::optional<TransferEvaluator> ev_;
    const VehicleParams& v_;
    Counters& counters_;
    double T0_, T_ = 1.0;
    double rate_bound_;  // rad/s^2, TransferOptions::max_rotor_acceleration (inf: off)
    int stride_;         // constraints per grid point
    double jump_bound_;  // rad/s^2, TransferOptions::max_end_angular_acceleration_jump (inf: off)
    int end_constraints_;  // 2 with that bound (after the grid's), else 0
    Eigen::Vector3d start_omega_dot_ = Eigen::Vector3d::Zero(), goal_omega_dot_ = Eigen::Vector3d::Zero();
    int num_offsets_, position_values_, num_knots_;
    std::vector<Piece> pieces_;
    std::vector<GridPoint> grid_;
    std::vector<bool> active_;
    std::vector<double> scale_, offsets_;
    // A grid point of the current evaluation: where it lies and its rotor speeds.
    struct EvaluatedPoint {
        size_t q;
        int kr, ky;
        double t;
        Eigen::Vector4d w;
    };
    std::vector<EvaluatedPoint> points_;  // reused: no allocation per evaluation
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
        if (r.feasible && within_envelope(trajectory, v, o, &counters.rotor_speeds, &ev.ends()))
            return ShapedTransfer{shape, std::move(trajectory), r};
    }
    return std::nullopt;
}

}  // namespace

TransferShape fitted_shape(const TransferEnds& ends, const TransferTrajectory& from, TransferShape shape) {
    const double T = from.duration();
    const int free_r = shape.free_position_points();
    const int free_y = shape.free_yaw_points();
    shape.position_offsets = Eigen::Matrix3Xd::Zero(3, free_r);
    shape.yaw_offsets = Eigen::VectorXd::Zero(free_y);
    TransferEvaluator reference(ends, shape);  // zero offsets: the reference points
    reference.set_duration(T);
    const auto [position, yaw] = reference.splines();
    const auto fit = [&](const BSpline& spline, int degree, int c, int free, const Eigen::VectorXd& breaks,
                         auto&& value) -> Eigen::MatrixXd {
        if (free == 0) return Eigen::MatrixXd(spline.dimension(), 0);
        const int n = spline.num_control_points(), samples = 20 * n + 1;
        const BSplineBasis basis(degree, n, 1.0, breaks);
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
    shape.position_offsets = fit(position, shape.position_degree(), shape.position_end_conditions(), free_r, shape.position_breaks,
                                 [&](double t) -> Eigen::VectorXd {
        return from.position_polynomial().evaluate(std::min(t, from.duration()));
    });
    shape.yaw_offsets = fit(yaw, shape.yaw_degree(), shape.yaw_end_conditions(), free_y, Eigen::VectorXd(), [&](double t) -> Eigen::VectorXd {
        return from.yaw_polynomial().evaluate(std::min(t, from.duration()));
    }).transpose();
    return shape;
}

std::optional<ShapedTransfer> gradient_shape_search(const TransferEnds& ends, const TransferShape& initial,
                                                    double initial_duration, const VehicleParams& v,
                                                    const TransferOptions& o, Counters& counters, bool free_knots) {
    ShapeProblem problem(ends, initial, initial_duration, v, o.search_samples_per_piece, free_knots,
                         o.max_rotor_acceleration, o.max_end_angular_acceleration_jump, counters);
    const int n = problem.num_variables();
    std::vector<double> z(n, 0.0), lower(n), upper(n);
    int k = 0;
    for (int j = 0; j < initial.position_offsets.cols(); ++j)
        for (int d = 0; d < 3; ++d, ++k) z[k] = initial.position_offsets(d, j) / problem.scale(k);
    for (int j = 0; j < initial.yaw_offsets.size(); ++j, ++k) z[k] = initial.yaw_offsets(j) / problem.scale(k);
    for (int i = 0; i < problem.first_knot(); ++i) lower[i] = z[i] - 50.0, upper[i] = z[i] + 50.0;
    const std::vector<double> u = ShapeProblem::knot_variables(problem.shape().position_breaks);
    for (int i = 0; i < problem.num_knots(); ++i, ++k) {
        // A piece between a tenth and ten times the first's: no piece vanishes.
        z[k] = u[static_cast<size_t>(i)];
        lower[k] = 0.1;
        upper[k] = 10.0;
    }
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
    problem.set_shape_only(best.data());
    TransferShape shape = initial;
    shape.position_breaks = problem.shape().position_breaks;
    k = 0;
    for (int j = 0; j < shape.position_offsets.cols(); ++j)
        for (int d = 0; d < 3; ++d, ++k) shape.position_offsets(d, j) = best[k] * problem.scale(k);
    for (int j = 0; j < shape.yaw_offsets.size(); ++j, ++k) shape.yaw_offsets(j) = best[k] * problem.scale(k);
    return certified_minimum(problem.evaluator(), shape, best[n - 1] * problem.scale(n - 1), v, o, counters);
}

}  // namespace aerograsp::detail
