#pragma once
// The pinned Laplacian K and the source vector B of the paper's Eq. (5)-(6), and Lemma 1.
#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "dsr/core/graph.hpp"

namespace dsr {

/// K (n x n): K_ii = sum_j a_ij + B_i, K_ij = -a_ij.
Eigen::MatrixXd PinnedLaplacian(const Graph& graph);
/// B (n): B_i = a_is.
Eigen::VectorXd SourceVector(const Graph& graph);
/// The (possibly complex) eigenvalues of K.
std::vector<std::complex<double>> Eigenvalues(const Eigen::MatrixXd& k);
/// Lemma 1: gamma_bar = min_i 2 cos(phi_i) / m_i over the eigenvalues m_i e^{j phi_i} of K.
double GammaBar(const std::vector<std::complex<double>>& eigenvalues_of_k);

}  // namespace dsr
