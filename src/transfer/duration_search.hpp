// Internal to Algorithm 2 (not installed): the minimum duration of one transfer shape
// (transfer.hpp, plan_transfer steps 2-4): a geometric scan for the first feasible T, then
// NLopt SLSQP on the constraints of eq. (17) inside the bracket, evaluated on the rotor-
// speed extrema that decide them, and a full check (the certification) to confirm.
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include <nlopt.h>

#include "aerograsp/model/envelope_check.hpp"
#include "aerograsp/model/feasibility.hpp"
#include "aerograsp/transfer/transfer.hpp"
#include "transfer/transfer_evaluator.hpp"

namespace aerograsp::detail {

struct Counters {
    int durations = 0;
    int rotor_speeds = 0;
};

struct MinimumDuration {
    bool found = false;
    double duration = 0.0;
    // False when `duration` is only a lower bound (minimum_near_tracked: the seeded extrema's
    // boundary, more than 1 % above its reference, not confirmed by a full check).
    bool proven = true;
    int scanned = 0;
    // The trajectory of `duration` and its report, when the check that confirmed it was
    // already the certification (exact extrema at feasibility.samples_per_piece).
    std::optional<TransferTrajectory> certified;
    FeasibilityReport certified_report;
    // The smallest violation the scan met (> 0), a measure of how far from feasible.
    double least_violation = std::numeric_limits<double>::infinity();
    // What the last failed check of the scan violated ("rotor speeds" or a limit's key).
    std::string binding;
};

// Whether a finished trajectory stays inside o.envelope (true without one): the
// certification's half for the envelope, at o.feasibility's density with exact extrema.
// `ends`: the boundary states, needed by o.max_end_angular_acceleration_jump (a finite bound
// without them is a logic error).
bool within_envelope(const TransferTrajectory& trajectory, const VehicleParams& v, const TransferOptions& o,
                     int* evaluations = nullptr, const TransferEnds* ends = nullptr);

// The envelope options of a transfer search's checks (`samples_per_piece`, stop at the
// first violation) and of its certification (exact: o.feasibility's density).
EnvelopeOptions envelope_options(const TransferOptions& o, int samples_per_piece, bool exact);

// An extremum of one side of Constraint 2 that the refinement follows as T changes; its
// time is kept normalized (s = t / T), where the knots, hence the pieces, stay put.
struct TrackedExtremum {
    RotorSpeedExtremum at;  // at.time in normalized time
    bool upper;             // w_max side (a maximum) or w_min side (a minimum)
    double value = 0.0;     // its constraint value (side_value) when last evaluated
};

// The two constraints of eq. (17) at one T, from the tracked extrema only.
struct SideValues {
    double upper = -1.0, lower = -1.0;  // c_up, c_lo (see side_value)
    int upper_index = -1, lower_index = -1;
    bool violated() const { return upper > 0.0 || lower > 0.0; }
};

class DurationSearch {
public:
    // `samples_per_piece`: density of the search's checks (0: o.search_samples_per_piece).
    // `certify`: confirm the refined minimum with the certification itself (exact
    // extrema at o.feasibility's density, on the trajectory object that is returned), so
    // that the answer needs no second check; a shape search's inner minima skip it.
    DurationSearch(TransferEvaluator& ev, const VehicleParams& v, const TransferOptions& o, Counters& counters,
                   int samples_per_piece = 0, bool certify = false)
        : ev_(ev), v_(v), o_(o), counters_(counters), certify_(certify) {
        fast_ = o.feasibility;
        fast_.samples_per_piece = samples_per_piece > 0 ? samples_per_piece : o.search_samples_per_piece;
        fast_.stop_at_first_violation = true;
        fast_.exact_range = false;
        // Locating an extremum to 1e-4 of a piece moves its value by ~1e-8 of its
        // curvature scale: ample inside a search whose answer is certified afterwards.
        fast_.refine_time_tolerance = std::max(o.feasibility.refine_time_tolerance, 1e-4);
        exact_ = o.feasibility;
        exact_.stop_at_first_violation = true;  // a completed check still has the exact range
        exact_.exact_range = true;
        envelope_fast_ = envelope_options(o, fast_.samples_per_piece, false);
        envelope_exact_ = envelope_options(o, o.feasibility.samples_per_piece, true);
    }

