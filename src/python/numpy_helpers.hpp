// Shape and value checks for the vectorised (numpy) functions of the bindings.
// Every failure is an aerograsp::InvalidParameter naming the argument, so Python sees an
// InvalidParameterError (a ValueError) whose .field is the argument's name.
#pragma once

#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "aerograsp/errors.hpp"

namespace aerograsp::python {

/// A C-contiguous float64 array; lists and integer arrays are converted on the way in.
using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

inline std::string shape_string(const DoubleArray& a) {
    std::string s = "(";
    for (pybind11::ssize_t d = 0; d < a.ndim(); ++d) {
        if (d > 0) s += ", ";
        s += std::to_string(a.shape(d));
    }
    return s + (a.ndim() == 1 ? ",)" : ")");
}

/// Checks that `a` has shape (rows, cols), or (rows,) when cols == 0; rows < 0 accepts any
/// number of rows. Returns the number of rows.
inline pybind11::ssize_t check_shape(const DoubleArray& a, const char* name, pybind11::ssize_t rows,
                                     pybind11::ssize_t cols) {
    const bool ok = cols == 0 ? a.ndim() == 1 : (a.ndim() == 2 && a.shape(1) == cols);
    const bool rows_ok = ok && (rows < 0 || a.shape(0) == rows);
    if (!rows_ok) {
        const std::string n = rows < 0 ? "N" : std::to_string(rows);
        const std::string expected = cols == 0 ? "(" + n + ",)" : "(" + n + ", " + std::to_string(cols) + ")";
        throw InvalidParameter(name, "expected shape " + expected + ", got " + shape_string(a));
    }
    return a.shape(0);
}

/// Checks that every entry of `a` is finite.
inline void check_finite(const DoubleArray& a, const char* name) {
    const double* data = a.data();
    for (pybind11::ssize_t i = 0; i < a.size(); ++i) {
        if (!std::isfinite(data[i])) {
            const pybind11::ssize_t row = a.ndim() >= 2 ? i / a.shape(1) : i;
            throw InvalidParameter(name, "non-finite value in row " + std::to_string(row));
        }
    }
}

/// A new uninitialised C-contiguous float64 array of the given shape.
inline pybind11::array_t<double> new_array(std::initializer_list<pybind11::ssize_t> shape) {
    return pybind11::array_t<double>(std::vector<pybind11::ssize_t>(shape));
}

}  // namespace aerograsp::python
