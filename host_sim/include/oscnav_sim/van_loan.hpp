// Exact discretisation of x' = A x + w, E[w w'] = Qc delta(t) (Van Loan 1978; Brown & Hwang 3.9):
//   M = [[-A, Qc], [0, A']] dt,  expm(M) = [[., F12], [0, F22]],  Phi = F22',  Qd = Phi F12.
#pragma once
#include <Eigen/Dense>

namespace oscnav::sim {

struct DiscreteModel {
  Eigen::MatrixXd phi;  // state transition over dt
  Eigen::MatrixXd qd;   // discrete process noise covariance over dt
};

DiscreteModel van_loan(const Eigen::MatrixXd& a, const Eigen::MatrixXd& qc, double dt);

// Stationary covariance P of a stable x' = A x + w: solves A P + P A' + Qc = 0 (Lyapunov)
// by the Kronecker form (I (x) A + A (x) I) vec(P) = -vec(Qc); for small blocks only.
Eigen::MatrixXd stationary_covariance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& qc);

// Factor L with L L' = Q for a symmetric positive semi-definite Q
// (eigen-decomposition, clipping round-off negatives); used to draw w ~ N(0, Q).
Eigen::MatrixXd psd_factor(const Eigen::MatrixXd& q);

}  // namespace oscnav::sim