    /// The scan from duration_min up (plan_transfer's step 2), then the refinement.
    MinimumDuration minimum();
    /// A local minimum near `reference`: steps of sqrt(grid_ratio) down from it while
    /// feasible, or up while not, then the refinement. For the shape search, whose
    /// objective changes little between nearby shapes and is certified afterwards.
    MinimumDuration minimum_near(double reference);
    /// As minimum_near, for a shape close to the one whose search left `seed` (the extrema it
    /// tracked; same knots): those extrema, followed on this shape, bracket the minimum in
    /// small steps from `reference` (a violation they find is real, so the lower end is
    /// proven) and the refinement runs in that bracket; only its candidate gets a full check
    /// (minimum_near's scan makes two or more). The answer is proven as minimum_near's: a
    /// full check passed at it, and a real violation within duration_tolerance below it.
    /// Except when the tracked extrema's boundary is more than 1 % above `reference`: that
    /// boundary is then returned unconfirmed (`proven` false), a lower bound of the minimum
    /// up to the tolerance (the extrema it missed can only make T longer), so the shape is
    /// not better than the reference's. Falls back to minimum_near when the seeded extrema
    /// do not bracket the minimum.
    MinimumDuration minimum_near_tracked(double reference, const std::vector<TrackedExtremum>& seed);
    /// The extrema this search followed (a seed for the next shape's search).
    const std::vector<TrackedExtremum>& tracked() const { return tracked_; }

private:
    bool reachable(double T) const;
    bool outside_envelope(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                          const EnvelopeOptions& eo, FeasibilityReport* report);
    bool envelope_violated(const EnvelopeReport& e, std::string binding, FeasibilityReport* report);
    FeasibilityReport check(double T);
    FeasibilityReport counted(FeasibilityReport r, double T);
    MinimumDuration& finish(MinimumDuration& out, double lo, const FeasibilityReport& failed, double hi,
                            const FeasibilityReport& passed);
    FeasibilityReport confirm(double T);
    void track(const FeasibilityReport& r, double T, bool both_sides);
    SideValues local_values(double T);
    SideValues classify(double T);  // local_values, and the bracket updated with its verdict
    double secant_start();
    void local_slopes(double T, const SideValues& c, double* grad);
    void fill_speeds(RotorSpeedExtremum* points, size_t n, double scale) const;
    double refine(double lo, double hi);
    void bisect();
    void narrow();
    void narrow_secant(double at_lo, double at_hi);
    bool tracked_bracket(double reference, double* at_lo, double* at_hi);
    bool tracked_step_up(double T, double at, double* at_lo, double* at_hi);
    void run_slsqp();
    double side_value(const RotorSpeedExtremum& e, bool upper) const;
    static double objective(unsigned, const double* x, double* grad, void*);
    static void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data);

    TransferEvaluator& ev_;
    const VehicleParams& v_;
    const TransferOptions& o_;
    Counters& counters_;
    bool certify_;
    FeasibilityOptions fast_, exact_;
    EnvelopeOptions envelope_fast_, envelope_exact_;
    // Whether the last full check failed on the envelope (not tracked by the refinement:
    // the bracket is then closed by full checks), and the limit it violated.
    bool envelope_failed_ = false;
    std::string envelope_binding_;
    std::optional<TransferTrajectory> certified_;  // the last trajectory that passed confirm()
    FeasibilityReport certified_report_;
    std::vector<TrackedExtremum> tracked_;
    double local_T_ = -1.0;    // T of the last local_values, and its result
    SideValues local_;
    double hint_ = -1.0;       // normalized time of the last worst point
    double best_ = 0.0;        // smallest T that passed a full check
    double candidate_ = 0.0;   // smallest T the tracked extrema call feasible
    double infeasible_ = 0.0;  // largest T below the others proven infeasible
};

}  // namespace aerograsp::detail
