// The matched-model truth, defined once: an error state drawn from the filter's own model
// (x0 ~ P0; x <- Phi x + G w with the filter's discrete Phi and process-noise columns; z = H x
// + v with its H and R), for the filter's consistency tests: the C++ matched-model test
// (tests/firmware/matched_model_test.cpp) and the in-process mission runner's matched-model
// mode (harness/src/mission_runner.cpp, the Monte Carlo campaigns). Header-only, so the double
// and the float builds use the same definition. The N(0, 1) source is the caller's (the test's
// sim::Rng, the runner's splitmix stream): each caller's draws, and so its numbers, stayed what
// they were when the two copies of this generator were merged.
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>

#include "oscnav/on_filter.h"

namespace oscnav::harness {

// The epoch's satellites: num of six fixed lines of sight on a slowly turning sky (one turn
// per sidereal half day); with rotate, the set moves on by one satellite every third epoch
// (range-bias slots change hands).
struct MatchedSky {
  static constexpr int kSatellites = 6;
  static constexpr int kUsed = 4;
  bool rotate = false;
  int32_t prn(int s, int epoch) const { return 1 + (rotate ? (s + epoch / 3) % kSatellites : s); }
  void line_of_sight(int32_t prn, double t_s, double u[3]) const {
    static const double el[kSatellites] = {1.2, 0.5, 0.35, 0.8, 0.6, 0.25};  // [rad]
    static const double az0[kSatellites] = {0.0, 1.6, 3.5, 5.2, 2.5, 4.4};   // [rad]
    const int sv = prn - 1;
    const double az = az0[sv] + 2.0 * 3.14159265358979323846 * t_s / 43082.0;
    u[0] = std::cos(el[sv]) * std::cos(az);
    u[1] = std::cos(el[sv]) * std::sin(az);
    u[2] = -std::sin(el[sv]);
  }
};

template <class Normal>  // a callable: double operator()() -> one N(0, 1) draw
class MatchedTruth {
 public:
  MatchedTruth(const on_config& cfg, int n, Normal& normal) : cfg_(cfg), n_(n), rng_(normal) {
    x_.resize(n);
    for (int i = 0; i < n; ++i)
      x_(i) = static_cast<double>(on_config_initial_sigma(&cfg_, i)) * rng_();
  }
  const Eigen::VectorXd& x() const { return x_; }

  // Through the filter's discrete model of the step just taken (f.model after on_propagate).
  void propagate(const on_model_discrete& m) {
    on_real phi[ON_MAX_STATES][ON_MAX_STATES];
    on_model_phi_dense(&m, n_, phi);
    Eigen::MatrixXd ph(n_, n_);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) ph(i, j) = static_cast<double>(phi[i][j]);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(n_);
    for (int q = 0; q < m.nq; ++q) {
      const on_noise_col& c = m.noise[q];
      const double a = std::sqrt(static_cast<double>(c.dq)) * rng_();
      for (int i = 0; i < c.len; ++i) w(c.row + i) += static_cast<double>(c.g[i]) * a;
    }
    x_ = ph * x_ + w;
  }

  // The filter's slots follow the set; the truth redraws what the filter reset to its prior: the
  // common range-rate clock noise of the new Doppler count, and every slot that changed hands
  // (a satellite entering the set carries a bias independent of everything the filter knows).
  // A slot's first assignment after on_init is not redrawn: the filter has learnt nothing of it
  // yet (its reset changes nothing in distribution) and its truth is still the x0 draw.
  // Returns the number of slot reassignments, -1 if the filter refused the set.
  int follow(on_filter& f, const int32_t* prns, int32_t num) {
    int32_t before[ON_MAX_RANGE_BIAS];
    for (int k = 0; k < ON_MAX_RANGE_BIAS; ++k) before[k] = f.bias_prn[k];
    if (on_range_bias_follow(&f, prns, num) != ON_OK) return -1;
    const int dop = n_ > f.nb ? on_config_doppler_state(&cfg_) : -1;
    if (dop >= 0) x_(dop) = static_cast<double>(on_config_initial_sigma(&cfg_, dop)) * rng_();
    int moved = 0;
    for (int k = 0; k < f.n - f.rb0; ++k) {
      if (f.bias_prn[k] == before[k]) continue;
      ++moved;
      if (!held_[k]) {  // first assignment: the x0 draw stands
        held_[k] = f.bias_prn[k] != 0;
        continue;
      }
      x_(f.rb0 + k) = static_cast<double>(cfg_.range_bias_sigma) * rng_();
    }
    return moved;
  }

  // One measurement of satellite prn along u (type ON_MEAS_PR or ON_MEAS_PRR): H x + v, with the
  // filter's own row and noise.
  double measure(const on_filter& f, int32_t prn, int32_t type, const double u[3]) {
    on_sparse_row h{};
    if (type == ON_MEAS_PR)
      on_model_h_pr(&cfg_, n_, u, on_range_bias_state(&f, prn), &h);
    else
      on_model_h_prr(&cfg_, n_, u, f.f_body, &h);  // the filter's own row at its epoch
    double hx = 0.0;
    for (int q = 0; q < h.nnz; ++q) hx += static_cast<double>(h.val[q]) * x_(h.col[q]);
    const double r = static_cast<double>(type == ON_MEAS_PR ? cfg_.r_pr : cfg_.r_prr);
    return r * rng_() + hx;
  }

 private:
  on_config cfg_;
  int n_;
  Normal& rng_;
  Eigen::VectorXd x_;
  bool held_[ON_MAX_RANGE_BIAS] = {};  // [-] slot k has held a satellite since on_init
};

}  // namespace oscnav::harness
