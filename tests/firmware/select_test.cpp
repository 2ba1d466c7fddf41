// Satellite selection against brute force with Eigen: on_gdop equals sqrt(trace((H'H)^-1)) and
// on_select_best_gdop returns the subset with the smallest GDOP over every combination.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

extern "C" {
#include "oscnav/on_select.h"
}

namespace {

// The float build selects in single precision (on_real): its rounding eps is 6e-8, not 2.2e-16.
constexpr bool kSingle = sizeof(on_real) == 4;

// Random unit lines of sight (NED) above 5 deg elevation.
std::vector<std::array<on_real, 3>> random_sky(std::mt19937_64& rng, int m) {
  std::uniform_real_distribution<double> az(0.0, 2.0 * M_PI), el(5.0 * M_PI / 180.0, M_PI / 2);
  std::vector<std::array<on_real, 3>> u(m);
  for (auto& v : u) {
    const double a = az(rng), e = el(rng);
    v = {(on_real)(std::cos(e) * std::cos(a)), (on_real)(std::cos(e) * std::sin(a)),
         (on_real)(-std::sin(e))};
  }
  return u;
}

double eigen_gdop(const std::vector<std::array<on_real, 3>>& u, const std::vector<int>& idx) {
  Eigen::MatrixXd h(idx.size(), 4);
  for (size_t r = 0; r < idx.size(); ++r) h.row(r) << u[idx[r]][0], u[idx[r]][1], u[idx[r]][2], 1;
  return std::sqrt((h.transpose() * h).inverse().trace());
}

TEST(Select, GdopMatchesTheDenseFormula) {
  std::mt19937_64 rng(5);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const int k = 4 + static_cast<int>(rng() % 5);
    const auto u = random_sky(rng, k);
    std::vector<int> idx(k);
    for (int i = 0; i < k; ++i) idx[i] = i;
    const int32_t idx32[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    const double g = on_gdop(reinterpret_cast<const on_real(*)[3]>(u.data()), idx32, k);
    const double e = eigen_gdop(u, idx);
    // nearly singular draws: not a fair comparison of two inversions (float: GDOP > 100)
    if (e > (kSingle ? 1e2 : 1e4)) continue;
    ASSERT_GT(g, 0.0);
    worst = std::max(worst, std::abs(g - e) / e);
  }
  std::printf("on_gdop vs Eigen sqrt(trace((H'H)^-1)): worst relative difference %.2e\n", worst);
  // Eigen inverts H'H in double, on_gdop in on_real: the rounding bound is ~cond(H'H) eps <=
  // GDOP_max^2 eps: (1e4)^2 * 2.2e-16 = 2e-8 for the double build (measured ~1e-11), (1e2)^2 *
  // 6e-8 = 6e-4 for the float build, twice that for its Cholesky's own rounding (measured 5e-4).
  EXPECT_LT(worst, kSingle ? 1.2e-3 : 2e-8);
}

TEST(Select, PicksTheBestSubsetOfEveryCombination) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 60; ++trial) {
    const int m = 5 + static_cast<int>(rng() % 8);  // 5..12 satellites in view
    const int k = 4 + static_cast<int>(rng() % 3);  // 4..6 selected
    if (m <= k) continue;
    const auto u = random_sky(rng, m);
    int32_t sel[12];
    int32_t num = 0;
    double gdop = 0.0;
    ASSERT_EQ(on_select_best_gdop(reinterpret_cast<const on_real(*)[3]>(u.data()), m, k, sel, &num,
                                  &gdop),
              ON_OK);
    ASSERT_EQ(num, k);
    // Brute force over all C(m, k) subsets.
    std::vector<bool> pick(m, false);
    std::fill(pick.begin(), pick.begin() + k, true);
    double best = 1e300;
    do {
      std::vector<int> idx;
      for (int i = 0; i < m; ++i)
        if (pick[i]) idx.push_back(i);
      best = std::min(best, eigen_gdop(u, idx));
    } while (std::prev_permutation(pick.begin(), pick.end()));
    // float: the best and the chosen subset may differ within the float GDOP's rounding
    const double tol = kSingle ? 1e-3 : 1e-9;
    EXPECT_NEAR(gdop, best, tol * best) << "m " << m << " k " << k;
    std::vector<int> chosen(sel, sel + k);
    EXPECT_NEAR(eigen_gdop(u, chosen), best, tol * best);
    for (int i = 1; i < k; ++i) EXPECT_LT(sel[i - 1], sel[i]);
  }
}

