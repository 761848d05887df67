#pragma once
/// @file dds.hpp
/// Typed and raw publish/subscribe over DDS with two interchangeable backends,
/// eProsima Fast DDS and Eclipse Cyclone DDS (C API), chosen at run time.
///
/// Application code sees only CoopTraj's own message types (messages.hpp); the
/// IDL-generated types live inside the backends and are converted there, in one
/// place. Reader listeners only convert and enqueue: processing happens on the
/// application's threads, which `take()` / `wait()` from a bounded queue.
///
/// Raw samples are serialized CDR bytes *including* the 4-byte encapsulation
/// header, exactly as rosbag2 stores them, so a recorder can store them without
/// deserialising and a player can publish them again on either vendor.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::dds {

/// DDS implementation.
enum class Vendor { kFastDds, kCycloneDds };

/// "fastdds" / "cyclonedds".
const char* to_string(Vendor vendor) noexcept;
/// Parses "fastdds" or "cyclonedds"; throws cooptraj::ConfigError otherwise.
Vendor parse_vendor(std::string_view name);

/// Named QoS profiles. Sensor streams are best-effort keep-last; tracks,
/// status and anything that is recorded is reliable. A keep-last writer
/// overwrites samples its readers have not acknowledged yet, so a burst faster
/// than a reader can take loses samples; "reliable_keep_all" writers block
/// instead (flow control), which is what a lossless recording needs.
enum class QosProfile {
  kSensorStream,     ///< "sensor_stream": best effort, keep last 10, volatile
  kReliable,         ///< "reliable": reliable, keep last 100, volatile
  kReliableKeepAll,  ///< "reliable_keep_all": reliable, keep all (bounded), write blocks when full
};

/// "sensor_stream" / "reliable" / "reliable_keep_all".
const char* to_string(QosProfile profile) noexcept;
/// Parses a profile name; throws cooptraj::ConfigError on an unknown name.
QosProfile parse_qos_profile(std::string_view name);

/// The QoS a profile stands for. Both backends build their endpoints from this
/// table (Fast DDS may override it by XML profiles of the same name, see README).
struct QosSettings {
  bool reliable = true;
  int history_depth = 100;                 ///< keep-last depth [samples]; unused with keep_all
  /// Keep every sample until all readers acknowledged it (writer) or the app
  /// took it (reader), up to `max_samples`; a full writer blocks in write()
  /// for at most `max_blocking_ns`, then the write fails with kUnavailable.
  bool keep_all = false;
  int max_samples = 0;                     ///< keep-all bound [samples]
  DurationNs max_blocking_ns = 100 * kNsPerMs;  ///< reliable write blocking limit
  /// Fast DDS writers' heartbeat period (Cyclone adapts its own): how soon
  /// lost fragments are repaired and acknowledgements come back.
  DurationNs heartbeat_period_ns = 200 * kNsPerMs;
  bool transient_local = false;            ///< durability
  DurationNs liveliness_lease_ns = 2 * kNsPerSecond;  ///< automatic liveliness lease
};

/// The settings of a named profile.
QosSettings qos_settings(QosProfile profile) noexcept;

/// The message types that travel over DDS.
enum class MessageType { kDetectionArray, kEgoState, kVehicleState, kTrackArray, kAgentStatus, kCompressedImage };

/// DDS type name on the wire, e.g. "cooptraj_msgs::msg::DetectionArray".
const char* dds_type_name(MessageType type) noexcept;
/// ROS-style type name, e.g. "cooptraj_msgs/msg/DetectionArray" (rosbag2).
const char* ros_type_name(MessageType type) noexcept;
/// The DDS type name ROS 2 gives the type, e.g. "cooptraj_msgs::msg::dds_::DetectionArray_".
std::string ros2_dds_type_name(MessageType type);
/// The topic name on the wire: `topic` itself, or with ROS 2 naming ROS 2's
/// "rt/" prefix ("cooptraj/tracks" -> "rt/cooptraj/tracks"; a leading '/' is dropped).
std::string wire_topic_name(std::string_view topic, bool ros2_naming);
/// Finds a type by its DDS or ROS-style name.
std::optional<MessageType> message_type_from_name(std::string_view name) noexcept;

