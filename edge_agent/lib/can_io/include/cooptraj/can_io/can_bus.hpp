#pragma once
/// @file can_bus.hpp
/// The `CanBus` seam: where CAN frames come from. Four implementations:
/// `SocketCanBus` (Linux SocketCAN raw sockets: a Kvaser USB interface with the
/// kvaser_usb driver, PEAK, vcan, ...), `UdpCanBus` (cannelloni datagrams over
/// UDP: a car's CAN-to-Ethernet gateway, the simulator), `LogBus` (replay of a
/// `candump -l` log) and `MemoryBus` (tests). Receive-side problems return a
/// Status and are counted; only construction throws.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <istream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/can/candump.hpp"
#include "cooptraj/can/cannelloni.hpp"
#include "cooptraj/can/frame.hpp"
#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/log/logging.hpp"

namespace cooptraj::can_io {

/// What a bus saw. Every field only grows.
struct CanBusCounters {
  std::uint64_t frames = 0;        ///< frames returned by receive()
  std::uint64_t error_frames = 0;  ///< of those, error frames
  std::uint64_t rejected = 0;      ///< input that was not a frame (bad log line, short socket read, bad datagram)
  std::map<StatusCode, std::uint64_t> rejected_by_reason;
  std::uint64_t kernel_drops = 0;    ///< frames (UDP: datagrams) the kernel dropped (SO_RXQ_OVFL), SocketCAN and UDP
  std::uint64_t lost_datagrams = 0;  ///< datagrams missing from the sender's sequence, UDP only
  std::uint64_t clock_jumps = 0;   ///< receive stamps that jumped forward or back (log replay)
  std::uint64_t sent = 0;          ///< frames sent
};

/// A source (and sink) of CAN frames.
class CanBus {
 public:
  virtual ~CanBus() = default;
  CanBus() = default;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  /// The next frame, waiting at most `timeout_ns` (0 = do not wait). kUnavailable
  /// when none came in time or the bus has ended (see at_end()); kIoError when
  /// the OS refused the read; kTruncated / kInvalidArgument for bad input, which
  /// is also counted. Never throws.
  [[nodiscard]] virtual Result<can::CanFrame> receive(DurationNs timeout_ns) = 0;
  /// Sends `frame` (kUnavailable where the bus cannot send, e.g. a log).
  [[nodiscard]] virtual Status send(const can::CanFrame& frame) = 0;
  /// True once no frame will ever arrive again (end of log, closed memory bus).
  [[nodiscard]] virtual bool at_end() const = 0;
  /// Counters so far (a copy: safe to call from another thread for MemoryBus only).
  [[nodiscard]] virtual CanBusCounters counters() const = 0;
  /// "socketcan:can0", "log:drive.candump", "memory".
  [[nodiscard]] virtual std::string name() const = 0;
};

/// One kernel receive filter: a frame passes when (id & mask) == (filter_id & mask).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;  ///< 0 = every id
  bool extended = false;   ///< match 29-bit ids (otherwise 11-bit)
  bool invert = false;     ///< pass the frames that do NOT match (CAN_INV_FILTER)
};

/// SocketCAN options.
struct SocketCanConfig {
  std::string interface = "can0";         ///< network interface, e.g. can0 (kvaser_usb), vcan0
  bool fd_frames = true;                  ///< accept CAN FD frames (CAN_RAW_FD_FRAMES)
  std::vector<CanFilter> filters;         ///< empty = every frame (CAN_RAW_FILTER)
  bool error_frames = true;               ///< deliver error frames (CAN_RAW_ERR_FILTER)
  std::uint32_t error_mask = 0x1FFFFFFF;  ///< CAN_ERR_* classes to deliver
  bool hardware_timestamps = true;        ///< ask for device stamps (SO_TIMESTAMPING raw hardware) -> sensor stamp
  bool software_timestamps = true;        ///< kernel receive stamps (SO_TIMESTAMPING software) -> receive stamp
  int receive_buffer_bytes = 0;           ///< SO_RCVBUF [bytes]; 0 = the kernel default
};

