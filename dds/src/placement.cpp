#include "dsr/dds/placement.hpp"

#include "dsr/protocol/participant_ids.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dsr::dds {

namespace {

bool IsIpv4(const std::string& text) {
  in_addr address{};
  return inet_pton(AF_INET, text.c_str(), &address) == 1;
}

// A whole non-negative decimal number, or -1.
long NumberOf(const std::string& text) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(text);
}

// The participant ids one WHO of a line names.
std::vector<int> IdsOf(const std::string& who, int agents, const std::string& where) {
  if (who == "source") return {0};
  if (who == "monitor") return {agents + 1, agents + 2};
  const auto dash = who.find('-');
  const long first = NumberOf(who.substr(0, dash));
  const long last = dash == std::string::npos ? first : NumberOf(who.substr(dash + 1));
  if (first < 0 || last < 0)
    throw std::invalid_argument(where + ": '" + who + "': expected source, monitor, an agent id I or a range I-J");
  if (first < 1 || last > agents || first > last)
    throw std::invalid_argument(where + ": '" + who + "': the agents are 1.." + std::to_string(agents));
  std::vector<int> ids;
  for (long id = first; id <= last; ++id) ids.push_back(static_cast<int>(id));
  return ids;
}

}  // namespace

bool Placement::SpansHosts() const { return Hosts().size() > 1; }

std::vector<std::string> Placement::Hosts() const {
  std::vector<std::string> hosts;
  for (const auto& address : address_of)
    if (std::find(hosts.begin(), hosts.end(), address) == hosts.end()) hosts.push_back(address);
  return hosts;
}

void Placement::PlaceHubParticipants(const protocol::ParticipantLayout& layout) {
  for (int id = static_cast<int>(address_of.size()); id < layout.Count(); ++id)
    address_of.push_back(address_of[static_cast<std::size_t>(layout.HomeOf(id))]);
}

std::string WhoIs(int id, int agents) { return protocol::ParticipantLayout(agents, 0).WhoIs(id); }

Placement ParsePlacement(std::istream& in, const std::string& file, int agents) {
  Placement placement;
  placement.agents = agents;
  placement.address_of.assign(static_cast<std::size_t>(agents) + 3, "");
  std::vector<int> line_of(placement.address_of.size(), 0);
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    text = text.substr(0, text.find('#'));
    std::istringstream words(text);
    std::string address;
    if (!(words >> address)) continue;  // blank or comment
    const std::string where = file + ":" + std::to_string(line);
    if (!IsIpv4(address))
      throw std::invalid_argument(where + ": '" + address + "': expected an IPv4 address, then who lives there");
    std::string who;
    int named = 0;
    for (; words >> who; ++named) {
      for (const int id : IdsOf(who, agents, where)) {
        auto& placed = placement.address_of[static_cast<std::size_t>(id)];
        if (!placed.empty())
          throw std::invalid_argument(where + ": " + WhoIs(id, agents) + " is already on " + placed + " (line " +
                                      std::to_string(line_of[static_cast<std::size_t>(id)]) + ")");
        placed = address;
        line_of[static_cast<std::size_t>(id)] = line;
      }
    }
    if (named == 0) throw std::invalid_argument(where + ": " + address + ": who lives there? (source, monitor, I, I-J)");
  }
  if (in.bad()) throw std::invalid_argument(file + ": cannot read it");
  for (int id = 0; id < agents + 2; ++id)
    if (placement.address_of[static_cast<std::size_t>(id)].empty())
      throw std::invalid_argument(file + ": " + WhoIs(id, agents) +
                                  " has no host (place every agent, the source and the monitor)");
  return placement;
}

Placement ReadPlacement(const std::string& path, int agents) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--placement " + path + ": cannot open it");
  return ParsePlacement(in, path, agents);
}

}  // namespace dsr::dds