/// Maps a domain message struct to its MessageType.
template <typename T>
struct MessageTraits;
template <> struct MessageTraits<DetectionArray> { static constexpr MessageType kType = MessageType::kDetectionArray; };
template <> struct MessageTraits<EgoState> { static constexpr MessageType kType = MessageType::kEgoState; };
template <> struct MessageTraits<VehicleState> { static constexpr MessageType kType = MessageType::kVehicleState; };
template <> struct MessageTraits<TrackArray> { static constexpr MessageType kType = MessageType::kTrackArray; };
template <> struct MessageTraits<AgentStatus> { static constexpr MessageType kType = MessageType::kAgentStatus; };
template <> struct MessageTraits<CompressedImage> { static constexpr MessageType kType = MessageType::kCompressedImage; };

namespace detail {
Status decode_cdr(MessageType type, std::span<const std::uint8_t> cdr, void* message);
Result<std::vector<std::uint8_t>> encode_cdr(MessageType type, const void* message);
}  // namespace detail

/// Deserialises the CDR bytes of one sample (with the 4-byte encapsulation
/// header, as rosbag2 stores them) into its domain struct, without a
/// participant: offline processing of recorded DDS traffic. kInvalidArgument
/// when the bytes do not form a sample of the type.
template <typename T>
[[nodiscard]] Result<T> decode_cdr(std::span<const std::uint8_t> cdr) {
  T message;
  if (Status s = detail::decode_cdr(MessageTraits<T>::kType, cdr, &message); !s) return s;
  return message;
}

/// Serialises a domain struct to CDR with its encapsulation header (what a
/// writer puts on the wire and a recorder stores).
template <typename T>
[[nodiscard]] Result<std::vector<std::uint8_t>> encode_cdr(const T& message) {
  return detail::encode_cdr(MessageTraits<T>::kType, &message);
}

/// DDS Security with the OMG DDS Security 1.1 builtin plugins on both vendors:
/// authentication builtin.PKI-DH, access control builtin.Access-Permissions,
/// cryptography builtin.AES-GCM-GMAC. A secure participant talks only to
/// participants that authenticate against the same identity CA, within what
/// the governance and its permissions allow. Certificates and keys are PEM
/// files (ECDSA P-256 or RSA); governance and permissions are XML documents
/// S/MIME-signed by the permissions CA (deploy/security/make-pki.sh makes a
/// test set). Secure participants of Fast DDS 2.9 and Cyclone DDS 0.10 do not
/// authenticate each other (see Participant::security_problems).
struct SecurityConfig {
  bool enabled = false;                        ///< false: plain RTPS, every other field unused
  std::filesystem::path identity_ca;           ///< identity CA certificate (PEM)
  std::filesystem::path identity_certificate;  ///< this participant's certificate (PEM), signed by identity_ca
  std::filesystem::path private_key;           ///< the certificate's private key (PEM, not encrypted)
  std::filesystem::path permissions_ca;        ///< permissions CA certificate (PEM)
  std::filesystem::path governance;            ///< domain governance XML, S/MIME-signed by permissions_ca
  std::filesystem::path permissions;           ///< this participant's permissions XML, S/MIME-signed by permissions_ca
};

/// One file of a SecurityConfig: its YAML key (below `dds.security`) and path.
struct SecurityFile {
  const char* key;                        ///< "identity_ca", "identity_certificate", ...
  const std::filesystem::path* path;      ///< the field in the SecurityConfig
};
/// The six files of `config`, in declaration order; the pointers view `config`.
[[nodiscard]] std::vector<SecurityFile> security_files(const SecurityConfig& config);
/// What is wrong with one file of an enabled SecurityConfig.
struct SecurityFileProblem {
  const char* key;      ///< its YAML key below `dds.security`, e.g. "permissions"
  std::string message;  ///< "file '/etc/x/p.p7s' does not exist" or "must be set when security is enabled"
};
/// The first file of an enabled `config` that is unset or missing (its path
/// in the message); nullopt when all six exist or security is off.
[[nodiscard]] std::optional<SecurityFileProblem> security_file_problem(const SecurityConfig& config);
/// "identity_ca '/a/ca.pem', identity_certificate '/a/cert.pem', ...": the
/// files of `config` for a message about a participant that refused them.
[[nodiscard]] std::string security_files_text(const SecurityConfig& config);

