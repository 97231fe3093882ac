#include "agent_node.hpp"

#include "dsr/core/number_format.hpp"

#include <iostream>

namespace dsr {

namespace {

std::vector<int> NeighbourIds(const AgentRow& row) {
  std::vector<int> ids;
  for (const InLink& link : row.in) ids.push_back(link.from);
  return ids;
}

constexpr size_t kRecordBatch = 64;  // values per Record sample (the IDL bound)
constexpr auto kRepublishAfter = std::chrono::milliseconds(20);

}  // namespace

AgentNode::AgentNode(const Scenario& scenario, int id, const node::NodeOptions& options,
                     node::Clock::time_point created)
    : name_("agent " + std::to_string(id)),
      id_(id),
      created_(created),
      steps_(scenario.steps),
      options_(options),
      pinned_(scenario.graph.row(id).source_weight != 0.0),
      listeners_(static_cast<int>(scenario.graph.Listeners(id).size()) + (pinned_ ? 1 : 0)),
      participant_(options.dds, "dsr-agent-" + std::to_string(id)),
      control_(participant_, dds::Role::kAgent, static_cast<std::uint32_t>(id),
               scenario.Fingerprint(), false),
      law_(scenario.graph.row(id), scenario.gains,
           scenario.graph.initial()[static_cast<size_t>(id - 1)]),
      neighbours_(NeighbourIds(scenario.graph.row(id)), 0),
      source_({0}, 0),
      gathered_(scenario.graph.row(id).in.size()) {
  const AgentRow& row = law_.row();
  state_writer_ = std::make_unique<dds::Writer<dsr_msgs::AgentStatePubSubType>>(
      participant_, "state/" + std::to_string(id), dds::StreamWriterQos(options.stream));
  if (options.expect_monitor)
    record_writer_ = std::make_unique<dds::Writer<dsr_msgs::RecordPubSubType>>(
        participant_, "record", dds::RecordWriterQos());
  for (const InLink& link : row.in)
    neighbour_readers_.push_back(std::make_unique<dds::Reader<dsr_msgs::AgentStatePubSubType>>(
        participant_, "state/" + std::to_string(link.from), dds::StreamReaderQos(options.stream),
        [this](const dsr_msgs::AgentState& s) { OnNeighbourState(s); }));
  if (pinned_)
    source_reader_ = std::make_unique<dds::Reader<dsr_msgs::SourceValuePubSubType>>(
        participant_, "source", dds::StreamReaderQos(options.stream),
        [this](const dsr_msgs::SourceValue& s) { OnSource(s); });
  state_sample_.run_id(participant_.run_hash());
  state_sample_.agent(static_cast<std::uint32_t>(id));
  record_.run_id(participant_.run_hash());
  record_.agent(static_cast<std::uint32_t>(id));
}

AgentNode::~AgentNode() {
  // The readers' callbacks use the state below: stop them before it goes.
  neighbour_readers_.clear();
  source_reader_.reset();
}

bool AgentNode::BarrierMatched() const {
  if (!control_.Matched() || state_writer_->matched() < listeners_) return false;
  if (record_writer_ && record_writer_->matched() < 1) return false;
  for (const auto& reader : neighbour_readers_)
    if (reader->matched() < 1) return false;
  return !source_reader_ || source_reader_->matched() >= 1;
}

void AgentNode::NoteOffer(StepInbox::Offer offer, const std::string& sender, std::int64_t step) {
  using Offer = StepInbox::Offer;
  if (offer == Offer::kStored || offer == Offer::kDuplicate || offer == Offer::kStale) return;
  ++dropped_;
  if (!problem_.empty()) return;
  static const char* const what[] = {"", "", "a conflicting value", "", "a step too far ahead",
                                     "a non-finite value", "an unexpected sender"};
  problem_ = name_ + ": dropped " + what[static_cast<int>(offer)] + " from " + sender +
             " for step " + std::to_string(step);
  std::cerr << problem_ << std::endl;
}

void AgentNode::OnNeighbourState(const dsr_msgs::AgentState& s) {
  if (s.run_id() != participant_.run_hash()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  NoteOffer(neighbours_.Put(static_cast<int>(s.agent()), s.step(), s.z(), s.z_prev()),
            "agent " + std::to_string(s.agent()), s.step());
  AdvanceLocked();
}

void AgentNode::OnSource(const dsr_msgs::SourceValue& s) {
  if (s.run_id() != participant_.run_hash()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  NoteOffer(source_.Put(0, s.step(), s.zs()), "the source", s.step());
  AdvanceLocked();
}

void AgentNode::AdvanceLocked() {
  if (!started_) return;
  while (law_.state().k < steps_ && neighbours_.Complete() && (!pinned_ || source_.Complete())) {
    neighbours_.Take(gathered_.data());
    double zs = 0.0;
    if (pinned_) source_.Take(&zs);
    law_.Step(gathered_.data(), zs);
    PublishStateLocked();
    last_progress_ = node::Clock::now();
  }
}

void AgentNode::PublishStateLocked() {
  const DsrState& st = law_.state();
  state_sample_.step(st.k);
  state_sample_.z(st.z);
  state_sample_.z_prev(st.z_prev);
  state_sample_.v_prev(st.v_prev);
  state_writer_->Write(state_sample_);
  if (!record_writer_) return;
  if (record_.values().empty()) record_.first_step(st.k);
  record_.values().push_back(st.z);
  if (record_.values().size() == kRecordBatch || st.k == steps_) FlushRecordLocked();
}

void AgentNode::FlushRecordLocked() {
  if (record_.values().empty()) return;
  record_writer_->Write(record_);
  record_.values().clear();
}

std::string AgentNode::StallMessageLocked() const {
  const std::int64_t k = law_.state().k;
  const double waited = std::chrono::duration<double>(options_.timeout).count();
  if (const auto missing = neighbours_.FirstMissing())
    return name_ + ": no state from agent " + std::to_string(*missing) + " for step " +
           std::to_string(k) + " after " + std::to_string(static_cast<int>(waited)) + " s";
  return name_ + ": no source value for step " + std::to_string(k) + " after " +
         std::to_string(static_cast<int>(waited)) + " s";
}

int AgentNode::Fail(const std::string& message) {
  std::cerr << message << std::endl;
  control_.Send(dsr_msgs::ABORT, law_.state().k, message);
  control_.Flush(std::chrono::milliseconds(500));
  return 3;
}

int AgentNode::Run() {
  using namespace std::chrono;
  std::cout << name_ << ": DDS entities created " << FormatShort(node::SecondsSince(created_))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  auto& signal = participant_.signal();
  if (!signal.WaitUntil([&] { return BarrierMatched() || node::StopRequested(); },
                        options_.ready_timeout)) {
    std::string missing;
    if (state_writer_->matched() < listeners_)
      missing += " " + std::to_string(listeners_ - state_writer_->matched()) + " state reader(s);";
    if (record_writer_ && record_writer_->matched() < 1) missing += " the monitor;";
    if (!control_.Matched()) missing += " the source's control topics;";
    for (size_t m = 0; m < neighbour_readers_.size(); ++m)
      if (neighbour_readers_[m]->matched() < 1)
        missing += " agent " + std::to_string(law_.row().in[m].from) + ";";
    if (source_reader_ && source_reader_->matched() < 1) missing += " the source;";
    std::cerr << name_ << ": start barrier not reached: missing" << missing << std::endl;
    return 3;
  }
  control_.Send(dsr_msgs::READY);
  std::cout << name_ << ": endpoints matched " << FormatShort(node::SecondsSince(created_))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  if (!signal.WaitUntil([&] { return control_.go() || control_.abort_reason() || node::StopRequested(); },
                        options_.ready_timeout)) {
    std::cerr << name_ << ": no GO from the source after the start barrier" << std::endl;
    return 3;
  }
  std::cout << name_ << ": GO " << FormatShort(node::SecondsSince(created_))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    started_ = true;
    last_progress_ = node::Clock::now();
    PublishStateLocked();  // Z[0]
    AdvanceLocked();
  }
  bool finished_sent = false;
  auto last_republish = node::Clock::now();
  while (true) {
    if (node::StopRequested()) return 128 + node::StopSignal();
    if (const auto reason = control_.abort_reason()) {
      std::cerr << name_ << ": run aborted: " << *reason << std::endl;
      return 3;
    }
    if (control_.shutdown()) break;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto now = node::Clock::now();
      const bool done = law_.state().k >= steps_;
      if (done && !finished_sent) {
        control_.Send(dsr_msgs::FINISHED, law_.state().k);
        finished_sent = true;
      }
      // A neighbour may have lost our last sample, or may still need it: send it again.
      if (now - last_progress_ > kRepublishAfter && now - last_republish > kRepublishAfter) {
        state_writer_->Write(state_sample_);
        last_republish = now;
      }
      if (!done && now - last_progress_ > options_.timeout) return Fail(StallMessageLocked());
      if (done && now - last_progress_ > options_.timeout + options_.timeout)
        return Fail(name_ + ": finished step " + std::to_string(steps_) +
                    " but no SHUTDOWN from the source");
    }
    signal.WaitUntil([&] { return control_.shutdown() || control_.abort_reason().has_value(); },
                     milliseconds(10));
  }
  return 0;
}

}  // namespace dsr
