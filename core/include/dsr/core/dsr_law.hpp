#pragma once
// The DSR update of one agent (the paper's Eq. (22)): the single implementation used by the
// reference simulator and by every agent process, so both produce the same bits.
#include <cstdint>
#include <vector>

#include "dsr/core/graph.hpp"

namespace dsr {

struct DsrGains {
  double gamma = 0.0;  ///< update gain
  double beta = 0.0;   ///< DSR gain; 0 is the standard consensus law
};

/// The state an agent carries from step to step: Z_i[k], Z_i[k-1], v_i[k-1] and k.
struct DsrState {
  std::int64_t k = 0;
  double z = 0.0;
  double z_prev = 0.0;
  double v_prev = 0.0;  ///< meaningless at k = 0, where v[-1] = v[0] is used
};

class DsrAgentLaw {
 public:
  /// Starts at k = 0 with Z[-1] = Z[0] = z0 and v[-1] = v[0].
  DsrAgentLaw(AgentRow row, DsrGains gains, double z0);
  /// Continues from a state held elsewhere (a resumed agent).
  DsrAgentLaw(AgentRow row, DsrGains gains, const DsrState& state);

  /// One step k -> k+1. `neighbour_z[m]` is Z_j[k] of row().in[m] (ascending id), `zs` is Zs[k]
  /// (not read when B_i = 0).
  /// v_i[k] = gamma K_i Z[k];
  /// Z_i[k+1] = Z_i[k] - (v_i[k] + beta (v_i[k] - v_i[k-1])) + beta (Z_i[k] - Z_i[k-1])
  ///            + gamma B_i Zs[k].
  double Step(const double* neighbour_z, double zs);
  double Step(const std::vector<double>& neighbour_z, double zs) {
    return Step(neighbour_z.data(), zs);
  }

  const DsrState& state() const { return state_; }
  const AgentRow& row() const { return row_; }
  const DsrGains& gains() const { return gains_; }
  /// A new beta from the next Step on (a beta schedule, --beta adaptive): the state carries
  /// Z[k-1] and v[k-1], which do not depend on beta, so the switch needs nothing else.
  void set_beta(double beta) { gains_.beta = beta; }

 private:
  AgentRow row_;
  DsrGains gains_;
  double self_weight_;         // K_ii
  double gamma_source_;        // gamma B_i
  DsrState state_;
};

}  // namespace dsr