/// How to create a participant.
struct ParticipantConfig {
  Vendor vendor = Vendor::kFastDds;
  int domain_id = 0;        ///< 0..232
  /// Vendor configuration file: a Fast DDS XML profiles file or a Cyclone DDS
  /// XML configuration. Empty = the vendor's built-in defaults (all interfaces).
  std::string config_file;
  /// ROS 2 naming on the wire: topics "rt/<topic>", types
  /// "cooptraj_msgs::msg::dds_::<Type>_", as ROS 2 nodes with the cooptraj_msgs
  /// package name them. Participants match only others of the same naming.
  bool ros2_naming = false;
  /// Fast DDS only: the participant profile to use from `config_file`.
  std::string fastdds_participant_profile = "cooptraj_participant";
  std::string participant_name = "cooptraj";
  /// DDS Security; off by default.
  SecurityConfig security;
};

/// Metadata of a received sample.
struct SampleInfo {
  TimestampNs source_stamp_ns = 0;     ///< the writer's source timestamp
  TimestampNs reception_stamp_ns = 0;  ///< when the sample reached this reader (system clock)
  std::string writer_id;               ///< writer GUID, 32 lower-case hex digits
};

/// A received typed sample.
template <typename T>
struct Received {
  T message;
  SampleInfo info;
};

/// A received serialized sample: CDR including its 4-byte encapsulation header.
struct RawSample {
  std::vector<std::uint8_t> cdr;
  SampleInfo info;
};

/// A matched writer became alive or lost its liveliness (process died, stalled).
struct LivelinessEvent {
  std::string writer_id;         ///< writer GUID as in SampleInfo::writer_id
  bool alive = false;            ///< true: became alive, false: lost
  TimestampNs stamp_ns = 0;      ///< when the reader noticed (system clock)
};

/// Counters of one reader.
struct ReaderStats {
  std::uint64_t received = 0;             ///< samples taken from DDS
  std::uint64_t dropped_queue_full = 0;   ///< oldest samples dropped because the app was slow
  std::uint64_t conversion_errors = 0;    ///< samples that could not be converted
  /// Samples whose CDR did not deserialize as the type (dropped): counted by
  /// Fast DDS readers, per participant and type; Cyclone DDS drops them uncounted.
  std::uint64_t malformed = 0;
};

namespace detail {

/// Backend side of a writer.
class WriterEndpoint {
 public:
  virtual ~WriterEndpoint() = default;
  /// `message` points to the domain struct of the endpoint's MessageType.
  virtual Status write(const void* message, TimestampNs source_stamp_ns) = 0;
  virtual Status write_raw(std::span<const std::uint8_t> cdr, TimestampNs source_stamp_ns) = 0;
  [[nodiscard]] virtual int matched_readers() const = 0;
};

/// Where a backend reader delivers what it takes; called on middleware threads.
class ReaderSink {
 public:
  virtual ~ReaderSink() = default;
  /// `message` points to a domain struct of the reader's MessageType; it may be moved from.
  virtual void deliver(void* message, SampleInfo&& info) = 0;
  virtual void deliver_raw(RawSample&& sample) = 0;
  virtual void liveliness_changed(LivelinessEvent&& event) = 0;
  virtual void conversion_failed() = 0;
};

/// Backend side of a reader.
class ReaderEndpoint {
 public:
  virtual ~ReaderEndpoint() = default;
  [[nodiscard]] virtual int matched_writers() const = 0;
  /// See ReaderStats::malformed.
  [[nodiscard]] virtual std::uint64_t malformed_samples() const { return 0; }
};

}  // namespace detail

/// A DDS domain participant of one vendor. Thread-safe. Publishers and
/// subscribers created on it must be destroyed before it (declare the
/// participant first).
class Participant {
 public:
  /// Creates a participant; throws cooptraj::DdsError (middleware refused, e.g.
  /// security files it cannot use: the message names them) or
  /// cooptraj::ConfigError (bad domain id, unreadable config file, a security
  /// file unset or missing) naming the cause.
  static std::unique_ptr<Participant> create(const ParticipantConfig& config);

  virtual ~Participant() = default;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  [[nodiscard]] virtual Vendor vendor() const noexcept = 0;
  [[nodiscard]] virtual int domain_id() const noexcept = 0;

  /// With security on: one line per failed secure handshake with a peer of
  /// the other vendor. Secure Fast DDS 2.9 and Cyclone DDS 0.10 participants
  /// fail the handshake that Fast DDS starts (Cyclone DDS cannot decode Fast
  /// DDS's Diffie-Hellman public key) and pass the one Cyclone DDS starts. A
  /// Fast DDS participant names each Cyclone DDS peer (vendor id in discovery)
  /// that has not authenticated 3 s after discovery; a Cyclone DDS participant
  /// reports, once per domain, a handshake that failed on that key (seen in
  /// Cyclone's log, which it still writes to stderr). Each line is also logged
  /// once as an error on the "dds" logger.
  [[nodiscard]] virtual std::vector<std::string> security_problems() const { return {}; }

