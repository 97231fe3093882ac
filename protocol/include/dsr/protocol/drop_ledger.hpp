#pragma once
// An agent's account of the samples it refused: counted by reason, the first one reported at
// once, a summary at the end. Repeats and past steps are normal traffic, counted apart.
#include <array>
#include <cstdint>
#include <string>

#include "dsr/core/inbox.hpp"
#include "dsr/protocol/effects.hpp"

namespace dsr::protocol {

class DropLedger {
 public:
  /// Why a sample was dropped: the inbox's refusals, then what the agent checks before the inbox.
  enum Reason { kConflict, kTooFarAhead, kNotFinite, kUnknownSender, kOtherRun, kWrongTopic, kReasons };

  /// `name` prefixes its lines ("agent 3").
  explicit DropLedger(std::string name) : name_(std::move(name)) {}
  /// Counts what the inbox said of a sample from `sender` (0: the source); true if the sample
  /// was good (stored, or a harmless repeat).
  bool Offer(StepInbox::Offer offer, int sender, std::int64_t step, CommonOutbox& out);
  /// Counts a dropped sample; the first drop of the run is reported in `out`.
  void Drop(Reason reason, const std::string& sender, std::int64_t step, CommonOutbox& out);
  /// "" if nothing was dropped.
  std::string Summary() const;
  long long dropped(Reason reason) const { return dropped_[static_cast<size_t>(reason)]; }

 private:
  std::string name_;
  std::array<long long, kReasons> dropped_{};
  long long ignored_ = 0;
  std::string first_;
};

}  // namespace dsr::protocol
