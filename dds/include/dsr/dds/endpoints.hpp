#pragma once
// Typed writers and readers that count their matches and hand each sample to a callback.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "dsr/dds/participant.hpp"

namespace dsr::dds {


template <typename PubSubType>
class Writer : public fdds::DataWriterListener {
 public:
  using Sample = typename PubSubType::type;

  /// `partitions`: the DDS partitions it writes in (none: the default one).
  Writer(Participant& participant, const std::string& topic, const fdds::DataWriterQos& qos,
         const std::vector<std::string>& partitions = {})
      : participant_(participant), topic_(Described(topic, partitions)) {
    fdds::Topic* t = participant.TopicFor(topic, fdds::TypeSupport(new PubSubType()));
    publisher_ = participant.PublisherIn(partitions);
    writer_ = publisher_->create_datawriter(t, qos, this, fdds::StatusMask::publication_matched());
    if (!writer_)
      throw std::runtime_error("cannot create a writer on " + topic_ + participant.refusal_hint());
    participant.NoteWriter(topic, *writer_);
    participant.NoteEndpoint(writer_, "a writer on " + topic);
  }
  ~Writer() override {
    participant_.ForgetEndpoint(writer_);
    writer_->set_listener(nullptr);
    publisher_->delete_datawriter(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// False if the sample was not written. A write that throws (a shared-memory lock held by a
  /// dead process: Fast DDS waits 1 s for it, then throws) is reported to the participant, and
  /// this writer writes nothing more: each further try would cost another second.
  bool Write(Sample& sample) {
    if (broken_.load()) return false;
    try {
      return writer_->write(&sample);
    } catch (const std::exception& e) {
      broken_.store(true);
      participant_.ReportFailure("writing " + topic_ + " failed: " + e.what());
      return false;
    }
  }
  /// Waits until every matched reliable reader has acknowledged what was written.
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) {
    const auto ms = timeout.count();
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
               static_cast<int32_t>(ms / 1000), static_cast<uint32_t>((ms % 1000) * 1000000))) ==
           ReturnCode_t::RETCODE_OK;
  }
  int matched() const { return matched_.load(); }
  fdds::DataWriter* raw() { return writer_; }

  void on_publication_matched(fdds::DataWriter*,
                              const fdds::PublicationMatchedStatus& status) override {
    matched_.store(status.current_count);
    participant_.signal().Notify();
  }

 private:
  Participant& participant_;
  std::string topic_;
  fdds::Publisher* publisher_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  std::atomic<int> matched_{0};
  std::atomic<bool> broken_{false};
};

/// Calls `on_sample` on the DDS receive thread for every valid sample, in arrival order.
template <typename PubSubType>
class Reader : public fdds::DataReaderListener {
 public:
  using Sample = typename PubSubType::type;
  using Callback = std::function<void(const Sample&)>;
  /// A matched writer went away; the argument is how many remain matched.
  using LeftCallback = std::function<void(int remaining)>;

  /// `partitions`: the DDS partitions it reads in (none: the default one).
  Reader(Participant& participant, const std::string& topic, const fdds::DataReaderQos& qos,
         Callback on_sample, LeftCallback on_writer_left = {}, const std::vector<std::string>& partitions = {})
      : participant_(participant),
        topic_(Described(topic, partitions)),
        on_sample_(std::move(on_sample)),
        on_writer_left_(std::move(on_writer_left)) {
    fdds::Topic* t = participant.TopicFor(topic, fdds::TypeSupport(new PubSubType()));
    fdds::StatusMask mask = fdds::StatusMask::data_available();
    mask << fdds::StatusMask::subscription_matched();
    subscriber_ = participant.SubscriberIn(partitions);
    reader_ = subscriber_->create_datareader(t, qos, this, mask);
    if (!reader_)
      throw std::runtime_error("cannot create a reader on " + topic_ + participant.refusal_hint());
    participant.NoteEndpoint(reader_, "a reader on " + topic);
  }
  /// Deleting the reader waits for a callback in progress: after this, none runs.
  ~Reader() override {
    participant_.ForgetEndpoint(reader_);
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  int matched() const { return matched_.load(); }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    try {  // an exception escaping into the DDS receive thread would abort the process
      while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK)
        if (info.valid_data) on_sample_(sample_);
    } catch (const std::exception& e) {
      participant_.ReportFailure("taking a sample of " + topic_ + " failed: " + e.what());
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& status) override {
    matched_.store(status.current_count);
    if (status.current_count_change < 0 && on_writer_left_) on_writer_left_(status.current_count);
    participant_.signal().Notify();
  }
 private:
  Participant& participant_;
  std::string topic_;
  Callback on_sample_;
  LeftCallback on_writer_left_;
  Sample sample_;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
};

}  // namespace dsr::dds
