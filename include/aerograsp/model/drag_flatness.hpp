// Differential flatness of a quadrotor subject to linear rotor drag (Faessler, Franchi and
// Scaramuzza, "Differential flatness of quadrotor dynamics subject to rotor drag for
// accurate tracking of high-speed trajectories", RA-L 2018): the drag acceleration is
// -R D R^T v with D = diag(d_x, d_y, d_z) (1/s) in the body frame, so that
//     m r'' = -m g e3 + u1 z_B - m R D R^T r'.
#pragma once

#include <Eigen/Dense>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// Flatness map sigma -> (state, inputs) of the vehicle with drag coefficients `drag`
/// (d_x, d_y, d_z >= 0, 1/s). The attitude and thrust follow Faessler et al. (eq. (20)-(26)
/// of the paper): x_B = y_C x alpha / |.|, y_B = beta x x_B / |.|, z_B = x_B x y_B with
/// alpha = r'' + g e3 + d_x r', beta = r'' + g e3 + d_y r', u1 = m z_B . (r'' + g e3 + d_z r').
/// The body rates and angular acceleration are the first and second central differences
/// (step 1 ms) of that attitude along the flat trajectory's Taylor expansion at t (exact up
/// to the snap, so the differences carry errors of order h^2 only). drag = 0 is
/// flat_to_full_state. Throws SingularConfiguration as flat_to_full_state does, and
/// InvalidParameter ("drag") on a negative or non-finite coefficient.
FullState flat_to_full_state_with_drag(const FlatState& sigma, const VehicleParams& v, const Eigen::Vector3d& drag);

/// The attitude of the map above alone (no derivatives).
Eigen::Matrix3d drag_attitude(const FlatState& sigma, const VehicleParams& v, const Eigen::Vector3d& drag);

}  // namespace aerograsp
