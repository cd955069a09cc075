// The two scenarios of the paper's Sec. V (Fig. 6 and 7), as problems for plan_grasp.
//
// The paper prints the boundary states and the target but not its vehicle or gripper; these
// take the library's defaults (default_vehicle(), GripperParams{}), the choice that
// examples/paper_a.yaml and paper_b.yaml explain. tests/python/test_examples.py checks that
// those files load to exactly these problems.
#pragma once

#include "aerograsp/planning/planner.hpp"

namespace aerograsp {

/// Fig. 6: hover at (0, 4, 3) m -> hover at (0, -4, 3) m, yaw -3 pi/4 at both ends; target
/// at (0, 0, 0.478) m moving along +y at 1 m/s, free timing; grasp.
GraspProblem paper_example_a();

/// Fig. 7: hover at (-1, 4, 3) m, yaw 0 -> hover at (3, -4, 3) m, yaw pi/2; the target of (a).
GraspProblem paper_example_b();

}  // namespace aerograsp
