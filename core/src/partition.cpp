#include "dsr/core/partition.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace dsr {

std::vector<int> PartitionAgents(const Graph& graph, int parts) {
  const int n = graph.size();
  // Spectral ordering: sort the agents by the Fiedler vector of the undirected graph (the
  // eigenvector of the second smallest Laplacian eigenvalue). Cutting that order into chunks
  // keeps neighbours together: a 5x5 grid splits along a row, cutting 6 of its 40 links.
  Eigen::MatrixXd laplacian = Eigen::MatrixXd::Zero(n, n);
  for (const AgentRow& r : graph.rows())
    for (const InLink& link : r.in) {
      const int i = r.id - 1, j = link.from - 1;
      for (auto [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
        laplacian(a, b) -= 1.0;
        laplacian(a, a) += 1.0;
      }
    }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(laplacian);
  const int groups = std::max(parts, 1);
  auto split = [&](const Eigen::VectorXd& key) {
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    // Ties broken by id, so every process computes the same split.
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b) - 1e-9; });
    std::vector<int> part(static_cast<size_t>(n), 0);
    for (size_t position = 0; position < order.size(); ++position)
      part[static_cast<size_t>(order[position])] =
          static_cast<int>(position * static_cast<size_t>(groups) / order.size());
    return part;
  };
  auto cut = [&](const std::vector<int>& part) {
    int crossing = 0;
    for (const AgentRow& r : graph.rows())
      for (const InLink& link : r.in)
        crossing += part[static_cast<size_t>(r.id - 1)] != part[static_cast<size_t>(link.from - 1)];
    return crossing;
  };
  // Symmetric graphs (grids) have a repeated Fiedler value: any direction in the span of the
  // two lowest non-trivial eigenvectors is as good a key, but their cuts differ. Try a few.
  const Eigen::VectorXd v1 = solver.eigenvectors().col(n > 1 ? 1 : 0);
  const Eigen::VectorXd v2 = solver.eigenvectors().col(n > 2 ? 2 : 0);
  std::vector<int> best = split(v1);
  for (int step = 1; step < 32; ++step) {
    const double angle = M_PI * step / 32.0;
    std::vector<int> candidate = split(std::cos(angle) * v1 + std::sin(angle) * v2);
    if (cut(candidate) < cut(best)) best = std::move(candidate);
  }
  return best;
}

}  // namespace dsr
