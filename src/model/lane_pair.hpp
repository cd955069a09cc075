// Internal to the model layer (not installed): two independent doubles in one SSE2 register,
// a scalar type for attitude_jet.hpp that evaluates the flatness map at two flat states at
// once. The map is a chain of square roots and divisions, each waiting for the one before
// (about 97 ns of latency against 67 ns per call when calls overlap on their own); two
// states in the two lanes share every instruction. Every operation is the IEEE operation
// of each lane (packed add, multiply, divide, square root; sin and cos lane by lane), in the
// order the scalar code uses, so each lane's result is the scalar map's, bit for bit.
#pragma once

#include <cmath>

#include <Eigen/Dense>

namespace aerograsp::detail {

struct LanePair {
    Eigen::Array2d x;

    LanePair() = default;
    LanePair(double both) : x(both, both) {}  // NOLINT(google-explicit-constructor): literals in the map
    LanePair(double a, double b) : x(a, b) {}
    explicit LanePair(const Eigen::Array2d& lanes) : x(lanes) {}

    LanePair operator-() const { return LanePair(Eigen::Array2d(-x)); }
    LanePair& operator+=(const LanePair& o) { x += o.x; return *this; }
    LanePair& operator-=(const LanePair& o) { x -= o.x; return *this; }
    LanePair& operator*=(const LanePair& o) { x *= o.x; return *this; }
    LanePair& operator/=(const LanePair& o) { x /= o.x; return *this; }
};

inline LanePair operator+(const LanePair& a, const LanePair& b) { return LanePair(Eigen::Array2d(a.x + b.x)); }
inline LanePair operator-(const LanePair& a, const LanePair& b) { return LanePair(Eigen::Array2d(a.x - b.x)); }
inline LanePair operator*(const LanePair& a, const LanePair& b) { return LanePair(Eigen::Array2d(a.x * b.x)); }
inline LanePair operator/(const LanePair& a, const LanePair& b) { return LanePair(Eigen::Array2d(a.x / b.x)); }
inline LanePair operator*(double a, const LanePair& b) { return LanePair(Eigen::Array2d(a * b.x)); }
inline LanePair operator*(const LanePair& a, double b) { return LanePair(Eigen::Array2d(a.x * b)); }
inline LanePair operator/(double a, const LanePair& b) { return LanePair(Eigen::Array2d(a / b.x)); }
inline LanePair operator+(const LanePair& a, double b) { return LanePair(Eigen::Array2d(a.x + b)); }
inline LanePair operator+(double a, const LanePair& b) { return LanePair(Eigen::Array2d(a + b.x)); }
inline LanePair operator-(const LanePair& a, double b) { return LanePair(Eigen::Array2d(a.x - b)); }
inline LanePair operator-(double a, const LanePair& b) { return LanePair(Eigen::Array2d(a - b.x)); }

inline LanePair sqrt(const LanePair& a) { return LanePair(Eigen::Array2d(a.x.sqrt())); }
inline LanePair sin(const LanePair& a) { return {std::sin(a.x(0)), std::sin(a.x(1))}; }
inline LanePair cos(const LanePair& a) { return {std::cos(a.x(0)), std::cos(a.x(1))}; }
inline LanePair abs(const LanePair& a) { return LanePair(Eigen::Array2d(a.x.abs())); }

/// The smaller lane, NaN when either is: a threshold test of attitude_jet, !(value > bound),
/// passes only when both lanes pass it (no call to libm's fmin, which would drop a NaN).
inline double scalar_value(const LanePair& a) {
    const double x0 = a.x(0), x1 = a.x(1);
    if (x0 != x0 || x1 != x1) return x0 + x1;  // NaN
    return x0 < x1 ? x0 : x1;
}

}  // namespace aerograsp::detail

namespace Eigen {

template <>
struct NumTraits<aerograsp::detail::LanePair> : NumTraits<double> {
    using Real = aerograsp::detail::LanePair;
    using NonInteger = aerograsp::detail::LanePair;
    using Nested = aerograsp::detail::LanePair;
    using Literal = double;
    enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 1, AddCost = 1, MulCost = 1 };
};

template <typename BinaryOp>
struct ScalarBinaryOpTraits<aerograsp::detail::LanePair, double, BinaryOp> {
    using ReturnType = aerograsp::detail::LanePair;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, aerograsp::detail::LanePair, BinaryOp> {
    using ReturnType = aerograsp::detail::LanePair;
};

}  // namespace Eigen
