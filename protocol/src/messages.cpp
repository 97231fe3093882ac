#include "dsr/protocol/messages.hpp"

namespace dsr::protocol {

StateMsg Leaving(StateMsg last) {
  last.step = kLeavingStep;
  return last;
}

SourceMsg Leaving(SourceMsg last) {
  last.step = kLeavingStep;
  return last;
}

RecordMsg Leaving(RecordMsg last) {
  last.first_step = kLeavingStep;
  last.values.clear();
  return last;
}

std::string PeerLabel(int sender) { return sender == 0 ? "the source" : "agent " + std::to_string(sender); }

}  // namespace dsr::protocol
