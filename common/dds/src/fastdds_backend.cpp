// Fast DDS backend: fastddsgen-generated types, converted to and from the
// domain structs here and nowhere else.

#include "fastdds_backend.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/log/logging.hpp"
#include "cooptraj_msgsPubSubTypes.h"
#include "callback_guard.hpp"
#include "message_fields.hpp"

namespace cooptraj::dds::detail {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace gen = cooptraj_msgs::msg;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

// ---- conversions domain <-> generated ------------------------------------

#define FD_TO_SCALAR(f) out.f(to_wire(in.f));
#define FD_TO_STRING(f) out.f(in.f);
#define FD_TO_ARRAY(f) std::copy(in.f.begin(), in.f.end(), out.f().begin());
#define FD_TO_STRUCT(f) to_dds(in.f, out.f());
#define FD_TO_SEQ(f)                                                     \
  out.f().resize(in.f.size());                                           \
  for (std::size_t i = 0; i < in.f.size(); ++i) to_dds(in.f[i], out.f()[i]);

#define FD_TO_BYTES(f) out.f(in.f);

#define FD_FROM_SCALAR(f) from_wire(out.f, in.f());
#define FD_FROM_STRING(f) out.f = in.f();
#define FD_FROM_ARRAY(f) std::copy(in.f().begin(), in.f().end(), out.f.begin());
#define FD_FROM_STRUCT(f) from_dds(in.f(), out.f);
#define FD_FROM_SEQ(f)                                                   \
  out.f.resize(in.f().size());                                           \
  for (std::size_t i = 0; i < in.f().size(); ++i) from_dds(in.f()[i], out.f[i]);

#define FD_FROM_BYTES(f) out.f = in.f();

#define FD_DEFINE_CONVERSIONS(Type)                                                                    \
  [[maybe_unused]] void to_dds(const cooptraj::Type& in, gen::Type& out) {                             \
    COOPTRAJ_FIELDS_##Type(FD_TO_SCALAR, FD_TO_STRING, FD_TO_ARRAY, FD_TO_STRUCT, FD_TO_SEQ, FD_TO_BYTES)           \
  }                                                                                                    \
  [[maybe_unused]] void from_dds(const gen::Type& in, cooptraj::Type& out) {                           \
    COOPTRAJ_FIELDS_##Type(FD_FROM_SCALAR, FD_FROM_STRING, FD_FROM_ARRAY, FD_FROM_STRUCT, FD_FROM_SEQ, FD_FROM_BYTES) \
  }

COOPTRAJ_FOR_EACH_STRUCT(FD_DEFINE_CONVERSIONS)

// ---- a topic type that carries either a generated sample or raw CDR ------

template <typename Gen>
struct Envelope {
  bool raw = false;
  Gen typed;
  std::vector<std::uint8_t> bytes;  // CDR with encapsulation header
};

/// Wraps the generated PubSubType: typed samples are (de)serialized by it, raw
/// samples are copied as they are. One registered type serves both, because a
/// participant cannot register two types under the same name.
template <typename Gen, typename PubSub>
class HybridType final : public fdds::TopicDataType {
 public:
  using Data = Envelope<Gen>;

  explicit HybridType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = inner_.m_typeSize;
    m_isGetKeyDefined = false;
  }

  bool serialize(void* data, SerializedPayload_t* payload) override {
    auto* envelope = static_cast<Data*>(data);
    if (!envelope->raw) return inner_.serialize(&envelope->typed, payload);
    const auto size = static_cast<std::uint32_t>(envelope->bytes.size());
    if (size < 4 || payload->max_size < size) return false;
    std::memcpy(payload->data, envelope->bytes.data(), size);
    payload->length = size;
    payload->encapsulation = (envelope->bytes[1] & 0x01) != 0 ? CDR_LE : CDR_BE;
    return true;
  }

  bool deserialize(SerializedPayload_t* payload, void* data) override {
    auto* envelope = static_cast<Data*>(data);
    if (envelope->raw) {
      envelope->bytes.assign(payload->data, payload->data + payload->length);
      return true;
    }
    bool ok = false;
    try {
      ok = inner_.deserialize(payload, &envelope->typed);
    } catch (const std::exception&) {  // e.g. bad_alloc on a garbage sequence length
    }
    if (!ok) malformed_.fetch_add(1, std::memory_order_relaxed);
    return ok;
  }

