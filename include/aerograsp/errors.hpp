// Typed errors of the aerograsp core.
//
// Every failure that a caller can cause is reported with one of these types, so that
// callers (and the Python bindings, which map them onto ValueError subclasses) can tell
// bad input from a singular geometry or an infeasible request.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace aerograsp {

/// Base of every error thrown by the library.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A parameter or input value is out of its admissible set (NaN, negative mass, ...).
/// `field()` names the offending field, e.g. "vehicle.mass" or "gripper.beta".
class InvalidParameter : public Error {
public:
    InvalidParameter(std::string field, const std::string& what)
        : Error(field + ": " + what), field_(std::move(field)) {}
    const std::string& field() const noexcept { return field_; }

private:
    std::string field_;
};

/// The requested configuration is singular (zero thrust, yaw undefined, ...): the map
/// asked for has no unique answer there. Raised instead of ever returning NaN.
class SingularConfiguration : public Error {
public:
    using Error::Error;
};

/// A well-formed request that no trajectory can satisfy (rotor bounds, timing, ...).
class Infeasible : public Error {
public:
    using Error::Error;
};

/// Throws InvalidParameter unless `value` is finite.
void require_finite(double value, const std::string& field);

/// `value` as error messages print it (the default stream form: 0.5, 1e+09, nan, inf).
std::string describe_value(double value);

}  // namespace aerograsp
