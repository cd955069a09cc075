// Uses the installed aerograsp library: the default vehicle, its allocation matrix and the
// flatness map at hover. Exits non-zero when anything is off.
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

#include <aerograsp/errors.hpp>
#include <aerograsp/model/flatness.hpp>
#include <aerograsp/model/vehicle.hpp>

int main() {
    const aerograsp::VehicleParams vehicle = aerograsp::default_vehicle();
    vehicle.validate();

    const Eigen::Matrix4d A = aerograsp::allocation_matrix(vehicle);
    const Eigen::FullPivLU<Eigen::Matrix4d> lu(A);
    if (!lu.isInvertible()) {
        std::fprintf(stderr, "allocation matrix is singular\n");
        return 1;
    }

    const double hover = vehicle.hover_rotor_speed();
    const double expected = std::sqrt(vehicle.mass * vehicle.gravity / (4.0 * vehicle.k_f));
    aerograsp::FlatState sigma;  // at rest: hovering
    const aerograsp::FullState state = aerograsp::flat_to_full_state(sigma, vehicle);
    const double thrust_error = std::abs(state.thrust - vehicle.mass * vehicle.gravity);
    const double speed_error = (state.rotor_speeds.array() - expected).abs().maxCoeff();
    if (std::abs(hover - expected) > 1e-9 * expected || thrust_error > 1e-9 || speed_error > 1e-6) {
        std::fprintf(stderr, "hover mismatch: %g vs %g rad/s, thrust error %g N\n", hover, expected,
                     thrust_error);
        return 1;
    }

    try {
        aerograsp::require_finite(std::nan(""), "consumer.value");
        std::fprintf(stderr, "require_finite accepted NaN\n");
        return 1;
    } catch (const aerograsp::InvalidParameter& e) {
        if (e.field() != "consumer.value") return 1;
    }

    std::printf("aerograsp consumer: ok (det A = %.3g, hover rotor speed %.2f rad/s)\n",
                A.determinant(), hover);
    return 0;
}