  /// Received samples that did not deserialize (Fast DDS drops them).
  [[nodiscard]] std::uint64_t malformed() const noexcept { return malformed_.load(std::memory_order_relaxed); }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    auto* envelope = static_cast<Data*>(data);
    if (envelope->raw) {
      const auto size = static_cast<std::uint32_t>(envelope->bytes.size());
      return [size] { return size; };
    }
    return inner_.getSerializedSizeProvider(&envelope->typed);
  }

  void* createData() override { return new Data(); }
  void deleteData(void* data) override { delete static_cast<Data*>(data); }
  bool getKey(void* /*data*/, eprosima::fastrtps::rtps::InstanceHandle_t* /*handle*/,
              bool /*force_md5*/) override {
    return false;
  }

  /// True if `cdr` deserializes as a sample of the type.
  bool validate(std::span<const std::uint8_t> cdr) {
    SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
    std::memcpy(payload.data, cdr.data(), cdr.size());
    payload.length = static_cast<std::uint32_t>(cdr.size());
    Gen sample;
    try {
      return inner_.deserialize(&payload, &sample);
    } catch (const std::exception&) {
      return false;
    }
  }

 private:
  PubSub inner_;
  std::atomic<std::uint64_t> malformed_{0};
};

std::string guid_string(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::uint8_t bytes[16];
  std::copy(guid.guidPrefix.value, guid.guidPrefix.value + 12, bytes);
  std::copy(guid.entityId.value, guid.entityId.value + 4, bytes + 12);
  return guid_to_string(bytes);
}

std::string handle_string(const fdds::InstanceHandle_t& handle) {
  std::uint8_t bytes[16];
  for (std::size_t i = 0; i < 16; ++i) bytes[i] = handle.value[i];
  return guid_to_string(bytes);
}

TimestampNs to_ns(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<TimestampNs>(t.seconds()) * kNsPerSecond + static_cast<TimestampNs>(t.nanosec());
}

eprosima::fastrtps::Duration_t duration(DurationNs ns) {
  return {static_cast<std::int32_t>(ns / kNsPerSecond), static_cast<std::uint32_t>(ns % kNsPerSecond)};
}

void set_history(const QosSettings& s, fdds::HistoryQosPolicy& history, fdds::ResourceLimitsQosPolicy& limits) {
  if (s.keep_all) {
    history.kind = fdds::KEEP_ALL_HISTORY_QOS;
    limits.max_samples = s.max_samples;
    limits.max_samples_per_instance = s.max_samples;
    limits.allocated_samples = std::min(s.max_samples, 100);
  } else {
    history.kind = fdds::KEEP_LAST_HISTORY_QOS;
    history.depth = s.history_depth;
  }
}

fdds::DataWriterQos writer_qos(const QosSettings& s) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = s.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = s.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  set_history(s, qos.history(), qos.resource_limits());
  qos.reliability().max_blocking_time = duration(s.max_blocking_ns);
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = duration(s.liveliness_lease_ns);
  qos.liveliness().announcement_period = duration(s.liveliness_lease_ns / 3);
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Synchronous: write() sends every fragment of a sample before it returns.
  // An asynchronous writer's sender thread piggybacks a HEARTBEAT between the
  // fragments of a large sample; a Cyclone DDS reader that takes it as its
  // first heartbeat syncs to the sample's sequence number and discards the
  // half-assembled sample (about every other new match lost one 70 kB frame).
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  // Heartbeat often (default 3 s) so that lost fragments of large samples are repaired quickly.
  qos.reliable_writer_qos().times.heartbeatPeriod = duration(s.heartbeat_period_ns);
  return qos;
}

fdds::DataReaderQos reader_qos(const QosSettings& s) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = s.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = s.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  set_history(s, qos.history(), qos.resource_limits());
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = duration(s.liveliness_lease_ns);
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return qos;
}

std::string writer_profile_name(QosProfile p) { return std::string("cooptraj_") + to_string(p) + "_writer"; }
std::string reader_profile_name(QosProfile p) { return std::string("cooptraj_") + to_string(p) + "_reader"; }

// ---- participant ---------------------------------------------------------

