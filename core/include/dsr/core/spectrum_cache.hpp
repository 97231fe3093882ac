#pragma once
// The eigenvalues of a large pinned Laplacian, computed once per host and shared by every process
// of a run. Every process validates its scenario (gamma_bar, the stability of beta) from the full
// spectrum of K, a dense O(n^3) solve: 0.15 s at n = 1000 on the 2-core VM, which a run of 1000
// agent processes repeated 1000 times (150 s of CPU, most of its start). The first process to need
// a spectrum computes it and leaves it in a file; the others read it back. A file holds K's
// nonzeros beside the eigenvalues and is used only for exactly that K, so what a process gets is
// bit for bit what Eigenvalues(k) returns.
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace dsr {

/// Below this many agents the solve is cheaper than the file (10 ms at 400).
constexpr int kSpectrumCacheFrom = 300;

/// Eigenvalues(k), from `directory`'s file for k when there is one, else computed and left there
/// for the next process. Any failure to read or write the file falls back to computing.
std::vector<std::complex<double>> CachedEigenvalues(const Eigen::MatrixXd& k,
                                                    const std::string& directory = "/tmp/dsr-spectra");

}  // namespace dsr
