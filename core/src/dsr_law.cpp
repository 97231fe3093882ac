#include "dsr/core/dsr_law.hpp"

#include <utility>

namespace dsr {

DsrAgentLaw::DsrAgentLaw(AgentRow row, DsrGains gains, double z0)
    : DsrAgentLaw(std::move(row), gains, DsrState{0, z0, z0, 0.0}) {}

DsrAgentLaw::DsrAgentLaw(AgentRow row, DsrGains gains, const DsrState& state)
    : row_(std::move(row)),
      gains_(gains),
      self_weight_(row_.SelfWeight()),
      gamma_source_(gains.gamma * row_.source_weight),
      state_(state) {}

double DsrAgentLaw::Step(const double* neighbour_z, double zs) {
  double neighbour_sum = 0.0;  // sum_j a_ij Z_j[k], ascending j
  for (size_t m = 0; m < row_.in.size(); ++m) neighbour_sum += row_.in[m].weight * neighbour_z[m];
  const double v = gains_.gamma * (self_weight_ * state_.z - neighbour_sum);
  const double v_prev = state_.k == 0 ? v : state_.v_prev;
  const double beta = gains_.beta;
  double z_next = state_.z - (v + beta * (v - v_prev)) + beta * (state_.z - state_.z_prev);
  // An agent without a source link never sees Zs: adding 0 * Zs could still flip -0.0 to +0.0.
  if (row_.source_weight != 0.0) z_next += gamma_source_ * zs;
  state_ = DsrState{state_.k + 1, z_next, state_.z, v};
  return z_next;
}

}  // namespace dsr