template <typename DomainT, typename Gen, typename PubSub>
class FastWriter final : public WriterEndpoint {
 public:
  FastWriter(fdds::Publisher* publisher, fdds::Topic* topic, HybridType<Gen, PubSub>* type,
             const fdds::DataWriterQos& qos)
      : publisher_(publisher),
        type_(type),
        keep_all_(qos.history().kind == fdds::KEEP_ALL_HISTORY_QOS &&
                  qos.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS),
        max_blocking_ns_(qos.reliability().max_blocking_time.to_ns()) {
    hand_over(&listener_);
    writer_ = publisher_->create_datawriter(topic, qos, &listener_, fdds::StatusMask::publication_matched());
    if (writer_ == nullptr) throw DdsError("Fast DDS refused to create a writer on topic '" + topic->get_name() + "'");
  }
  ~FastWriter() override {
    writer_->set_listener(nullptr);
    publisher_->delete_datawriter(writer_);
  }

  Status write(const void* message, TimestampNs source_stamp_ns) override {
    Envelope<Gen> envelope;
    to_dds(*static_cast<const DomainT*>(message), envelope.typed);
    return send(envelope, source_stamp_ns);
  }

  Status write_raw(std::span<const std::uint8_t> cdr, TimestampNs source_stamp_ns) override {
    if (cdr.size() < 4 || !type_->validate(cdr)) {
      return {StatusCode::kInvalidArgument,
              "raw sample of " + std::to_string(cdr.size()) + " bytes is not a valid " + type_->getName()};
    }
    Envelope<Gen> envelope;
    envelope.raw = true;
    envelope.bytes.assign(cdr.begin(), cdr.end());
    return send(envelope, source_stamp_ns);
  }

  [[nodiscard]] int matched_readers() const override { return listener_.matched.load(); }

 private:
  Status send(Envelope<Gen>& envelope, TimestampNs source_stamp_ns) {
    ReturnCode rc = write_once(envelope, source_stamp_ns);
    // A full keep-all history sometimes refuses at once instead of blocking
    // for max_blocking_time: retry until that much time has passed.
    if (rc != ReturnCode::RETCODE_OK && keep_all_) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(max_blocking_ns_);
      while (rc != ReturnCode::RETCODE_OK && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        rc = write_once(envelope, source_stamp_ns);
      }
    }
    if (rc != ReturnCode::RETCODE_OK) {
      return {StatusCode::kUnavailable, "Fast DDS write failed on " + writer_->get_topic()->get_name()};
    }
    return Status::ok();
  }

  ReturnCode write_once(Envelope<Gen>& envelope, TimestampNs source_stamp_ns) {
    if (source_stamp_ns <= 0) return writer_->write(&envelope) ? ReturnCode::RETCODE_OK : ReturnCode::RETCODE_ERROR;
    eprosima::fastrtps::Time_t stamp(static_cast<std::int32_t>(source_stamp_ns / kNsPerSecond),
                                     static_cast<std::uint32_t>(source_stamp_ns % kNsPerSecond));
    return writer_->write_w_timestamp(&envelope, fdds::HANDLE_NIL, stamp);
  }

  struct Listener final : fdds::DataWriterListener {
    std::atomic<int> matched{0};
    void on_publication_matched(fdds::DataWriter* /*w*/, const fdds::PublicationMatchedStatus& s) override {
      take_over(this);
      matched.store(s.current_count);
    }
  };

  fdds::Publisher* publisher_;
  HybridType<Gen, PubSub>* type_;
  bool keep_all_;
  std::int64_t max_blocking_ns_;
  Listener listener_;
  fdds::DataWriter* writer_ = nullptr;
};

template <typename DomainT, typename Gen, typename PubSub>
class FastReader final : public ReaderEndpoint, private fdds::DataReaderListener {
 public:
  FastReader(fdds::Subscriber* subscriber, fdds::Topic* topic, const fdds::DataReaderQos& qos, ReaderSink& sink,
             bool raw, const HybridType<Gen, PubSub>* type)
      : subscriber_(subscriber), sink_(sink), raw_(raw), type_(type) {
    const auto mask = fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched()
                      << fdds::StatusMask::liveliness_changed();
    hand_over(this);
    reader_ = subscriber_->create_datareader(topic, qos, this, mask);
    if (reader_ == nullptr) throw DdsError("Fast DDS refused to create a reader on topic '" + topic->get_name() + "'");
  }
  ~FastReader() override {
    guard_.close();
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
  }

  [[nodiscard]] int matched_writers() const override { return matched_.load(); }
  [[nodiscard]] std::uint64_t malformed_samples() const override { return type_->malformed(); }

