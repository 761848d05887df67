// Cyclone DDS backend (C API): idlc-generated C structs, converted to and from
// the domain structs here and nowhere else.

#include "cyclone_backend.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string_view>

#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/log/logging.hpp"
#include "cooptraj_msgs.h"
#include "callback_guard.hpp"
#include "message_fields.hpp"

namespace cooptraj::dds::detail {
namespace {

constexpr std::uint32_t kXcdr1 = 1;  // CDR_ENC_VERSION_1 in Cyclone's q_protocol.h

// ---- conversions domain <-> generated C structs ---------------------------

/// Keeps the temporary buffers a C sample points into alive until it is written.
class Arena {
 public:
  template <typename T>
  T* alloc(std::size_t n) {
    auto block = std::shared_ptr<T[]>(new T[n == 0 ? 1 : n]());
    T* p = block.get();
    blocks_.push_back(std::move(block));
    return p;
  }

 private:
  std::vector<std::shared_ptr<void>> blocks_;
};

#define CY_TYPE(Type) cooptraj_msgs_msg_##Type

#define CY_TO_SCALAR(f) out.f = to_wire(in.f);
#define CY_TO_STRING(f) out.f = const_cast<char*>(in.f.c_str());
#define CY_TO_ARRAY(f) std::copy(in.f.begin(), in.f.end(), std::begin(out.f));
#define CY_TO_STRUCT(f) to_c(in.f, out.f, arena);
#define CY_TO_SEQ(f)                                                        \
  {                                                                         \
    using Elem = std::remove_pointer_t<decltype(out.f._buffer)>;            \
    out.f._buffer = arena.alloc<Elem>(in.f.size());                         \
    out.f._length = static_cast<std::uint32_t>(in.f.size());                \
    out.f._maximum = out.f._length;                                         \
    out.f._release = false;                                                 \
    for (std::size_t i = 0; i < in.f.size(); ++i) to_c(in.f[i], out.f._buffer[i], arena); \
  }

#define CY_TO_BYTES(f)                                                      \
  out.f._buffer = const_cast<std::uint8_t*>(in.f.data());                   \
  out.f._length = static_cast<std::uint32_t>(in.f.size());                  \
  out.f._maximum = out.f._length;                                           \
  out.f._release = false;

#define CY_FROM_SCALAR(f) from_wire(out.f, in.f);
#define CY_FROM_STRING(f) out.f = in.f != nullptr ? std::string(in.f) : std::string();
#define CY_FROM_ARRAY(f) std::copy(std::begin(in.f), std::end(in.f), out.f.begin());
#define CY_FROM_STRUCT(f) from_c(in.f, out.f);
#define CY_FROM_SEQ(f)                                                      \
  out.f.resize(in.f._buffer != nullptr ? in.f._length : 0);                 \
  for (std::size_t i = 0; i < out.f.size(); ++i) from_c(in.f._buffer[i], out.f[i]);

#define CY_FROM_BYTES(f)                                                    \
  if (in.f._buffer != nullptr) {                                            \
    out.f.assign(in.f._buffer, in.f._buffer + in.f._length);                \
  } else {                                                                  \
    out.f.clear();                                                          \
  }

#define CY_DEFINE_CONVERSIONS(Type)                                                                     \
  [[maybe_unused]] void to_c(const cooptraj::Type& in, CY_TYPE(Type) & out, [[maybe_unused]] Arena& arena) { \
    COOPTRAJ_FIELDS_##Type(CY_TO_SCALAR, CY_TO_STRING, CY_TO_ARRAY, CY_TO_STRUCT, CY_TO_SEQ, CY_TO_BYTES)            \
  }                                                                                                     \
  [[maybe_unused]] void from_c(const CY_TYPE(Type) & in, cooptraj::Type& out) {                         \
    COOPTRAJ_FIELDS_##Type(CY_FROM_SCALAR, CY_FROM_STRING, CY_FROM_ARRAY, CY_FROM_STRUCT, CY_FROM_SEQ, CY_FROM_BYTES)  \
  }

COOPTRAJ_FOR_EACH_STRUCT(CY_DEFINE_CONVERSIONS)

/// Per-message-type glue: C struct and topic descriptor of a domain struct.
template <MessageType M> struct CycloneTypes;
template <> struct CycloneTypes<MessageType::kDetectionArray> { using Domain = DetectionArray; using C = CY_TYPE(DetectionArray); static const dds_topic_descriptor_t& desc() { return cooptraj_msgs_msg_DetectionArray_desc; } };
template <> struct CycloneTypes<MessageType::kEgoState> { using Domain = EgoState; using C = CY_TYPE(EgoState); static const dds_topic_descriptor_t& desc() { return cooptraj_msgs_msg_EgoState_desc; } };
template <> struct CycloneTypes<MessageType::kVehicleState> { using Domain = VehicleState; using C = CY_TYPE(VehicleState); static const dds_topic_descriptor_t& desc() { return cooptraj_msgs_msg_VehicleState_desc; } };
template <> struct CycloneTypes<MessageType::kTrackArray> { using Domain = TrackArray; using C = CY_TYPE(TrackArray); static const dds_topic_descriptor_t& desc() { return cooptraj_msgs_msg_TrackArray_desc; } };
template <> struct CycloneTypes<MessageType::kAgentStatus> { using Domain = AgentStatus; using C = CY_TYPE(AgentStatus); static const dds_topic_descriptor_t& desc() { return cooptraj_msgs_msg_AgentStatus_desc; } };
template <> struct CycloneTypes<MessageType::kCompressedImage> { using Domain = CompressedImage; using C = CY_TYPE(CompressedImage); static const dds_topic_descriptor_t& desc() { return cooptraj_msgs_msg_CompressedImage_desc; } };

template <typename F>
decltype(auto) dispatch(MessageType type, F&& f) {
  switch (type) {
    case MessageType::kDetectionArray: return f(CycloneTypes<MessageType::kDetectionArray>{});
    case MessageType::kEgoState: return f(CycloneTypes<MessageType::kEgoState>{});
    case MessageType::kVehicleState: return f(CycloneTypes<MessageType::kVehicleState>{});
    case MessageType::kTrackArray: return f(CycloneTypes<MessageType::kTrackArray>{});
    case MessageType::kAgentStatus: return f(CycloneTypes<MessageType::kAgentStatus>{});
    case MessageType::kCompressedImage: return f(CycloneTypes<MessageType::kCompressedImage>{});
  }
  throw DdsError("unknown message type");
}

std::string rc_text(dds_return_t rc) { return dds_strretcode(rc); }

/// Owns a dds_qos_t.
struct QosHandle {
  dds_qos_t* qos = dds_create_qos();
  QosHandle() = default;
  QosHandle(const QosHandle&) = delete;
  QosHandle& operator=(const QosHandle&) = delete;
  ~QosHandle() { dds_delete_qos(qos); }
};

void apply(const QosSettings& s, dds_qos_t* qos) {
  dds_qset_reliability(qos, s.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, s.max_blocking_ns);
  dds_qset_durability(qos, s.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (s.keep_all) {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    dds_qset_resource_limits(qos, s.max_samples, DDS_LENGTH_UNLIMITED, s.max_samples);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, s.history_depth);
  }
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, s.liveliness_lease_ns);
  // Plain final types as XCDR1: what fastddsgen 2.3 readers understand.
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
}

/// Domains are per process in Cyclone: create each once, count its users.
class DomainRegistry {
 public:
  static DomainRegistry& instance() {
    static DomainRegistry registry;
    return registry;
  }