TEST(Select, EdgeCases) {
  std::mt19937_64 rng(3);
  const auto u = random_sky(rng, 4);
  const auto* uu = reinterpret_cast<const on_real(*)[3]>(u.data());
  int32_t sel[12];
  int32_t num = 0;
  double gdop = 0.0;
  EXPECT_EQ(on_select_best_gdop(uu, 4, 6, sel, &num, &gdop), ON_OK);  // m <= k: all used
  EXPECT_EQ(num, 4);
  EXPECT_EQ(on_select_best_gdop(uu, 3, 4, sel, &num, &gdop), ON_ERR_TOO_FEW_SV);
  EXPECT_EQ(on_select_best_gdop(uu, 4, 13, sel, &num, &gdop), ON_ERR_TOO_FEW_SV);
  EXPECT_EQ(on_select_best_gdop(nullptr, 4, 4, sel, &num, &gdop), ON_ERR_NULL);
  // Every satellite at the same elevation: the down column is a multiple of the clock column,
  // H'H is singular for every subset.
  std::vector<std::array<on_real, 3>> ring(6);
  for (int i = 0; i < 6; ++i)
    ring[i] = {(on_real)(0.6 * std::cos(i * 1.0)), (on_real)(0.6 * std::sin(i * 1.0)),
               (on_real)-0.8};
  const auto* rr = reinterpret_cast<const on_real(*)[3]>(ring.data());
  const int32_t idx[4] = {0, 1, 2, 3};
  EXPECT_LT(on_gdop(rr, idx, 4), 0.0);
  EXPECT_EQ(on_select_best_gdop(rr, 6, 4, sel, &num, &gdop), ON_ERR_NUMERIC);
}

}  // namespace

// The paper's best four (on_select_best_gdop's screened search, on_select.c) against on_gdop
// of every subset from scratch in lexicographic order: the same GDOP bit for bit and the same
// subset (the first of the smallest), on 300 random skies of 5..12 satellites and on 200 skies
// where some satellites repeat another's line of sight exactly (exact ties between subsets)
// or sit nearly on one cone (nearly singular subsets).
TEST(Select, BestFourIsTheBruteForceBest) {
  std::mt19937_64 rng(4);
  int ties = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const int m = 5 + static_cast<int>(rng() % 8);
    auto u = random_sky(rng, m);
    if (trial >= 300) {  // repeated lines of sight, and some on a cone of 30 deg elevation
      for (int r = 0; r < 1 + static_cast<int>(rng() % 3); ++r) u[rng() % m] = u[rng() % m];
      if (trial % 2) {
        const double e = 30.0 * M_PI / 180.0;
        for (int r = 0; r < 3; ++r) {
          const double a = 0.1 * static_cast<double>(rng() % 63);
          u[rng() % m] = {(on_real)(std::cos(e) * std::cos(a)),
                          (on_real)(std::cos(e) * std::sin(a)), (on_real)(-std::sin(e))};
        }
      }
    }
    const auto* uu = reinterpret_cast<const on_real(*)[3]>(u.data());
    int32_t sel[12], num = 0;
    double gdop = 0.0;
    const on_status st = on_select_best_gdop(uu, m, 4, sel, &num, &gdop);
    double best = -1.0;
    int32_t first[4] = {-1, -1, -1, -1}, last[4] = {-1, -1, -1, -1}, idx[4];
    int equal = 0;
    for (idx[0] = 0; idx[0] < m; ++idx[0])
      for (idx[1] = idx[0] + 1; idx[1] < m; ++idx[1])
        for (idx[2] = idx[1] + 1; idx[2] < m; ++idx[2])
          for (idx[3] = idx[2] + 1; idx[3] < m; ++idx[3]) {
            const double g = on_gdop(uu, idx, 4);
            if (g > 0.0 && g == best) {
              ++equal;
              std::copy(idx, idx + 4, last);
            }
            if (g > 0.0 && (best < 0.0 || g < best)) {
              best = g;
              equal = 0;
              std::copy(idx, idx + 4, first);
              std::copy(idx, idx + 4, last);
            }
          }
    ties += equal > 0;
    if (best < 0.0) {  // every subset singular
      EXPECT_EQ(st, ON_ERR_NUMERIC) << "trial " << trial;
      continue;
    }
    ASSERT_EQ(st, ON_OK) << "trial " << trial;
    EXPECT_EQ(num, 4);
    EXPECT_EQ(gdop, best) << "trial " << trial << " m " << m;  // bit-identical sums
    for (int q = 0; q < 4; ++q) EXPECT_EQ(sel[q], first[q]) << "trial " << trial << " m " << m;
    // With a hint (the best itself, the last of a tie, a random four, a bad one ignored): the
    // same subset and GDOP bit for bit.
    int32_t some[4] = {0, 1, 2, 3};
    for (int q = 4; q < m; ++q)  // a random four, ascending (Knuth's selection sampling)
      if (static_cast<int>(rng() % (q + 1)) < 4) some[rng() % 4] = q;
    std::sort(some, some + 4);
    const int32_t bad[4] = {2, 1, 0, 3};
    for (const int32_t* hint :
         {static_cast<const int32_t*>(first), static_cast<const int32_t*>(last),
          static_cast<const int32_t*>(some), bad}) {
      int32_t hsel[12], hnum = 0;
      double hgdop = 0.0;
      ASSERT_EQ(on_select_best_gdop_hinted(uu, m, 4, hint, hsel, &hnum, &hgdop), ON_OK);
      EXPECT_EQ(hgdop, best) << "trial " << trial << " hint " << hint[0] << hint[1] << hint[2]
                             << hint[3];
      for (int q = 0; q < 4; ++q) EXPECT_EQ(hsel[q], first[q]) << "trial " << trial;
    }
  }
  std::printf("skies with an exact tie for the best four: %d of 500\n", ties);
  EXPECT_GT(ties, 10);  // the tie-breaking was exercised
}