/// A SocketCAN raw socket bound to one interface. Receive stamps: the kernel
/// software stamp when available, else `clock`; sensor stamp: the raw hardware
/// stamp when the driver gives one (kvaser_usb does; it is on the device clock).
class SocketCanBus final : public CanBus {
 public:
  /// Opens and binds the socket. Throws cooptraj::IoError with one line naming
  /// the interface: "SocketCAN interface 'can0': this kernel has no CAN support
  /// (AF_CAN unavailable)", "... no such interface", or the failing call.
  SocketCanBus(SocketCanConfig config, const Clock& clock);
  ~SocketCanBus() override;

  [[nodiscard]] Result<can::CanFrame> receive(DurationNs timeout_ns) override;
  [[nodiscard]] Status send(const can::CanFrame& frame) override;
  [[nodiscard]] bool at_end() const override { return false; }
  [[nodiscard]] CanBusCounters counters() const override { return counters_; }
  [[nodiscard]] std::string name() const override { return "socketcan:" + config_.interface; }

 private:
  SocketCanConfig config_;
  const Clock& clock_;
  int fd_ = -1;
  std::uint32_t last_drop_count_ = 0;
  CanBusCounters counters_;
};

/// UDP (cannelloni) options.
struct UdpCanConfig {
  std::string bind_address = "0.0.0.0";                ///< local IPv4 address to bind
  std::uint16_t port = can::cannelloni::kDefaultPort;  ///< local port; 0 = any free port (see bound_port())
  std::string multicast_group;                         ///< join this IPv4 group when non-empty
  std::string multicast_interface = "0.0.0.0";         ///< local interface address for the group
  int receive_buffer_bytes = 1 << 20;                  ///< SO_RCVBUF request [bytes]; 0 = the kernel default
  bool kernel_timestamps = true;   ///< receive stamps from the kernel (SO_TIMESTAMPNS); false or refused: `clock`
  std::string interface = "can0";  ///< the interface name frames carry (cannelloni sends none)
  std::string remote_address;      ///< send(): destination IPv4 address; empty = this bus cannot send
  std::uint16_t remote_port = can::cannelloni::kDefaultPort;  ///< send(): destination port
};

/// cannelloni (version 2) datagrams on a UDP socket: each datagram's frames
/// are returned one by one, stamped with the datagram's receive time (the
/// kernel's software stamp, else `clock`). Bad datagrams and sequence gaps are
/// counted (rejected_by_reason, lost_datagrams); the good frames before a
/// fault are kept. Expects one sender. Not thread-safe.
class UdpCanBus final : public CanBus {
 public:
  /// Opens and binds the socket. Throws cooptraj::IoError with one line naming
  /// the address and port: "can udp 0.0.0.0:20000: bind: Address already in use",
  /// a bad address, a refused multicast join.
  UdpCanBus(UdpCanConfig config, const Clock& clock);
  ~UdpCanBus() override;

  /// A frame of the current datagram, else waits up to `timeout_ns` for the
  /// next datagram. A datagram with a fault returns its Status (the good frames
  /// before the fault follow); an empty one returns kUnavailable.
  [[nodiscard]] Result<can::CanFrame> receive(DurationNs timeout_ns) override;
  /// Sends `frame` in one datagram to the remote (kUnavailable without one).
  [[nodiscard]] Status send(const can::CanFrame& frame) override;
  [[nodiscard]] bool at_end() const override { return false; }
  [[nodiscard]] CanBusCounters counters() const override;
  /// "udp:0.0.0.0:20000" (with " group <g>" when multicast).
  [[nodiscard]] std::string name() const override;
  /// The bound port (useful with port 0).
  [[nodiscard]] std::uint16_t bound_port() const noexcept { return bound_port_; }
  /// The decoder's counters (datagrams, faults, sequence gaps).
  [[nodiscard]] const can::cannelloni::ReceiverCounters& datagram_counters() const noexcept {
    return receiver_.counters();
  }