  /// `security` is the participant's security set-up as text ("" = none): Cyclone DDS 0.10 applies the first
  /// participant's to every participant of the domain in this process (a second one with other files, or
  /// without security, is refused or checked against the first one's permissions).
  void acquire(int domain_id, const std::string& config_xml, const std::string& config_file,
               const std::string& security) {
    std::lock_guard lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it != domains_.end()) {
      if (it->second.config_xml != config_xml) {
        throw ConfigError("Cyclone DDS domain " + std::to_string(domain_id) +
                          " is already open in this process with another configuration than '" + config_file + "'");
      }
      if (it->second.security != security) {
        throw ConfigError("Cyclone DDS domain " + std::to_string(domain_id) + " is already open in this process " +
                          (it->second.security.empty() ? std::string("without DDS Security")
                                                       : "with other DDS Security files (" + it->second.security + ")") +
                          ": Cyclone DDS 0.10 applies one security set-up per domain and process; run this "
                          "participant in a process of its own");
      }
      ++it->second.users;
      return;
    }
    Entry entry;
    entry.config_xml = config_xml;
    entry.security = security;
    if (!config_xml.empty()) {
      entry.domain = dds_create_domain(static_cast<dds_domainid_t>(domain_id), config_xml.c_str());
      if (entry.domain < 0) {
        throw DdsError("Cyclone DDS refused configuration '" + config_file + "' for domain " +
                       std::to_string(domain_id) + ": " + rc_text(entry.domain));
      }
    }
    entry.users = 1;
    domains_.emplace(domain_id, entry);
  }

