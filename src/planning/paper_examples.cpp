// The paper's two scenarios (see paper_examples.hpp).
#include "aerograsp/planning/paper_examples.hpp"

#include <cmath>

namespace aerograsp {

GraspProblem paper_example_a() {
    GraspProblem p;
    p.start.position = {0.0, 4.0, 3.0};
    p.start.yaw = -0.75 * M_PI;
    p.goal.position = {0.0, -4.0, 3.0};
    p.goal.yaw = -0.75 * M_PI;
    p.target.position = {0.0, 0.0, 0.478};
    p.target.velocity = {0.0, 1.0, 0.0};
    return p;
}

GraspProblem paper_example_b() {
    GraspProblem p = paper_example_a();
    p.start.position = {-1.0, 4.0, 3.0};
    p.start.yaw = 0.0;
    p.goal.position = {3.0, -4.0, 3.0};
    p.goal.yaw = 0.5 * M_PI;
    return p;
}

}  // namespace aerograsp