 private:
  UdpCanConfig config_;
  const Clock& clock_;
  int fd_ = -1;
  std::uint16_t bound_port_ = 0;
  std::uint32_t remote_ip_ = 0;  ///< send() destination, network byte order (when remote_address is set)
  std::uint8_t send_sequence_ = 0;
  std::uint32_t last_drop_count_ = 0;
  std::vector<std::uint8_t> buffer_;
  can::cannelloni::Receiver receiver_;
  std::deque<can::CanFrame> pending_;  ///< the rest of the current datagram
  CanBusCounters counters_;
};

/// How a log is replayed.
struct LogBusConfig {
  /// Replay speed: 0 = as fast as the reader asks, 1 = real time, 2 = twice as fast.
  double speed = 0.0;
  /// true: receive stamp = `clock` at delivery (a live-looking replay);
  /// false: the log's stamp (exact offline results).
  bool restamp_receive = false;
  std::vector<std::string> interfaces;  ///< deliver only these interfaces; empty = all
  can::CandumpReaderConfig reader;      ///< clock-jump thresholds
  log::RateLimit warn_limit;            ///< bad-line warnings per interval
};

/// Replays a `candump -l` log. Bad lines are counted and warned about at a
/// limited rate, never fatal.
class LogBus final : public CanBus {
 public:
  /// Opens `path`; throws cooptraj::IoError "<path>: cannot open CAN log" when it cannot.
  LogBus(const std::filesystem::path& path, LogBusConfig config, const Clock& clock);
  /// Reads from `input` (which must outlive the bus); `source_name` names it in logs.
  LogBus(std::istream& input, std::string source_name, LogBusConfig config, const Clock& clock);

  [[nodiscard]] Result<can::CanFrame> receive(DurationNs timeout_ns) override;
  [[nodiscard]] Status send(const can::CanFrame& frame) override;
  [[nodiscard]] bool at_end() const override { return ended_ && !pending_; }
  [[nodiscard]] CanBusCounters counters() const override;
  [[nodiscard]] std::string name() const override { return "log:" + source_name_; }
  /// The reader's counters (lines, rejections by reason, clock jumps).
  [[nodiscard]] const can::CandumpCounters& reader_counters() const noexcept { return reader_.counters(); }

 private:
  bool fetch();  // reads the next wanted frame into pending_; false at the end

  std::unique_ptr<std::ifstream> file_;
  std::string source_name_;
  LogBusConfig config_;
  const Clock& clock_;
  can::CandumpReader reader_;
  log::RateLimitedLogger warn_;
  std::optional<can::CanFrame> pending_;
  bool ended_ = false;
  bool started_ = false;
  TimestampNs first_log_ns_ = 0;
  TimestampNs first_wall_ns_ = 0;
  CanBusCounters counters_;
};

/// An in-memory bus for tests: frames pushed by one thread are received by
/// another. Thread-safe.
class MemoryBus final : public CanBus {
 public:
  /// `loopback`: frames sent are also queued for receive().
  explicit MemoryBus(bool loopback = false) : loopback_(loopback) {}

  /// Queues a frame for receive().
  void push(can::CanFrame frame);
  /// No more frames will be pushed: at_end() once the queue is empty.
  void close();
  /// Every frame sent so far.
  [[nodiscard]] std::vector<can::CanFrame> sent() const;

  [[nodiscard]] Result<can::CanFrame> receive(DurationNs timeout_ns) override;
  [[nodiscard]] Status send(const can::CanFrame& frame) override;
  [[nodiscard]] bool at_end() const override;
  [[nodiscard]] CanBusCounters counters() const override;
  [[nodiscard]] std::string name() const override { return "memory"; }

 private:
  bool loopback_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<can::CanFrame> queue_;
  std::vector<can::CanFrame> sent_;
  bool closed_ = false;
  CanBusCounters counters_;
};

}  // namespace cooptraj::can_io