  void release(int domain_id) {
    std::lock_guard lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it == domains_.end()) return;
    if (--it->second.users == 0) {
      if (it->second.domain > 0) dds_delete(it->second.domain);
      domains_.erase(it);
    }
  }

 private:
  struct Entry {
    dds_entity_t domain = 0;
    std::string config_xml;
    std::string security;  // security_files_text of its participants; "" = without security
    int users = 0;
  };
  std::mutex mutex_;
  std::map<int, Entry> domains_;
};

/// Maps publication handles to writer GUID strings.
class WriterIds {
 public:
  std::string lookup(dds_entity_t reader, dds_instance_handle_t handle) {
    std::lock_guard lock(mutex_);
    auto it = ids_.find(handle);
    if (it != ids_.end()) return it->second;
    std::string id;
    if (dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, handle)) {
      std::uint8_t bytes[16];
      std::memcpy(bytes, ep->key.v, 16);
      id = guid_to_string(bytes);
      dds_builtintopic_free_endpoint(ep);
    } else {
      std::ostringstream os;
      os << "handle:" << std::hex << handle;
      id = os.str();
    }
    ids_.emplace(handle, id);
    return id;
  }

 private:
  std::mutex mutex_;
  std::map<dds_instance_handle_t, std::string> ids_;
};

template <typename Types>
class CycloneWriter final : public WriterEndpoint {
 public:
  using Domain = typename Types::Domain;
  using C = typename Types::C;

  CycloneWriter(dds_entity_t participant, dds_entity_t topic, const QosSettings& settings, std::string topic_name)
      : topic_name_(std::move(topic_name)) {
    QosHandle qos;
    apply(settings, qos.qos);
    writer_ = dds_create_writer(participant, topic, qos.qos, nullptr);
    if (writer_ < 0) throw DdsError("Cyclone DDS refused a writer on '" + topic_name_ + "': " + rc_text(writer_));
  }
  ~CycloneWriter() override { dds_delete(writer_); }

  Status write(const void* message, TimestampNs source_stamp_ns) override {
    C sample{};
    Arena arena;
    to_c(*static_cast<const Domain*>(message), sample, arena);
    return send(&sample, source_stamp_ns);
  }

