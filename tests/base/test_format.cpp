// cf::fixed1 (cf/base/format.hpp) against printf("%.1f"), which it replaces in the notes, prompts and details.
#include "cf/base/format.hpp"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

namespace {

std::string printf1(double v) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

TEST(Fixed1, EqualsPrintfOneDecimal) {
  for (const double v : {0.0, -0.0, 0.05, 0.15, 0.25, -0.05, 1.45, 2.5, 12.34, -7.96, 1e15 + 0.25, 1e300, -DBL_MAX,
                         DBL_MAX, DBL_MIN, std::numeric_limits<double>::denorm_min()})
    EXPECT_EQ(cf::fixed1(v), printf1(v)) << v;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> exp10(-6, 20);
  for (int i = 0; i < 20000; ++i) {
    const double v = mant(rng) * std::pow(10.0, exp10(rng));
    ASSERT_EQ(cf::fixed1(v), printf1(v)) << v;
  }
}

}  // namespace
