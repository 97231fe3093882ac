#include "dsr/node/run_identity.hpp"

#include "dsr/dds/participant.hpp"
#include "dsr/protocol/participant_ids.hpp"

namespace dsr::node {

namespace {
// Ids past the layout in a run's claim, for a second process of one identity (dds::DdsOptions::spare_id).
constexpr int kSpareParticipantIds = 8;
}  // namespace

std::unique_ptr<dds::PortClaim> ClaimRunPorts(NodeOptions& options, const Graph& graph) {
  if (options.dds.discovery != dds::Discovery::kGraph || !options.dds.profile_file.empty()) return nullptr;
  // Over several hosts every host must give a participant the same ports: the domain's first block.
  const int first_id = options.dds.placement.SpansHosts() ? 0 : -1;
  const int ids = dds::LayoutOf(options.dds, graph.size()).Count();
  // On one host every participant binds one address: loopback, or the placement's only host.
  const std::string address = options.dds.placement.empty() ? dds::PortClaim::kLoopback
                                                            : options.dds.placement.address_of.front();
  auto claim = std::make_unique<dds::PortClaim>(options.dds.domain, options.dds.run_id, ids + kSpareParticipantIds,
                                                first_id, dds::PortClaim::kDirectory, address);
  options.dds.first_id = claim->first_id();
  options.dds.claim_file = claim->file();
  options.dds.spare_id = ids;
  return claim;
}

std::uint64_t RunFingerprint(const Scenario& scenario, const NodeOptions& options,
                             const std::optional<VectorScenario>& vector) {
  std::uint64_t components = 0;
  if (vector)  // x is `scenario`; y, z each by its own multiplier, and D by another
    for (int c = 1; c < vector->dim(); ++c)
      components ^= vector->components[static_cast<size_t>(c)].Fingerprint() * (0x94d049bb133111ebull + 2ull * static_cast<std::uint64_t>(c));
  if (vector) components ^= static_cast<std::uint64_t>(vector->dim()) * 0x632be59bd9b4e019ull;
  // Mode and fault policy too: a process that would stop where the others wait breaks the run.
  // --interop too: a process started without it but with the same layout by explicit options
  // is named at the start barrier instead of quietly making the run's promise to other DDS untrue.
  // The hubs' blocks too: a process of another layout would talk to the wrong participants.
  return scenario.Fingerprint() ^ (options.realtime ? 0x9e3779b97f4a7c15ull : 0ull) ^
         (options.wait_on_fault ? 0x5851f42d4c957f2dull : 0ull) ^ (options.per_receiver ? 0xd1b54a32d192ed03ull : 0ull) ^
         (options.interop ? 0x2545f4914f6cdd1dull : 0ull) ^
         static_cast<std::uint64_t>(options.dds.agents_per_hub) * 0xbf58476d1ce4e5b9ull ^ components;
}

}  // namespace dsr::node