  Status write_raw(std::span<const std::uint8_t> cdr, TimestampNs source_stamp_ns) override {
    // Cyclone 0.10 has no public way to obtain a topic's sertype for
    // dds_writecdr, so the bytes are validated and normalised with the type's
    // own CDR program and written as a sample: same wire content, one decode.
    if (cdr.size() < 4) return {StatusCode::kTruncated, "raw sample shorter than its CDR header"};
    const std::uint8_t encoding = cdr[1];
    if (cdr[0] != 0 || (encoding != 0x00 && encoding != 0x01)) {
      return {StatusCode::kInvalidArgument, "raw sample is not plain CDR (encapsulation " +
                                                std::to_string(cdr[0]) + "," + std::to_string(cdr[1]) + ")"};
    }
    const bool little_endian_data = encoding == 0x01;
    const bool host_little = DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN;
    std::vector<char> payload(cdr.begin() + 4, cdr.end());
    std::uint32_t offset = 0;
    const auto size = static_cast<std::uint32_t>(payload.size());
    if (dds_stream_normalize_data(payload.data(), &offset, size, little_endian_data != host_little, kXcdr1,
                                  Types::desc().m_ops) == nullptr) {
      return {StatusCode::kInvalidArgument, "raw sample is not a valid " + std::string(Types::desc().m_typename)};
    }
    dds_istream_t is;
    dds_istream_init(&is, size, payload.data(), kXcdr1);
    C sample{};
    dds_stream_read(&is, reinterpret_cast<char*>(&sample), Types::desc().m_ops);
    dds_istream_fini(&is);
    Status status = send(&sample, source_stamp_ns);
    dds_sample_free(&sample, &Types::desc(), DDS_FREE_CONTENTS);
    return status;
  }

  [[nodiscard]] int matched_readers() const override {
    dds_publication_matched_status_t status{};
    if (dds_get_publication_matched_status(writer_, &status) < 0) return 0;
    return static_cast<int>(status.current_count);
  }

 private:
  Status send(const C* sample, TimestampNs source_stamp_ns) {
    const dds_return_t rc =
        source_stamp_ns > 0 ? dds_write_ts(writer_, sample, source_stamp_ns) : dds_write(writer_, sample);
    if (rc < 0) return {StatusCode::kUnavailable, "Cyclone DDS write failed on " + topic_name_ + ": " + rc_text(rc)};
    return Status::ok();
  }

  std::string topic_name_;
  dds_entity_t writer_ = 0;
};

template <typename Types>
class CycloneReader final : public ReaderEndpoint {
 public:
  using Domain = typename Types::Domain;
  using C = typename Types::C;

  CycloneReader(dds_entity_t participant, dds_entity_t topic, const QosSettings& settings, ReaderSink& sink,
                bool raw, const std::string& topic_name)
      : sink_(sink), raw_(raw) {
    QosHandle qos;
    apply(settings, qos.qos);
    dds_listener_t* listener = dds_create_listener(this);
    dds_lset_data_available(listener, &CycloneReader::on_data_available);
    dds_lset_liveliness_changed(listener, &CycloneReader::on_liveliness_changed);
    dds_lset_subscription_matched(listener, &CycloneReader::on_subscription_matched);
    hand_over(this);
    reader_ = dds_create_reader(participant, topic, qos.qos, listener);
    dds_delete_listener(listener);
    if (reader_ < 0) throw DdsError("Cyclone DDS refused a reader on '" + topic_name + "': " + rc_text(reader_));
  }
  ~CycloneReader() override {
    guard_.close();
    dds_delete(reader_);  // waits for running listener callbacks
  }

  [[nodiscard]] int matched_writers() const override { return matched_count_.load(); }

 private:
  static constexpr std::uint32_t kBatch = 16;

  static void on_data_available(dds_entity_t reader, void* arg) {
    take_over(arg);
    static_cast<CycloneReader*>(arg)->drain(reader);
  }
  static void on_liveliness_changed(dds_entity_t reader, const dds_liveliness_changed_status_t status, void* arg) {
    take_over(arg);
    static_cast<CycloneReader*>(arg)->liveliness(reader, status);
  }

  static void on_subscription_matched(dds_entity_t reader, const dds_subscription_matched_status_t status,
                                      void* arg) {
    take_over(arg);
    static_cast<CycloneReader*>(arg)->matched(reader, status);
  }

  void matched(dds_entity_t reader, const dds_subscription_matched_status_t& status) {
    // Inside the guard like every member access of a callback: the destructor's
    // guard_.close() then orders this store before the reader is freed.
    const CallbackGuard::Scope scope(guard_);
    if (!scope) return;
    matched_count_.store(static_cast<int>(status.current_count));
    if (status.current_count_change >= 0) return;
    // A writer that unmatched (left the domain) is gone for the app as well.
    sink_.liveliness_changed(
        LivelinessEvent{writer_ids_.lookup(reader, status.last_publication_handle), false, clock_.now_ns()});
  }

