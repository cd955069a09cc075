// Python exception classes for the typed errors of errors.hpp, and their translation.
//
//   AerograspError(Exception)
//   ├── InvalidParameterError(AerograspError, ValueError)   .field names the bad input
//   ├── SingularConfigurationError(AerograspError, ValueError)
//   └── InfeasibleError(AerograspError)
//
// The classes are plain Python classes (two bases each, which py::exception cannot make),
// defined once at import and kept alive for the life of the process.
#include "aerograsp/errors.hpp"

#include <utility>

#include <pybind11/eval.h>

#include "bindings.hpp"

namespace py = pybind11;

namespace {

constexpr const char* kErrorClasses = R"(
class AerograspError(Exception):
    """Base of every error raised by aerograsp."""
    __module__ = "aerograsp"


class InvalidParameterError(AerograspError, ValueError):
    """A parameter or input is outside its admissible set (NaN, negative mass, ...).

    ``field`` names the offending field, e.g. ``"vehicle.mass"``; the message starts
    with it: ``"vehicle.mass: must be positive"``.
    """
    __module__ = "aerograsp"

    def __init__(self, message, field=None):
        super().__init__(message)
        self.field = field


class SingularConfigurationError(AerograspError, ValueError):
    """The configuration is singular (zero thrust, undefined yaw, ...): no unique answer."""
    __module__ = "aerograsp"


class InfeasibleError(AerograspError):
    """A well-formed request that no trajectory can satisfy (rotor bounds, timing, ...)."""
    __module__ = "aerograsp"
)";

struct ErrorClasses {
    py::object base, invalid, singular, infeasible;
};

// Never destroyed: the translator may run until the interpreter is gone.
ErrorClasses* error_classes = nullptr;

// Sets the Python error to the instance cls(args...); a failure to build it becomes the error.
template <class... Args>
void set_error(const py::object& cls, Args&&... args) {
    try {
        const py::object instance = cls(std::forward<Args>(args)...);
        PyErr_SetObject(cls.ptr(), instance.ptr());
    } catch (py::error_already_set& failure) {
        failure.restore();
    }
}

}  // namespace

void bind_errors(py::module_& m) {
    py::dict scope;
    scope["__builtins__"] = py::module_::import("builtins");
    scope["__name__"] = m.attr("__name__");
    py::exec(kErrorClasses, scope);

    error_classes = new ErrorClasses{scope["AerograspError"], scope["InvalidParameterError"],
                                     scope["SingularConfigurationError"], scope["InfeasibleError"]};
    m.attr("AerograspError") = error_classes->base;
    m.attr("InvalidParameterError") = error_classes->invalid;
    m.attr("SingularConfigurationError") = error_classes->singular;
    m.attr("InfeasibleError") = error_classes->infeasible;

    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const aerograsp::InvalidParameter& e) {
            set_error(error_classes->invalid, e.what(), e.field());
        } catch (const aerograsp::SingularConfiguration& e) {
            set_error(error_classes->singular, e.what());
        } catch (const aerograsp::Infeasible& e) {
            set_error(error_classes->infeasible, e.what());
        } catch (const aerograsp::Error& e) {
            set_error(error_classes->base, e.what());
        }
    });

    m.def("require_finite", &aerograsp::require_finite, py::arg("value"), py::arg("field"),
          "Raise InvalidParameterError (naming `field`) unless `value` is finite.");
}
