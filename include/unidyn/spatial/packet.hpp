#pragma once
/// Packet4: four doubles that are one scalar to the algorithms, each lane a state of its own — the scalar type of
/// the batch API (algorithm/batch.hpp): a Model<Packet4> (Model::cast) and a Data<Packet4> run ABA, RNEA or CRBA on
/// four states in one pass, every arithmetic operation of the recursion one four-wide instruction (AVX), where the
/// single-state code leaves most of its three-wide algebra in scalar instructions.
///
/// Held as a GCC/Clang vector (vector_size 32): the compiler maps its operators onto vector instructions directly,
/// where a struct of four doubles and loops relies on the vectorizer finding every one. Without AVX the same code is
/// two SSE2 instructions per operation. Its alignment is a double's, so Eigen's dynamic storage (aligned to 16 bytes
/// without AVX) and std::vector hold it without over-aligned allocation; unaligned vector loads cost nothing extra
/// on aligned data.
///
/// Lanes never interact: comparisons are not defined (a branch on a value cannot take four ways), so the code a
/// Packet4 runs through is branch-free in its values, as ABA, RNEA and CRBA are. sin and cos go through the double
/// kernel (sincos.hpp), over a whole array of lanes at once where the recursions ask for many; sqrt lane by lane.

#include <cmath>
#include <cstddef>

#include "unidyn/spatial/exp_log.hpp"
#include "unidyn/spatial/sincos.hpp"
#include "unidyn/spatial/types.hpp"

// A 32-byte vector passed by value changes the ABI when AVX is off, which GCC notes (-Wpsabi) at every such
// function; all of them here are inline, so no call crosses a translation unit with another ABI.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace unidyn {

struct Packet4 {
  static constexpr int kLanes = 4;
  typedef double Vec __attribute__((vector_size(4 * sizeof(double)), aligned(alignof(double))));
  Vec v;

  Packet4() = default;
  Packet4(double x) : v{x, x, x, x} {}  // NOLINT: implicit, as the algorithms write S(0) and mix in doubles
  static Packet4 fromVec(const Vec& x) {
    Packet4 p;
    p.v = x;
    return p;
  }
  double operator[](int l) const { return v[l]; }
  double& lane(int l) { return reinterpret_cast<double*>(&v)[l]; }
  /// Lane 0: what an error message prints of a value (detail::valueAsDouble).
  double value() const { return v[0]; }

  Packet4& operator+=(const Packet4& o) { v += o.v; return *this; }
  Packet4& operator-=(const Packet4& o) { v -= o.v; return *this; }
  Packet4& operator*=(const Packet4& o) { v *= o.v; return *this; }
  Packet4& operator/=(const Packet4& o) { v /= o.v; return *this; }
};

inline Packet4 operator+(const Packet4& a, const Packet4& b) { return Packet4::fromVec(a.v + b.v); }
inline Packet4 operator-(const Packet4& a, const Packet4& b) { return Packet4::fromVec(a.v - b.v); }
inline Packet4 operator*(const Packet4& a, const Packet4& b) { return Packet4::fromVec(a.v * b.v); }
inline Packet4 operator/(const Packet4& a, const Packet4& b) { return Packet4::fromVec(a.v / b.v); }
inline Packet4 operator-(const Packet4& a) { return Packet4::fromVec(-a.v); }
inline Packet4 operator+(const Packet4& a) { return a; }
inline Packet4 operator+(const Packet4& a, double b) { return Packet4::fromVec(a.v + b); }
inline Packet4 operator+(double a, const Packet4& b) { return Packet4::fromVec(a + b.v); }
inline Packet4 operator-(const Packet4& a, double b) { return Packet4::fromVec(a.v - b); }
inline Packet4 operator-(double a, const Packet4& b) { return Packet4::fromVec(a - b.v); }
inline Packet4 operator*(const Packet4& a, double b) { return Packet4::fromVec(a.v * b); }
inline Packet4 operator*(double a, const Packet4& b) { return Packet4::fromVec(a * b.v); }
inline Packet4 operator/(const Packet4& a, double b) { return Packet4::fromVec(a.v / b); }
inline Packet4 operator/(double a, const Packet4& b) { return Packet4::fromVec(a / b.v); }

namespace detail {
// f of each lane (the functions of a double that Packet4 has: the vector extension has no sqrt or sin)
template <typename F>
Packet4 eachLane(const Packet4& x, F f) {
  Packet4 r;
  for (int l = 0; l < 4; ++l) r.lane(l) = f(x[l]);
  return r;
}
}  // namespace detail

inline Packet4 sqrt(const Packet4& x) { return detail::eachLane(x, [](double a) { return std::sqrt(a); }); }
inline Packet4 abs(const Packet4& x) { return detail::eachLane(x, [](double a) { return std::abs(a); }); }
inline Packet4 sin(const Packet4& x) { return detail::eachLane(x, [](double a) { return std::sin(a); }); }
inline Packet4 cos(const Packet4& x) { return detail::eachLane(x, [](double a) { return std::cos(a); }); }
/// True when every lane is finite (what a validity check of a batch asks).
inline bool isfinite(const Packet4& x) {
  for (int l = 0; l < 4; ++l)
    if (!std::isfinite(x[l])) return false;
  return true;
}

/// sin and cos of one Packet4: the double kernel on each lane.
inline void sinCos(const Packet4& x, Packet4& s, Packet4& c) {
  for (int l = 0; l < 4; ++l) sinCos(x[l], s.lane(l), c.lane(l));
}

/// sin and cos of n Packet4s: the double kernel's one loop over their 4n lanes (it vectorizes).
inline void sinCosInPlace(Packet4* s, Packet4* c, std::ptrdiff_t n) {
  static_assert(sizeof(Packet4) == 4 * sizeof(double), "Packet4 is four doubles, no padding");
  sinCosInPlace(reinterpret_cast<double*>(s), reinterpret_cast<double*>(c), 4 * n);
}

namespace detail {
/// Rodrigues' coefficients of four angles (a general joint's exponential): each lane takes its own branch (Taylor
/// series below θ = 1, closed forms above), by the double code.
template <>
struct RodriguesCoefficients<Packet4> {
  Packet4 a, b, c;
  explicit RodriguesCoefficients(const Packet4& theta2) {
    for (int l = 0; l < 4; ++l) {
      const RodriguesCoefficients<double> k(theta2[l]);
      a.lane(l) = k.a;
      b.lane(l) = k.b;
      c.lane(l) = k.c;
    }
  }
};
}  // namespace detail

}  // namespace unidyn

namespace Eigen {
/// Eigen's traits of a Packet4: a real, signed, non-integer scalar costing one instruction per operation; Eigen's
/// own vectorization stays off for it (packet_traits' default), the lanes being the vector.
template <>
struct NumTraits<unidyn::Packet4> : NumTraits<double> {
  typedef unidyn::Packet4 Real;
  typedef unidyn::Packet4 NonInteger;
  typedef unidyn::Packet4 Nested;
  typedef unidyn::Packet4 Literal;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 1, AddCost = 1, MulCost = 1 };
  static Real epsilon() { return Real(NumTraits<double>::epsilon()); }
  static Real dummy_precision() { return Real(NumTraits<double>::dummy_precision()); }
  static Real highest() { return Real(NumTraits<double>::highest()); }
  static Real lowest() { return Real(NumTraits<double>::lowest()); }
};
}  // namespace Eigen

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