  void drain(dds_entity_t reader) {
    const CallbackGuard::Scope scope(guard_);
    if (!scope) return;
    if (raw_) {
      drain_raw(reader);
    } else {
      drain_typed(reader);
    }
  }

  void drain_typed(dds_entity_t reader) {
    for (;;) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
      if (n <= 0) return;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        Domain message;
        from_c(*static_cast<const C*>(samples[i]), message);
        sink_.deliver(&message, meta(reader, infos[i]));
      }
      dds_return_loan(reader, samples, n);
    }
  }

  void drain_raw(dds_entity_t reader) {
    for (;;) {
      ddsi_serdata* serdata[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_takecdr(reader, serdata, kBatch, infos, DDS_ANY_STATE);
      if (n <= 0) return;
      for (dds_return_t i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          RawSample sample;
          sample.cdr.resize(ddsi_serdata_size(serdata[i]));
          ddsi_serdata_to_ser(serdata[i], 0, sample.cdr.size(), sample.cdr.data());
          sample.info = meta(reader, infos[i]);
          sink_.deliver_raw(std::move(sample));
        }
        ddsi_serdata_unref(serdata[i]);
      }
    }
  }

  SampleInfo meta(dds_entity_t reader, const dds_sample_info_t& info) {
    SampleInfo out;
    out.source_stamp_ns = info.source_timestamp;
    out.reception_stamp_ns = clock_.now_ns();
    out.writer_id = writer_ids_.lookup(reader, info.publication_handle);
    return out;
  }

  void liveliness(dds_entity_t reader, const dds_liveliness_changed_status_t& status) {
    const CallbackGuard::Scope scope(guard_);
    if (!scope) return;
    LivelinessEvent event;
    event.writer_id = writer_ids_.lookup(reader, status.last_publication_handle);
    event.alive = status.alive_count_change > 0;
    event.stamp_ns = clock_.now_ns();
    sink_.liveliness_changed(std::move(event));
  }

  ReaderSink& sink_;
  bool raw_;
  CallbackGuard guard_;
  SystemClock clock_;
  WriterIds writer_ids_;
  std::atomic<int> matched_count_{0};
  dds_entity_t reader_ = 0;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("Cyclone DDS configuration '" + path + "' cannot be read");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// ---- DDS Security ------------------------------------------------------------

/// "file:/abs/path", as the builtin plugins take their files.
std::string file_uri(const std::filesystem::path& path) { return "file:" + std::filesystem::absolute(path).string(); }

/// The builtin plugin library `name` ("auth", "ac", "crypto"): a full path,
/// because Debian installs them outside the loader's search path
/// (COOPTRAJ_CYCLONE_SECURITY_DIR, found when the project is configured).
std::string plugin_library(const char* name) {
  return std::string(COOPTRAJ_CYCLONE_SECURITY_DIR) + "/libdds_security_" + name + ".so";
}

/// The builtin plugins' participant QoS properties for `security` (Cyclone
/// DDS 0.10 names them dds.sec.<plugin>.*, libraries included).
void add_security_properties(const SecurityConfig& security, dds_qos_t* qos) {
  const auto set = [&](const char* name, const std::string& value) { dds_qset_prop(qos, name, value.c_str()); };
  set("dds.sec.auth.library.path", plugin_library("auth"));
  set("dds.sec.auth.library.init", "init_authentication");
  set("dds.sec.auth.library.finalize", "finalize_authentication");
  set("dds.sec.auth.identity_ca", file_uri(security.identity_ca));
  set("dds.sec.auth.identity_certificate", file_uri(security.identity_certificate));
  set("dds.sec.auth.private_key", file_uri(security.private_key));
  set("dds.sec.access.library.path", plugin_library("ac"));
  set("dds.sec.access.library.init", "init_access_control");
  set("dds.sec.access.library.finalize", "finalize_access_control");
  set("dds.sec.access.permissions_ca", file_uri(security.permissions_ca));
  set("dds.sec.access.governance", file_uri(security.governance));
  set("dds.sec.access.permissions", file_uri(security.permissions));
  set("dds.sec.crypto.library.path", plugin_library("crypto"));
  set("dds.sec.crypto.library.init", "init_crypto");
  set("dds.sec.crypto.library.finalize", "finalize_crypto");
}

