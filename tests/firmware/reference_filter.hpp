// Independent reference estimator: dense covariance, Joseph-form updates (Brown & Hwang 4.2;
// Gelb 4.2), Eigen. It uses the same *model* (Phi, Q, H, R) as the firmware but none of its
// numerics, so agreement tests the firmware's UD factorisation and update bookkeeping.
#pragma once
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

extern "C" {
#include "oscnav/on_filter.h"
}

namespace oscnav::fwtest {

// A sparse row (Phi row or measurement row) as a dense Eigen row.
inline Eigen::RowVectorXd dense_row(const on_sparse_row& r, int n) {
  Eigen::RowVectorXd h = Eigen::RowVectorXd::Zero(n);
  for (int q = 0; q < r.nnz; ++q) h(r.col[q]) = r.val[q];
  return h;
}

// The sparse Phi of a discretised model as a dense n x n matrix.
inline Eigen::MatrixXd dense_phi(const on_model_discrete& m, int n) {
  Eigen::MatrixXd phi(n, n);
  for (int i = 0; i < n; ++i) phi.row(i) = dense_row(m.phi[i], n);
  return phi;
}

// The compact process-noise columns as a dense n x nq G.
inline Eigen::MatrixXd dense_noise_factor(const on_noise_col* noise, int nq, int n) {
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(n, nq);
  for (int q = 0; q < nq; ++q)
    for (int k = 0; k < noise[q].len; ++k) g(noise[q].row + k, q) = noise[q].g[k];
  return g;
}

class ReferenceFilter {
 public:
  ReferenceFilter(const on_config& cfg, int n) : cfg_(cfg), n_(n) {
    x_ = Eigen::VectorXd::Zero(n);
    p_ = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      const double s0 = static_cast<double>(on_config_initial_sigma(&cfg, i));
      p_(i, i) = s0 * s0;
    }
  }
  // x <- Phi x, P <- Phi P Phi' + G diag(dq) G'
  void propagate(const on_model_discrete& m) {
    const Eigen::MatrixXd phi = dense_phi(m, n_);
    const Eigen::MatrixXd g = dense_noise_factor(m.noise, m.nq, n_);
    Eigen::VectorXd dq(m.nq);
    for (int j = 0; j < m.nq; ++j) dq(j) = m.noise[j].dq;
    x_ = phi * x_;
    p_ = phi * p_ * phi.transpose() + g * dq.asDiagonal() * g.transpose();
  }
  // State i back to its prior: x_i = 0, P_ii = variance, row and column i otherwise zero.
  void reset_state(int i, double variance) {
    x_(i) = 0.0;
    p_.row(i).setZero();
    p_.col(i).setZero();
    p_(i, i) = variance;
  }
  // Gated scalar update (same gate rule as the firmware); returns true if applied. bias_col:
  // the satellite's range-bias state for a pseudo-range (-1: none).
  bool update(int type, const double u[3], double z, int bias_col = -1) {
    on_sparse_row hr{};
    if (type == 0)
      on_model_h_pr(&cfg_, n_, u, bias_col, &hr);
    else
      on_model_h_prr(&cfg_, n_, u, nullptr, &hr);  // no g-sensitivity states here
    const Eigen::RowVectorXd h = dense_row(hr, n_);
    const double r = type == 0 ? pr_sigma(u) : cfg_.r_prr;
    const double nu = z - h.dot(x_);
    const double s = (h * p_ * h.transpose())(0, 0) + r * r;
    last_nu_ = nu;
    last_s_ = s;
    if (nu * nu > static_cast<double>(cfg_.gate_chi2) * s) return false;
    const Eigen::VectorXd k = p_ * h.transpose() / s;
    x_ += k * nu;
    const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n_, n_) - k * h;
    p_ = a * p_ * a.transpose() + k * (r * r) * k.transpose();  // Joseph form
    return true;
  }
  // The firmware's pseudo-range sigma (elevation weighting: sigma^2 = r^2 (1 + 1/sin^2 el) / 2).
  double pr_sigma(const double u[3]) const {
    const double r = static_cast<double>(cfg_.r_pr);
    if (!cfg_.pr_elevation_weight) return r;
    const double se = std::max(-u[2], 0.0349);
    return std::sqrt(0.5 * r * r * (1.0 + 1.0 / (se * se)));
  }
  const Eigen::VectorXd& x() const { return x_; }
  const Eigen::MatrixXd& p() const { return p_; }
  double last_nu() const { return last_nu_; }
  double last_s() const { return last_s_; }

 private:
  on_config cfg_;
  int n_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd p_;
  double last_nu_ = 0.0, last_s_ = 0.0;
};

}  // namespace oscnav::fwtest
