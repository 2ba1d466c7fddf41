// The firmware's private arithmetic helpers (firmware/src/on_real_math.h, on_wide.h), built in
// both test binaries: the casts by bit patterns give the casts' answers bit for bit (the float
// build's are integer code, the double build's are the casts), and the float build's
// double-single sin/cos agree with libm's double sin/cos at the double-single argument.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

extern "C" {
#include "on_real_math.h"
#include "on_wide.h"
}

namespace {

uint64_t bits_of(double x) {
  uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
double double_of(uint64_t u) {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}
uint32_t bits_of(float x) {
  uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
float float_of(uint32_t u) {
  float x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

// Same value and sign (NaN: both NaN).
template <class T>
bool same(T a, T b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b && std::signbit(a) == std::signbit(b);
}

}  // namespace

TEST(RealMath, CastsByBitPatternsGiveTheCastsAnswers) {
  std::mt19937_64 rng(20261220);
  std::vector<double> xs = {0.0,
                            -0.0,
                            1.0,
                            -1.0,
                            3.4028234663852886e38,
                            3.4028235677973366e38,
                            1e39,
                            -1e39,
                            1.1754943508222875e-38,
                            1.401298464324817e-45,
                            7.006492321624085e-46,
                            7.0064923216240862e-46,
                            1e-46,
                            5e-324,
                            std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN(),
                            1.0 + 0x1p-24,
                            1.0 + 0x1p-24 + 0x1p-52,
                            1.0 + 3 * 0x1p-24,
                            2.0e7 + 0.3};
  for (int k = 0; k < 400000; ++k) xs.push_back(double_of(rng()));
  // magnitudes the filter meets: 1e-40 .. 1e40 with random significands
  std::uniform_real_distribution<double> ex(-40.0, 40.0), u(-1.0, 1.0);
  for (int k = 0; k < 400000; ++k) xs.push_back(u(rng) * std::pow(10.0, ex(rng)));
  int bad = 0;
  for (double x : xs)
    if (!same(static_cast<float>(on_real_of_double(x)), static_cast<float>(x))) ++bad;
  EXPECT_EQ(bad, 0) << "of " << xs.size() << " doubles rounded to the filter's precision";
  bad = 0;
  int n = 0;
  for (int k = 0; k < 400000; ++k, ++n) {
    const float f = float_of(static_cast<uint32_t>(rng()));
    const on_real r = static_cast<on_real>(f);
    if (!same(on_double_of_real(r), static_cast<double>(r))) ++bad;
  }
  for (uint32_t sub = 1; sub < 0x800000u; sub = sub * 3u + 1u, ++n) {  // float subnormals
    const on_real r = static_cast<on_real>(float_of(sub));
    if (!same(on_double_of_real(r), static_cast<double>(r))) ++bad;
  }
  EXPECT_EQ(bad, 0) << "of " << n << " reals widened to double";
  EXPECT_EQ(bits_of(on_double_of_real(static_cast<on_real>(-0.0f))), bits_of(-0.0));
  (void)bits_of(1.0f);
}

// x + d in integer arithmetic (the corrected coordinates) against the double addition, bit for
// bit: coordinates and their corrections, equal and opposite operands (exact cancellation),
// operands far apart (the sticky bit), random magnitudes over the normal range.
TEST(RealMath, DoublePlusRealByIntegersIsTheDoubleAddition) {
  std::mt19937_64 rng(20261223);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ex(-30.0, 30.0);
  int bad = 0, n = 0;
  auto check = [&](double x, on_real d) {
    ++n;
    const double want = x + static_cast<double>(d), got = on_double_add_real(x, d);
    if (!same(got, want)) {
      if (bad < 5) std::printf("x %.17g d %.9g: %.17g, want %.17g\n", x, double(d), got, want);
      ++bad;
    }
  };
  for (int k = 0; k < 300000; ++k) {
    const double x = 3.2 * u(rng);                                             // a latitude
    check(x, static_cast<on_real>(1e-5 * u(rng)));                             // its correction
    check(x, static_cast<on_real>(u(rng) * std::pow(10.0, ex(rng))));          // any size
    check(x, static_cast<on_real>(-x));                                        // cancellation
    check(x, static_cast<on_real>(x * (1.0 + 1e-7 * u(rng))));                 // near doubling
    check(u(rng) * std::pow(2.0, ex(rng) * 3), static_cast<on_real>(u(rng)));  // any x
  }
  check(0.0, static_cast<on_real>(1.5f));
  check(-0.0, static_cast<on_real>(0.0f));
  check(1.0, static_cast<on_real>(0x1p-60f));
  check(1.0, static_cast<on_real>(-0x1p-60f));
  check(1.0, static_cast<on_real>(0x1p-53f));
  check(1.0 + 0x1p-52, static_cast<on_real>(0x1p-53f));
  EXPECT_EQ(bad, 0) << "of " << n << " sums";
  EXPECT_TRUE(std::isnan(on_double_add_real(std::nan(""), static_cast<on_real>(1.0f))));
}

#ifdef OSCNAV_USE_FLOAT
// sin and cos of a double-single angle against libm's at the same angle in double, over the
// angles the geometry meets (|a| < 100 rad): within 5e-14, the Taylor remainder at pi/4
// (2e-14) and the reduction's and the arithmetic's roundings (a few 2^-48); 5e-14 rad is 1.3 um
// at a GPS orbit's radius.
TEST(Wide, SinCosAgreeWithLibmToDoubleSinglePrecision) {
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> u(-99.0, 99.0);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const on_wide a = on_w_d(u(rng));
    const double x = on_w_to_double(a);
    on_wide s, c;
    on_w_sin_cos(a, &s, &c);
    worst = std::fmax(worst, std::fabs(on_w_to_double(s) - std::sin(x)));
    worst = std::fmax(worst, std::fabs(on_w_to_double(c) - std::cos(x)));
  }
  std::printf("double-single sin/cos: worst |error| %.3g over 200000 angles\n", worst);
  EXPECT_LT(worst, 5e-14);
  on_wide s, c;
  on_w_sin_cos(on_w_d(std::nan("")), &s, &c);
  EXPECT_TRUE(std::isnan(on_w_to_double(s)) && std::isnan(on_w_to_double(c)));
}

// A double as double-single (on_w_d, by its bits) is within 2^-47 of it; the one-step quotient
// and root within 2^-44 (two roundings of the float quotient's remainder, Hida-Li-Bailey's
// "sloppy" division bound).
TEST(Wide, DoublesDivisionAndRootKeepDoubleSinglePrecision) {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> u(1.0, 2.0), ex(-30.0, 30.0);
  double worst_d = 0.0, worst_q = 0.0, worst_r = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double x = u(rng) * std::pow(2.0, ex(rng)), y = u(rng) * std::pow(2.0, ex(rng));
    const on_wide wx = on_w_d(x), wy = on_w_d(y);
    worst_d = std::fmax(worst_d, std::fabs(on_w_to_double(wx) - x) / x);
    const double q = on_w_to_double(wx) / on_w_to_double(wy);
    worst_q = std::fmax(worst_q, std::fabs(on_w_to_double(on_w_div(wx, wy)) - q) / q);
    const double r = std::sqrt(on_w_to_double(wx));
    worst_r = std::fmax(worst_r, std::fabs(on_w_to_double(on_w_sqrt(wx)) - r) / r);
  }
  std::printf("double-single: conversion %.3g, quotient %.3g, root %.3g relative\n", worst_d,
              worst_q, worst_r);
  EXPECT_LT(worst_d, 0x1p-47);
  EXPECT_LT(worst_q, 0x1p-44);
  EXPECT_LT(worst_r, 0x1p-44);
}
#endif
