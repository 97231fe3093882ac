#include "dsr/protocol/drop_ledger.hpp"

#include "dsr/protocol/messages.hpp"

namespace dsr::protocol {

namespace {
const char* const kWhat[DropLedger::kReasons] = {"a conflicting value",   "a step too far ahead",
                                                 "a non-finite value",    "an unexpected sender",
                                                 "a sample of another run", "a sample naming another agent"};
const char* const kCounted[DropLedger::kReasons] = {"conflicting",       "too far ahead",  "not finite",
                                                    "unexpected sender", "of another run",
                                                    "naming another agent than its topic"};
}  // namespace

bool DropLedger::Offer(StepInbox::Offer offer, int sender, std::int64_t step, CommonOutbox& out) {
  using O = StepInbox::Offer;
  Reason reason = kReasons;
  switch (offer) {
    case O::kStored:
      return true;
    case O::kDuplicate:
    case O::kStale:
      ++ignored_;  // republished or late: normal, and harmless
      return true;
    case O::kConflict:
      reason = kConflict;
      break;
    case O::kTooFarAhead:
      reason = kTooFarAhead;
      break;
    case O::kNotFinite:
      reason = kNotFinite;
      break;
    case O::kUnknownSender:
      reason = kUnknownSender;
      break;
  }
  Drop(reason, PeerLabel(sender), step, out);
  return false;
}

void DropLedger::Drop(Reason reason, const std::string& sender, std::int64_t step, CommonOutbox& out) {
  ++dropped_[static_cast<size_t>(reason)];
  if (!first_.empty()) return;
  first_ = name_ + ": dropped " + kWhat[reason] + " from " + sender + " for step " + std::to_string(step);
  out.Warn(first_);
}

std::string DropLedger::Summary() const {
  long long total = 0;
  std::string counts;
  for (int r = 0; r < kReasons; ++r) {
    const long long n = dropped_[static_cast<size_t>(r)];
    if (n == 0) continue;
    total += n;
    counts += (counts.empty() ? "" : ", ") + std::to_string(n) + " " + kCounted[r];
  }
  if (total == 0) return "";
  return name_ + ": dropped " + std::to_string(total) + " bad sample(s) (" + counts + "; also ignored " +
         std::to_string(ignored_) + " repeated or past-step ones); the first: " + first_;
}

}  // namespace dsr::protocol
