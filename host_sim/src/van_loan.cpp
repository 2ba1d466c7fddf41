#include "oscnav_sim/van_loan.hpp"

#include <unsupported/Eigen/MatrixFunctions>

namespace oscnav::sim {

DiscreteModel van_loan(const Eigen::MatrixXd& a, const Eigen::MatrixXd& qc, double dt) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  m.topLeftCorner(n, n) = -a * dt;
  m.topRightCorner(n, n) = qc * dt;
  m.bottomRightCorner(n, n) = a.transpose() * dt;
  const Eigen::MatrixXd e = m.exp();
  DiscreteModel d;
  d.phi = e.bottomRightCorner(n, n).transpose();
  d.qd = d.phi * e.topRightCorner(n, n);
  d.qd = 0.5 * (d.qd + d.qd.transpose()).eval();
  return d;
}

Eigen::MatrixXd stationary_covariance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& qc) {
  const Eigen::Index n = a.rows();
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      k.block(i * n, j * n, n, n) += eye(i, j) * a;  // I (x) A
      k.block(i * n, j * n, n, n) += a(i, j) * eye;  // A (x) I
    }
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(qc.data(), n * n);
  const Eigen::VectorXd p = k.fullPivLu().solve(-q);
  Eigen::MatrixXd out = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  return 0.5 * (out + out.transpose());
}

Eigen::MatrixXd psd_factor(const Eigen::MatrixXd& q) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(q);
  const Eigen::VectorXd ev = es.eigenvalues().cwiseMax(0.0);
  return es.eigenvectors() * ev.cwiseSqrt().asDiagonal();
}

}  // namespace oscnav::sim
