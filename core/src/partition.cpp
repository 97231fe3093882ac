#include "dsr/core/partition.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace dsr {

namespace {

// The undirected Laplacian, sparse: a process of grid:20x20 builds it in microseconds, where a
// dense 400 x 400 one and its full eigendecomposition took about 45 ms, in each of 400 processes.
Eigen::SparseMatrix<double> UndirectedLaplacian(const Graph& graph) {
  std::vector<Eigen::Triplet<double>> entries;
  for (const AgentRow& r : graph.rows())
    for (const InLink& link : r.in) {
      const int i = r.id - 1, j = link.from - 1;
      for (auto [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
        entries.emplace_back(a, b, -1.0);
        entries.emplace_back(a, a, 1.0);
      }
    }
  Eigen::SparseMatrix<double> laplacian(graph.size(), graph.size());
  laplacian.setFromTriplets(entries.begin(), entries.end());  // duplicates are summed
  return laplacian;
}

// The eigenvectors of the `count` smallest eigenvalues of the Laplacian, by block inverse
// iteration with a Rayleigh-Ritz step (a sparse factorisation, solved a few dozen times). The
// block carries two vectors more than asked for, so the ones asked for converge at the ratio of
// their eigenvalue to the first one left out. Deterministic: a fixed start, a fixed order.
Eigen::MatrixXd LowestEigenvectors(const Eigen::SparseMatrix<double>& laplacian, int count) {
  const Eigen::Index n = laplacian.rows();
  const Eigen::Index block = std::min<Eigen::Index>(n, count + 2);
  // The shift keeps L + shift I positive definite (L has 0 as an eigenvalue) without swamping
  // the small eigenvalues apart, which converge at (lambda_k + shift) / (lambda_(k+1) + shift).
  Eigen::SparseMatrix<double> shifted = laplacian;
  const double shift = 1e-3;
  for (Eigen::Index i = 0; i < n; ++i) shifted.coeffRef(i, i) += shift;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(shifted);
  Eigen::MatrixXd x(n, block);
  for (Eigen::Index i = 0; i < n; ++i)  // a fixed start, with no structure an eigenvector shares
    for (Eigen::Index j = 0; j < block; ++j) x(i, j) = std::cos(1.0 + static_cast<double>((i + 1) * (j + 1)));
  Eigen::VectorXd ritz_values = Eigen::VectorXd::Zero(block);
  Eigen::MatrixXd vectors;
  for (int iteration = 0; iteration < 500; ++iteration) {
    const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(solver.solve(x)).householderQ() *
                              Eigen::MatrixXd::Identity(n, block);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ritz(q.transpose() * (laplacian * q));
    vectors = q * ritz.eigenvectors();  // ordered by Ritz value, smallest first
    const double change = (ritz.eigenvalues() - ritz_values).head(count).cwiseAbs().maxCoeff();
    ritz_values = ritz.eigenvalues();
    x = vectors;
    if (iteration > 0 && change <= 1e-12 * (1.0 + ritz_values(count - 1))) break;
  }
  return vectors.leftCols(count);
}

}  // namespace

std::vector<int> PartitionAgents(const Graph& graph, int parts) {
  const int n = graph.size();
  // Spectral ordering: sort the agents by the Fiedler vector of the undirected graph (the
  // eigenvector of the second smallest Laplacian eigenvalue). Cutting that order into chunks
  // keeps neighbours together: a 5x5 grid splits along a row, cutting 6 of its 40 links.
  const Eigen::MatrixXd lowest = LowestEigenvectors(UndirectedLaplacian(graph), std::min(n, 3));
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
  const Eigen::VectorXd v1 = lowest.col(n > 1 ? 1 : 0);
  const Eigen::VectorXd v2 = lowest.col(n > 2 ? 2 : 0);
  std::vector<int> best = split(v1);
  for (int step = 1; step < 32; ++step) {
    const double angle = M_PI * step / 32.0;
    std::vector<int> candidate = split(std::cos(angle) * v1 + std::sin(angle) * v2);
    if (cut(candidate) < cut(best)) best = std::move(candidate);
  }
  return best;
}

}  // namespace dsr