  /// Backend hooks used by Publisher / Subscriber; throw cooptraj::DdsError.
  virtual std::unique_ptr<detail::WriterEndpoint> create_writer(MessageType type, const std::string& topic,
                                                                QosProfile profile) = 0;
  virtual std::unique_ptr<detail::ReaderEndpoint> create_reader(MessageType type, const std::string& topic,
                                                                QosProfile profile, detail::ReaderSink& sink,
                                                                bool raw) = 0;

 protected:
  Participant() = default;
};

/// A bounded, thread-safe FIFO that drops its oldest item when full, or
/// makes the producer wait for room (push_or_wait).
template <typename Item>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}

  /// Adds an item; returns false if the oldest item had to be dropped.
  bool push(Item&& item) {
    bool dropped = false;
    {
      std::lock_guard lock(mutex_);
      if (items_.size() >= capacity_) {
        items_.pop_front();
        dropped = true;
      }
      items_.push_back(std::move(item));
    }
    cv_.notify_all();
    return !dropped;
  }
  /// Adds an item, waiting while the queue is full; returns false (item
  /// dropped) only when the queue was closed meanwhile.
  bool push_or_wait(Item&& item) {
    {
      std::unique_lock lock(mutex_);
      room_cv_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
      if (closed_) return false;
      items_.push_back(std::move(item));
    }
    cv_.notify_all();
    return true;
  }
  /// Releases every waiting producer; later push_or_wait calls drop.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    room_cv_.notify_all();
  }
  std::optional<Item> pop() {
    std::optional<Item> item;
    {
      std::lock_guard lock(mutex_);
      if (items_.empty()) return std::nullopt;
      item.emplace(std::move(items_.front()));
      items_.pop_front();
    }
    room_cv_.notify_all();
    return item;
  }
  std::vector<Item> pop_all(std::size_t max_items) {
    std::vector<Item> out;
    {
      std::lock_guard lock(mutex_);
      while (!items_.empty() && out.size() < max_items) {
        out.push_back(std::move(items_.front()));
        items_.pop_front();
      }
    }
    if (!out.empty()) room_cv_.notify_all();
    return out;
  }
  /// Waits until the queue is non-empty or `timeout` passes; true if non-empty.
  bool wait(std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return !items_.empty(); });
  }
  [[nodiscard]] std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;       ///< an item arrived
  std::condition_variable room_cv_;  ///< an item left, or the queue closed
  std::deque<Item> items_;
  bool closed_ = false;
};

/// What a subscriber does when its queue is full.
enum class Overflow {
  kDropOldest,  ///< drop the oldest queued sample (live processing wants the newest)
  /// Hold the middleware's delivery thread until the app takes a sample: with
  /// a reliable keep-all profile the back-pressure reaches the writer, which
  /// blocks, and nothing is lost (recording).
  kBlock,
};

/// Options of a subscriber.
struct SubscriberOptions {
  std::size_t queue_capacity = 1000;  ///< samples kept for the app
  Overflow overflow = Overflow::kDropOldest;
};

namespace detail {

/// Queue, counters and liveliness events shared by typed and raw subscribers.
template <typename Item>
class SubscriberBase : public ReaderSink {
 public:
  explicit SubscriberBase(const SubscriberOptions& options)
      : queue_(options.queue_capacity), overflow_(options.overflow) {}

  void liveliness_changed(LivelinessEvent&& event) override {
    std::lock_guard lock(mutex_);
    liveliness_.push_back(std::move(event));
  }
  void conversion_failed() override {
    std::lock_guard lock(mutex_);
    ++stats_.conversion_errors;
  }

 protected:
  void enqueue(Item&& item) {
    const bool kept =
        overflow_ == Overflow::kBlock ? queue_.push_or_wait(std::move(item)) : queue_.push(std::move(item));
    std::lock_guard lock(mutex_);
    ++stats_.received;
    if (!kept) ++stats_.dropped_queue_full;
  }