/// Cyclone DDS's log sink, watching for secure handshakes that fail on a
/// Fast DDS peer's Diffie-Hellman public key (Cyclone DDS 0.10 cannot decode
/// it: "Failed to convert octet sequence to ASN1 integer"; see
/// Participant::security_problems). Every line still goes to stderr as with
/// Cyclone's own sink. Installed once, with the first secure participant.
class HandshakeWatch {
 public:
  static HandshakeWatch& instance() {
    static auto* const watch = new HandshakeWatch();  // never destroyed: Cyclone may log until the process ends
    return *watch;
  }

  /// The problems seen on `domain_id` so far.
  [[nodiscard]] std::vector<std::string> problems(int domain_id) const {
    std::lock_guard lock(mutex_);
    auto it = problems_.find(domain_id);
    return it == problems_.end() ? std::vector<std::string>{} : std::vector<std::string>{it->second};
  }

 private:
  HandshakeWatch() {
    hand_over(this);
    dds_set_log_sink(&HandshakeWatch::sink, this);
  }

  static void sink(void* arg, const dds_log_data_t* data) {
    take_over(arg);
    // As Cyclone's default sink: the header ("<time> [<domain>] <thread>: ") precedes the message.
    const std::string_view header(data->message - data->hdrsize, data->hdrsize);
    const std::string_view message(data->message, data->size);
    std::fwrite(header.data(), 1, header.size(), stderr);
    std::fwrite(message.data(), 1, message.size(), stderr);
    if (message.empty() || message.back() != '\n') std::fputc('\n', stderr);
    std::fflush(stderr);
    if (message.find("handshake") == std::string_view::npos || message.find("ASN1 integer") == std::string_view::npos) {
      return;
    }
    // The security plugins' lines leave data->domid unset; the header names the domain.
    const std::size_t open = header.find('[');
    if (open == std::string_view::npos) return;
    int domain_id = -1;
    const char* first = header.data() + open + 1;
    if (std::from_chars(first, header.data() + header.size(), domain_id).ec != std::errc()) return;
    static_cast<HandshakeWatch*>(arg)->failed(domain_id);
  }

  void failed(int domain_id) {
    std::string line = "DDS Security: a secure handshake on domain " + std::to_string(domain_id) +
                       " failed on the peer's Diffie-Hellman public key, as it does with every Fast DDS peer: secure "
                       "Fast DDS 2.9 and Cyclone DDS 0.10 participants fail the handshake that Fast DDS starts; run "
                       "every secure participant of a domain on one vendor (dds.vendor)";
    {
      std::lock_guard lock(mutex_);
      if (!problems_.emplace(domain_id, line).second) return;  // once per domain: Cyclone retries every second
    }
    log::get("dds")->error("{}", line);
  }

  mutable std::mutex mutex_;
  std::map<int, std::string> problems_;
};

