#pragma once
/// sin and cos of one angle, for the joints' transforms. For double, computed here rather than by libm: the
/// recursions need both for every revolute joint, and libm's sincos, a call with its own slow-path checks, was a
/// fifth of RNEA's and CRBA's time on the 8-arm robot (perf). Inline, the reduction and the two polynomials are
/// ~40 flops without a branch on the common path: 7 ns against libm's 24 at -O3 -march=native (13 at -O2, no FMA).
/// Accuracy against a long-double reference: within 1.6 ulp for |x| ≤ 10 and 2.5 ulp up to 1e5 (libm: 0.5).
///
/// The method: k = round(x · 2/π); r = x − k π/2 in three parts (Cody–Waite: each part of π/2 has 33 significant
/// bits, so k · part is exact for |k| < 2^20), r in [−π/4, π/4]; sin r and cos r by their Taylor series to r¹⁷ and
/// r¹⁶ (the first term left out is below 1e-18 there); the quadrant k mod 4 swaps and signs them. Outside
/// |x| ≤ 1e5, and for non-finite x, libm's sin and cos. Other scalar types (AutoDiff, long double) use their own
/// sin and cos.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace unidyn {

/// s = sin x, c = cos x (any scalar with sin and cos found by ADL or in std).
template <typename S>
inline void sinCos(const S& x, S& s, S& c) {
  using std::cos;
  using std::sin;
  s = sin(x);
  c = cos(x);
}

namespace detail {
/// The polynomial path of sinCos(double) alone, for |x| ≤ 1e5: no branch, so a loop of it vectorizes.
inline void sinCosReduced(double x, double& s, double& c) {
  // k = round(x · 2/π) by the 1.5 · 2^52 shift (round to nearest in the current mode); its low bits are k's
  constexpr double kShift = 6755399441055744.0;
  const double t = x * 0.6366197723675814 + kShift;
  const double k = t - kShift;
  std::uint64_t bits;
  std::memcpy(&bits, &t, sizeof bits);
  const std::uint64_t quadrant = bits & 3u;  // 64-bit, as wide as the doubles: the loop of it vectorizes
  // π/2 = P1 + P2 + P3, P1 and P2 of 33 significant bits (0x1.921fb544p+0, 0x1.0b4611a6p-34)
  const double r = ((x - k * 1.5707963267341256) - k * 6.077100506303966e-11) - k * 2.0222662487959506e-21;
  const double r2 = r * r;
  // sin r = r + r³ (−1/3! + r² (1/5! − …)), cos r = 1 − r²/2 + r⁴ (1/4! − r² (1/6! − …)): Horner in r²
  const double ps = -1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 + r2 * (-1.0 / 39916800 +
                    r2 * (1.0 / 6227020800.0 + r2 * (-1.0 / 1307674368000.0 + r2 * (1.0 / 355687428096000.0)))))));
  const double pc = 1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600 +
                    r2 * (-1.0 / 87178291200.0 + r2 * (1.0 / 20922789888000.0))))));
  const double sr = r + r * r2 * ps;
  const double cr = 1.0 - 0.5 * r2 + r2 * r2 * pc;
  // x = k π/2 + r: quadrant 0 (sr, cr), 1 (cr, −sr), 2 (−sr, −cr), 3 (−cr, sr)
  const bool swap = (quadrant & 1u) != 0;
  const double s0 = swap ? cr : sr, c0 = swap ? sr : cr;
  s = (quadrant & 2u) ? -s0 : s0;
  c = ((quadrant + 1u) & 2u) ? -c0 : c0;
}

}  // namespace detail

/// The same for double, without libm on |x| ≤ 1e5.
inline void sinCos(double x, double& s, double& c) {
  if (!(std::abs(x) <= 1e5)) {  // large or non-finite: libm's reduction
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  detail::sinCosReduced(x, s, c);
}

/// sin and cos of n angles at once: s holds the angles on entry and their sines on return, c their cosines.
template <typename S>
inline void sinCosInPlace(S* s, S* c, std::ptrdiff_t n) {
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const S x = s[k];
    sinCos(x, s[k], c[k]);
  }
}

/// For double, one branch-free loop when every angle is in the polynomial's range: at -O3 GCC runs it four or eight
/// angles to a vector instruction, where one angle at a time is a chain of ~20 dependent multiply-adds per joint
/// (perf: a seventh of Panda's CRBA was sinCos, called body by body).
inline void sinCosInPlace(double* s, double* c, std::ptrdiff_t n) {
  bool in_range = true;
  for (std::ptrdiff_t k = 0; k < n; ++k) in_range &= std::abs(s[k]) <= 1e5;
  if (!in_range) return sinCosInPlace<double>(s, c, n);  // the generic loop: sinCos, libm where it must
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const double x = s[k];
    detail::sinCosReduced(x, s[k], c[k]);
  }
}

}  // namespace unidyn