 public:
  /// The oldest queued sample, if any.
  std::optional<Item> take() { return queue_.pop(); }
  /// Up to `max_items` queued samples, oldest first.
  std::vector<Item> take_all(std::size_t max_items = SIZE_MAX) { return queue_.pop_all(max_items); }
  /// Waits up to `timeout` for a sample; true if one is queued.
  bool wait(std::chrono::nanoseconds timeout) { return queue_.wait(timeout); }
  /// Liveliness changes of matched writers since the last call.
  std::vector<LivelinessEvent> take_liveliness_events() {
    std::lock_guard lock(mutex_);
    std::vector<LivelinessEvent> out;
    out.swap(liveliness_);
    return out;
  }
  [[nodiscard]] ReaderStats stats() const {
    std::lock_guard lock(mutex_);
    ReaderStats s = stats_;
    if (endpoint_) s.malformed = endpoint_->malformed_samples();
    return s;
  }
  [[nodiscard]] int matched_writers() const { return endpoint_ ? endpoint_->matched_writers() : 0; }

 protected:
  /// Derived destructors call this first: a delivery waiting for room
  /// returns, so the endpoint can wait for its callbacks to finish.
  void stop_endpoint() {
    queue_.close();
    endpoint_.reset();
  }

  BoundedQueue<Item> queue_;
  Overflow overflow_;
  mutable std::mutex mutex_;
  ReaderStats stats_;
  std::vector<LivelinessEvent> liveliness_;
  // Declared last: destroyed first, so no delivery reaches a dead queue.
  std::unique_ptr<ReaderEndpoint> endpoint_;
};

}  // namespace detail

/// Publishes domain messages of type T on one topic.
template <typename T>
class Publisher {
 public:
  Publisher(Participant& participant, const std::string& topic, QosProfile profile)
      : endpoint_(participant.create_writer(MessageTraits<T>::kType, topic, profile)) {}

  /// Publishes `message`; `source_stamp_ns` = 0 lets the middleware stamp it.
  Status publish(const T& message, TimestampNs source_stamp_ns = 0) {
    return endpoint_->write(&message, source_stamp_ns);
  }
  [[nodiscard]] int matched_readers() const { return endpoint_->matched_readers(); }

 private:
  std::unique_ptr<detail::WriterEndpoint> endpoint_;
};

/// Subscribes to domain messages of type T on one topic.
template <typename T>
class Subscriber final : public detail::SubscriberBase<Received<T>> {
 public:
  Subscriber(Participant& participant, const std::string& topic, QosProfile profile,
             SubscriberOptions options = {})
      : detail::SubscriberBase<Received<T>>(options) {
    this->endpoint_ = participant.create_reader(MessageTraits<T>::kType, topic, profile, *this, false);
  }
  ~Subscriber() override { this->stop_endpoint(); }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

 private:
  void deliver(void* message, SampleInfo&& info) override {
    this->enqueue(Received<T>{std::move(*static_cast<T*>(message)), std::move(info)});
  }
  void deliver_raw(RawSample&& /*sample*/) override {}
};

/// Publishes serialized CDR samples of one message type (replay).
class RawPublisher {
 public:
  RawPublisher(Participant& participant, MessageType type, const std::string& topic, QosProfile profile)
      : endpoint_(participant.create_writer(type, topic, profile)) {}

  /// Publishes `cdr` (with its encapsulation header). Bytes that do not form a
  /// valid sample of the type may be rejected with kInvalidArgument.
  Status publish(std::span<const std::uint8_t> cdr, TimestampNs source_stamp_ns = 0) {
    return endpoint_->write_raw(cdr, source_stamp_ns);
  }
  [[nodiscard]] int matched_readers() const { return endpoint_->matched_readers(); }

 private:
  std::unique_ptr<detail::WriterEndpoint> endpoint_;
};

/// Takes serialized CDR samples of one message type without deserialising them (recording).
class RawSubscriber final : public detail::SubscriberBase<RawSample> {
 public:
  RawSubscriber(Participant& participant, MessageType type, const std::string& topic, QosProfile profile,
                SubscriberOptions options = {})
      : detail::SubscriberBase<RawSample>(options) {
    endpoint_ = participant.create_reader(type, topic, profile, *this, true);
  }
  ~RawSubscriber() override { stop_endpoint(); }
  RawSubscriber(const RawSubscriber&) = delete;
  RawSubscriber& operator=(const RawSubscriber&) = delete;

 private:
  void deliver(void* /*message*/, SampleInfo&& /*info*/) override {}
  void deliver_raw(RawSample&& sample) override { enqueue(std::move(sample)); }
};

/// 16 GUID bytes as 32 lower-case hex digits.
std::string guid_to_string(const std::uint8_t (&bytes)[16]);

}  // namespace cooptraj::dds
