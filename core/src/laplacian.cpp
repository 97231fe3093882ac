#include "dsr/core/laplacian.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>

namespace dsr {

Eigen::MatrixXd PinnedLaplacian(const Graph& graph) {
  const int n = graph.size();
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  for (const AgentRow& r : graph.rows()) {
    k(r.id - 1, r.id - 1) = r.SelfWeight();
    for (const InLink& link : r.in) k(r.id - 1, link.from - 1) = -link.weight;
  }
  return k;
}

Eigen::VectorXd SourceVector(const Graph& graph) {
  Eigen::VectorXd b(graph.size());
  for (const AgentRow& r : graph.rows()) b(r.id - 1) = r.source_weight;
  return b;
}

std::vector<std::complex<double>> Eigenvalues(const Eigen::MatrixXd& k) {
  std::vector<std::complex<double>> out;
  if (k.isApprox(k.transpose(), 0.0)) {  // symmetric: the real solver is exact and ordered
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(k, Eigen::EigenvaluesOnly);
    for (Eigen::Index i = 0; i < k.rows(); ++i) out.emplace_back(solver.eigenvalues()(i), 0.0);
  } else {
    Eigen::EigenSolver<Eigen::MatrixXd> solver(k, false);
    for (Eigen::Index i = 0; i < k.rows(); ++i) out.push_back(solver.eigenvalues()(i));
  }
  return out;
}

double GammaBar(const std::vector<std::complex<double>>& eigenvalues_of_k) {
  double bar = std::numeric_limits<double>::infinity();
  for (const std::complex<double>& lambda : eigenvalues_of_k) {
    // 2 cos(phi) / m = 2 Re(lambda) / |lambda|^2
    bar = std::min(bar, 2.0 * lambda.real() / std::norm(lambda));
  }
  return bar;
}

}  // namespace dsr