 private:
  void on_data_available(fdds::DataReader* reader) override {
    take_over(this);
    const CallbackGuard::Scope scope(guard_);
    if (!scope) return;
    Envelope<Gen> envelope;
    envelope.raw = raw_;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&envelope, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;
      SampleInfo meta;
      meta.source_stamp_ns = to_ns(info.source_timestamp);
      meta.reception_stamp_ns = clock_.now_ns();
      meta.writer_id = guid_string(info.sample_identity.writer_guid());
      if (raw_) {
        sink_.deliver_raw(RawSample{std::move(envelope.bytes), std::move(meta)});
        envelope.bytes.clear();
      } else {
        DomainT message;
        from_dds(envelope.typed, message);
        sink_.deliver(&message, std::move(meta));
      }
    }
  }

  void on_subscription_matched(fdds::DataReader* /*r*/, const fdds::SubscriptionMatchedStatus& s) override {
    take_over(this);
    // Inside the guard like every member access of a callback: the destructor's
    // guard_.close() then orders this store before the reader is freed.
    const CallbackGuard::Scope scope(guard_);
    if (!scope) return;
    matched_.store(s.current_count);
    if (s.current_count_change >= 0) return;
    // A writer that unmatched (left the domain) is gone for the app as well.
    sink_.liveliness_changed(LivelinessEvent{handle_string(s.last_publication_handle), false, clock_.now_ns()});
  }

  void on_liveliness_changed(fdds::DataReader* /*r*/, const fdds::LivelinessChangedStatus& s) override {
    take_over(this);
    const CallbackGuard::Scope scope(guard_);
    if (!scope) return;
    LivelinessEvent event;
    event.writer_id = handle_string(s.last_publication_handle);
    event.alive = s.alive_count_change > 0;
    event.stamp_ns = clock_.now_ns();
    sink_.liveliness_changed(std::move(event));
  }

  fdds::Subscriber* subscriber_;
  ReaderSink& sink_;
  bool raw_;
  const HybridType<Gen, PubSub>* type_;
  CallbackGuard guard_;
  std::atomic<int> matched_{0};
  SystemClock clock_;
  fdds::DataReader* reader_ = nullptr;
};

/// Per-message-type glue: the generated types of a domain struct.
template <MessageType M> struct FastTypes;
template <> struct FastTypes<MessageType::kDetectionArray> { static constexpr MessageType kType = MessageType::kDetectionArray; using Domain = DetectionArray; using Gen = gen::DetectionArray; using PubSub = gen::DetectionArrayPubSubType; };
template <> struct FastTypes<MessageType::kEgoState> { static constexpr MessageType kType = MessageType::kEgoState; using Domain = EgoState; using Gen = gen::EgoState; using PubSub = gen::EgoStatePubSubType; };
template <> struct FastTypes<MessageType::kVehicleState> { static constexpr MessageType kType = MessageType::kVehicleState; using Domain = VehicleState; using Gen = gen::VehicleState; using PubSub = gen::VehicleStatePubSubType; };
template <> struct FastTypes<MessageType::kTrackArray> { static constexpr MessageType kType = MessageType::kTrackArray; using Domain = TrackArray; using Gen = gen::TrackArray; using PubSub = gen::TrackArrayPubSubType; };
template <> struct FastTypes<MessageType::kAgentStatus> { static constexpr MessageType kType = MessageType::kAgentStatus; using Domain = AgentStatus; using Gen = gen::AgentStatus; using PubSub = gen::AgentStatusPubSubType; };
template <> struct FastTypes<MessageType::kCompressedImage> { static constexpr MessageType kType = MessageType::kCompressedImage; using Domain = CompressedImage; using Gen = gen::CompressedImage; using PubSub = gen::CompressedImagePubSubType; };

template <typename F>
decltype(auto) dispatch(MessageType type, F&& f) {
  switch (type) {
    case MessageType::kDetectionArray: return f(FastTypes<MessageType::kDetectionArray>{});
    case MessageType::kEgoState: return f(FastTypes<MessageType::kEgoState>{});
    case MessageType::kVehicleState: return f(FastTypes<MessageType::kVehicleState>{});
    case MessageType::kTrackArray: return f(FastTypes<MessageType::kTrackArray>{});
    case MessageType::kAgentStatus: return f(FastTypes<MessageType::kAgentStatus>{});
    case MessageType::kCompressedImage: return f(FastTypes<MessageType::kCompressedImage>{});
  }
  throw DdsError("unknown message type");
}

