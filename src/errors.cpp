#include "aerograsp/errors.hpp"

#include <cmath>
#include <sstream>

namespace aerograsp {

void require_finite(double value, const std::string& field) {
    if (!std::isfinite(value)) {
        std::ostringstream msg;
        msg << "must be a finite number, got " << value;
        throw InvalidParameter(field, msg.str());
    }
}

std::string describe_value(double value) {
    std::ostringstream s;
    s << value;
    return s.str();
}

}  // namespace aerograsp
