#pragma once
// What makes a process one of its run: the run's block of participant ids and ports on this host,
// and the fingerprint every process of the run shares.
#include <cstdint>
#include <memory>
#include <optional>

#include "dsr/core/scenario.hpp"
#include "dsr/core/vector_scenario.hpp"
#include "dsr/dds/port_claim.hpp"
#include "dsr/node/node_options.hpp"

namespace dsr::node {

/// Under --discovery graph with the default participant: this run's block of participant ids on
/// this host (dds::PortClaim, held while the result lives), with options.dds.first_id set to its
/// start. Nothing otherwise. Throws std::runtime_error naming a clash.
std::unique_ptr<dds::PortClaim> ClaimRunPorts(NodeOptions& options, const Graph& graph);

/// The fingerprint every process of a run must share: the scenario and the mode. A vector run
/// (`vector`, whose component x is `scenario`): D and every component too, so processes of
/// different D refuse to run together; a scalar run's is unchanged.
std::uint64_t RunFingerprint(const Scenario& scenario, const NodeOptions& options,
                             const std::optional<VectorScenario>& vector = std::nullopt);

}  // namespace dsr::node