/// The generated PubSubType (de)serialises offline samples; the same code
/// path as a reader's, without a participant.
template <typename Types>
Status decode_with(std::span<const std::uint8_t> cdr, void* message) {
  if (cdr.size() < 4) return Status(StatusCode::kTruncated, "CDR sample shorter than its encapsulation header");
  SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
  std::memcpy(payload.data, cdr.data(), cdr.size());
  payload.length = static_cast<std::uint32_t>(cdr.size());
  typename Types::PubSub type;
  typename Types::Gen sample;
  try {
    if (!type.deserialize(&payload, &sample)) {
      return Status(StatusCode::kInvalidArgument, std::string("CDR bytes are not a ") + ros_type_name(Types::kType));
    }
  } catch (const std::exception& e) {  // e.g. bad_alloc on a garbage sequence length
    return Status(StatusCode::kInvalidArgument,
                  std::string("CDR bytes are not a ") + ros_type_name(Types::kType) + ": " + e.what());
  }
  from_dds(sample, *static_cast<typename Types::Domain*>(message));
  return Status::ok();
}

template <typename Types>
Result<std::vector<std::uint8_t>> encode_with(const void* message) {
  typename Types::PubSub type;
  typename Types::Gen sample;
  to_dds(*static_cast<const typename Types::Domain*>(message), sample);
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  if (!type.serialize(&sample, &payload)) {
    return Status(StatusCode::kInvalidArgument, std::string("cannot serialise a ") + ros_type_name(Types::kType));
  }
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

// ---- DDS Security ------------------------------------------------------------

/// "file:///abs/path": Fast DDS's builtin plugins take "file://" and a path.
std::string file_uri(const std::filesystem::path& path) { return "file://" + std::filesystem::absolute(path).string(); }

/// The builtin plugins' participant properties for `security`.
void add_security_properties(const SecurityConfig& security, fdds::DomainParticipantQos& qos) {
  auto& properties = qos.properties().properties();
  const auto add = [&](const std::string& name, const std::string& value) { properties.emplace_back(name, value); };
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add("dds.sec.auth.builtin.PKI-DH.identity_ca", file_uri(security.identity_ca));
  add("dds.sec.auth.builtin.PKI-DH.identity_certificate", file_uri(security.identity_certificate));
  add("dds.sec.auth.builtin.PKI-DH.private_key", file_uri(security.private_key));
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add("dds.sec.access.builtin.Access-Permissions.permissions_ca", file_uri(security.permissions_ca));
  add("dds.sec.access.builtin.Access-Permissions.governance", file_uri(security.governance));
  add("dds.sec.access.builtin.Access-Permissions.permissions", file_uri(security.permissions));
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

/// Watches a secure participant's handshakes with Cyclone DDS peers: one that
/// has not authenticated `kHandshakeTimeout` after discovery is a mixed-vendor
/// set-up that cannot work (Participant::security_problems). Fast DDS reports
/// no failure of a handshake it started, so a timer decides.
class SecurityWatch final : public fdds::DomainParticipantListener {
 public:
  static constexpr auto kHandshakeTimeout = std::chrono::seconds(3);

  explicit SecurityWatch(int domain_id) : domain_id_(domain_id) {}
  ~SecurityWatch() override { stop(); }
  SecurityWatch(const SecurityWatch&) = delete;
  SecurityWatch& operator=(const SecurityWatch&) = delete;

  /// Starts the timer (a secure participant only).
  void start() {
    thread_ = std::thread([this] { run(); });
  }
  /// Stops the timer; the listener may still be called.
  void stop() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  void on_participant_discovery(fdds::DomainParticipant* /*participant*/,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    take_over(this);
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    if (info.status != Status::DISCOVERED_PARTICIPANT) return;
    // RTPS vendor ids: 01.0f eProsima Fast DDS, 01.10 Eclipse Cyclone DDS.
    const auto& vendor = info.info.m_VendorId;
    if (vendor[0] != 0x01 || vendor[1] != 0x10) return;
    std::lock_guard lock(mutex_);
    const std::string peer = guid_string(info.info.m_guid);
    if (authorized_.count(peer) == 0) pending_.emplace(peer, std::chrono::steady_clock::now());
  }

  void onParticipantAuthentication(fdds::DomainParticipant* /*participant*/,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    take_over(this);
    using Status = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
    if (info.status != Status::AUTHORIZED_PARTICIPANT) return;
    std::lock_guard lock(mutex_);
    const std::string peer = guid_string(info.guid);
    authorized_.insert(peer);
    pending_.erase(peer);
  }

  [[nodiscard]] std::vector<std::string> problems() const {
    std::lock_guard lock(mutex_);
    return problems_;
  }

 private:
  void run() {
    std::unique_lock lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::milliseconds(250), [this] { return stopping_; })) {
      const auto now = std::chrono::steady_clock::now();
      std::vector<std::string> lines;
      for (auto it = pending_.begin(); it != pending_.end();) {
        if (now - it->second < kHandshakeTimeout) {
          ++it;
          continue;
        }
        lines.push_back("DDS Security: Cyclone DDS participant " + it->first + " on domain " +
                        std::to_string(domain_id_) + " has not authenticated " +
                        std::to_string(kHandshakeTimeout.count()) +
                        " s after discovery: secure Fast DDS 2.9 and Cyclone DDS 0.10 participants fail the "
                        "handshake that Fast DDS starts (their Diffie-Hellman key encodings differ; or its identity "
                        "is not from this identity CA); run every secure participant of a domain on one vendor "
                        "(dds.vendor)");
        problems_.push_back(lines.back());
        it = pending_.erase(it);
      }
      if (lines.empty()) continue;
      lock.unlock();
      for (const std::string& line : lines) log::get("dds")->error("{}", line);
      lock.lock();
    }
  }

  int domain_id_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::map<std::string, std::chrono::steady_clock::time_point> pending_;  // Cyclone DDS peers not authenticated yet
  std::set<std::string> authorized_;
  std::vector<std::string> problems_;
  std::thread thread_;
};

