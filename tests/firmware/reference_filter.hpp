// Independent reference estimator: dense covariance, Joseph-form updates (Brown & Hwang 4.2;
// Gelb 4.2), Eigen. It uses the same *model* (Phi, Q, H, R) as the firmware but none of its
// numerics, so agreement tests the firmware's UD factorisation and update bookkeeping.
#pragma once
#include <Eigen/Dense>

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
    for (int i = 0; i < n; ++i) p_(i, i) = static_cast<double>(cfg.p0_sigma[i]) * cfg.p0_sigma[i];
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
  // Gated scalar update (same gate rule as the firmware); returns true if applied.
  bool update(int type, const double u[3], double z) {
    on_sparse_row hr{};
    if (type == 0)
      on_model_h_pr(&cfg_, n_, u, &hr);
    else
      on_model_h_prr(&cfg_, n_, u, &hr);
    const Eigen::RowVectorXd h = dense_row(hr, n_);
    const double r = type == 0 ? cfg_.r_pr : cfg_.r_prr;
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