class CycloneParticipant final : public Participant {
 public:
  explicit CycloneParticipant(const ParticipantConfig& config) : config_(config) {
    if (const auto problem = security_file_problem(config.security)) {
      throw ConfigError(std::string("DDS Security: ") + problem->key + ": " + problem->message);
    }
    const std::string xml = config.config_file.empty() ? std::string() : read_file(config.config_file);
    DomainRegistry::instance().acquire(config.domain_id, xml, config.config_file,
                                       config.security.enabled ? security_files_text(config.security) : "");
    QosHandle qos;
    if (config.security.enabled) {
      (void)HandshakeWatch::instance();
      add_security_properties(config.security, qos.qos);
    }
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(config.domain_id), qos.qos, nullptr);
    if (participant_ < 0) {
      DomainRegistry::instance().release(config.domain_id);
      if (config.security.enabled) {
        throw DdsError("Cyclone DDS refused a secure participant on domain " + std::to_string(config.domain_id) +
                       ": " + rc_text(participant_) + " (DDS Security could not use its files: " +
                       security_files_text(config.security) + "; Cyclone DDS's log says which)");
      }
      throw DdsError("Cyclone DDS refused a participant on domain " + std::to_string(config.domain_id) + ": " +
                     rc_text(participant_));
    }
  }
  ~CycloneParticipant() override {
    dds_delete(participant_);
    DomainRegistry::instance().release(config_.domain_id);
  }

  [[nodiscard]] Vendor vendor() const noexcept override { return Vendor::kCycloneDds; }
  [[nodiscard]] int domain_id() const noexcept override { return config_.domain_id; }
  [[nodiscard]] std::vector<std::string> security_problems() const override {
    return config_.security.enabled ? HandshakeWatch::instance().problems(config_.domain_id)
                                    : std::vector<std::string>{};
  }

  std::unique_ptr<WriterEndpoint> create_writer(MessageType type, const std::string& topic,
                                                QosProfile profile) override {
    return dispatch(type, [&](auto types) -> std::unique_ptr<WriterEndpoint> {
      using T = decltype(types);
      return std::make_unique<CycloneWriter<T>>(participant_, find_or_create_topic(topic, descriptor<T>()),
                                                qos_settings(profile), topic);
    });
  }

  std::unique_ptr<ReaderEndpoint> create_reader(MessageType type, const std::string& topic, QosProfile profile,
                                                ReaderSink& sink, bool raw) override {
    return dispatch(type, [&](auto types) -> std::unique_ptr<ReaderEndpoint> {
      using T = decltype(types);
      return std::make_unique<CycloneReader<T>>(participant_, find_or_create_topic(topic, descriptor<T>()),
                                                qos_settings(profile), sink, raw, topic);
    });
  }

 private:
  /// The generated descriptor, or with ROS 2 naming a copy carrying ROS 2's type name.
  template <typename T>
  const dds_topic_descriptor_t& descriptor() {
    if (!config_.ros2_naming) return T::desc();
    std::lock_guard lock(mutex_);
    const MessageType type = MessageTraits<typename T::Domain>::kType;
    auto it = renamed_.find(type);
    if (it == renamed_.end()) {
      auto named = std::make_unique<RenamedDescriptor>(ros2_dds_type_name(type), T::desc());
      named->desc.m_typename = named->name.c_str();
      it = renamed_.emplace(type, std::move(named)).first;
    }
    return it->second->desc;
  }

  dds_entity_t find_or_create_topic(const std::string& name, const dds_topic_descriptor_t& desc) {
    const std::string topic = wire_topic_name(name, config_.ros2_naming);
    std::lock_guard lock(mutex_);
    auto it = topics_.find(topic);
    if (it != topics_.end()) {
      if (it->second.second != desc.m_typename) {
        throw DdsError("topic '" + topic + "' already carries " + it->second.second + ", not " + desc.m_typename);
      }
      return it->second.first;
    }
    const dds_entity_t t = dds_create_topic(participant_, &desc, topic.c_str(), nullptr, nullptr);
    if (t < 0) throw DdsError("Cyclone DDS refused topic '" + topic + "': " + rc_text(t));
    topics_.emplace(topic, std::make_pair(t, std::string(desc.m_typename)));
    return t;
  }

  /// A generated descriptor copied under another type name (the copy keeps the
  /// generated marshalling ops and type information; only m_typename differs).
  struct RenamedDescriptor {
    RenamedDescriptor(std::string n, const dds_topic_descriptor_t& d) : name(std::move(n)), desc(d) {}
    std::string name;
    dds_topic_descriptor_t desc;
  };

  ParticipantConfig config_;
  std::mutex mutex_;
  dds_entity_t participant_ = 0;
  std::map<std::string, std::pair<dds_entity_t, std::string>> topics_;
  std::map<MessageType, std::unique_ptr<RenamedDescriptor>> renamed_;
};

}  // namespace

std::unique_ptr<Participant> create_cyclone_participant(const ParticipantConfig& config) {
  return std::make_unique<CycloneParticipant>(config);
}

}  // namespace cooptraj::dds::detail