class FastParticipant final : public Participant {
 public:
  explicit FastParticipant(const ParticipantConfig& config) : config_(config), watch_(config.domain_id) {
    if (const auto problem = security_file_problem(config.security)) {
      throw ConfigError(std::string("DDS Security: ") + problem->key + ": " + problem->message);
    }
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    if (!config.config_file.empty()) {
      if (!std::filesystem::exists(config.config_file)) {
        throw ConfigError("Fast DDS profiles file '" + config.config_file + "' does not exist");
      }
      if (factory->load_XML_profiles_file(config.config_file) != ReturnCode::RETCODE_OK) {
        throw ConfigError("Fast DDS could not load profiles file '" + config.config_file + "'");
      }
      fdds::DomainParticipantQos qos;
      if (factory->get_participant_qos_from_profile(config.fastdds_participant_profile, qos) !=
          ReturnCode::RETCODE_OK) {
        throw ConfigError("Fast DDS participant profile '" + config.fastdds_participant_profile +
                          "' not found in '" + config.config_file + "'");
      }
      create(qos);
    } else {
      create(fdds::PARTICIPANT_QOS_DEFAULT);
    }
    if (participant_ == nullptr && config.security.enabled) {
      throw DdsError("Fast DDS refused a secure participant on domain " + std::to_string(config.domain_id) +
                     " (DDS Security could not use its files: " + security_files_text(config.security) +
                     "; Fast DDS's log above says which)");
    }
    if (participant_ == nullptr) {
      throw DdsError("Fast DDS refused to create a participant on domain " + std::to_string(config.domain_id));
    }
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) throw DdsError("Fast DDS refused a publisher/subscriber");
  }

  ~FastParticipant() override {
    watch_.stop();
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  [[nodiscard]] Vendor vendor() const noexcept override { return Vendor::kFastDds; }
  [[nodiscard]] int domain_id() const noexcept override { return config_.domain_id; }
  [[nodiscard]] std::vector<std::string> security_problems() const override { return watch_.problems(); }

 private:
  // Defined before the generic lambdas that use it: clang 14 (the fuzz build)
  // does not instantiate a member template whose definition comes later.
  template <typename Gen, typename PubSub>
  HybridType<Gen, PubSub>* register_type(MessageType type) {
    std::lock_guard lock(mutex_);
    PubSub probe;
    const std::string name = config_.ros2_naming ? ros2_dds_type_name(type) : std::string(probe.getName());
    auto it = types_.find(name);
    if (it != types_.end()) return static_cast<HybridType<Gen, PubSub>*>(it->second.get());
    auto* hybrid = new HybridType<Gen, PubSub>(name);
    fdds::TypeSupport support(hybrid);  // owns `hybrid`
    if (support.register_type(participant_) != ReturnCode::RETCODE_OK) {
      throw DdsError("Fast DDS refused to register type " + name);
    }
    types_.emplace(name, support);
    return hybrid;
  }

 public:
  std::unique_ptr<WriterEndpoint> create_writer(MessageType type, const std::string& topic,
                                                QosProfile profile) override {
    return dispatch(type, [&](auto types) -> std::unique_ptr<WriterEndpoint> {
      using T = decltype(types);
      auto* hybrid = register_type<typename T::Gen, typename T::PubSub>(T::kType);
      fdds::Topic* t = find_or_create_topic(wire_topic_name(topic, config_.ros2_naming), hybrid->getName());
      return std::make_unique<FastWriter<typename T::Domain, typename T::Gen, typename T::PubSub>>(
          publisher_, t, hybrid, resolve_writer_qos(profile));
    });
  }

  std::unique_ptr<ReaderEndpoint> create_reader(MessageType type, const std::string& topic, QosProfile profile,
                                                ReaderSink& sink, bool raw) override {
    return dispatch(type, [&](auto types) -> std::unique_ptr<ReaderEndpoint> {
      using T = decltype(types);
      auto* hybrid = register_type<typename T::Gen, typename T::PubSub>(T::kType);
      fdds::Topic* t = find_or_create_topic(wire_topic_name(topic, config_.ros2_naming), hybrid->getName());
      return std::make_unique<FastReader<typename T::Domain, typename T::Gen, typename T::PubSub>>(
          subscriber_, t, resolve_reader_qos(profile), sink, raw, hybrid);
    });
  }

 private:
  void create(fdds::DomainParticipantQos qos) {
    qos.name(config_.participant_name);
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    const auto domain = static_cast<fdds::DomainId_t>(config_.domain_id);
    if (!config_.security.enabled) {
      participant_ = factory->create_participant(domain, qos);
      return;
    }
    add_security_properties(config_.security, qos);
    hand_over(&watch_);
    participant_ = factory->create_participant(domain, qos, &watch_, fdds::StatusMask::none());
    if (participant_ != nullptr) watch_.start();
  }

  fdds::Topic* find_or_create_topic(const std::string& topic, const std::string& type_name) {
    std::lock_guard lock(mutex_);
    auto it = topics_.find(topic);
    if (it != topics_.end()) {
      if (it->second->get_type_name() != type_name) {
        throw DdsError("topic '" + topic + "' already carries " + it->second->get_type_name() + ", not " + type_name);
      }
      return it->second;
    }
    fdds::Topic* t = participant_->create_topic(topic, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw DdsError("Fast DDS refused to create topic '" + topic + "' of type " + type_name);
    topics_.emplace(topic, t);
    return t;
  }

  // XML profiles of the same name override the built-in table (see README).
  fdds::DataWriterQos resolve_writer_qos(QosProfile profile) {
    fdds::DataWriterQos qos;
    if (!config_.config_file.empty() &&
        publisher_->get_datawriter_qos_from_profile(writer_profile_name(profile), qos) ==
            ReturnCode::RETCODE_OK) {
      return qos;
    }
    return writer_qos(qos_settings(profile));
  }
  fdds::DataReaderQos resolve_reader_qos(QosProfile profile) {
    fdds::DataReaderQos qos;
    if (!config_.config_file.empty() &&
        subscriber_->get_datareader_qos_from_profile(reader_profile_name(profile), qos) ==
            ReturnCode::RETCODE_OK) {
      return qos;
    }
    return reader_qos(qos_settings(profile));
  }

  ParticipantConfig config_;
  std::mutex mutex_;
  SecurityWatch watch_;  // outlives participant_, whose listener it is
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::TypeSupport> types_;
  std::map<std::string, fdds::Topic*> topics_;
};

}  // namespace

std::unique_ptr<Participant> create_fastdds_participant(const ParticipantConfig& config) {
  return std::make_unique<FastParticipant>(config);
}

Status decode_cdr(MessageType type, std::span<const std::uint8_t> cdr, void* message) {
  return dispatch(type, [&](auto types) { return decode_with<decltype(types)>(cdr, message); });
}

Result<std::vector<std::uint8_t>> encode_cdr(MessageType type, const void* message) {
  return dispatch(type, [&](auto types) { return encode_with<decltype(types)>(message); });
}

}  // namespace cooptraj::dds::detail
