#pragma once
/// @file stream_decoder.hpp
/// Bytes of one GNSS stream (serial port, UDP datagrams, TCP connection, log
/// file) in, `GnssSample`s out: framer + NovAtel / NMEA parsers + per-source
/// counters and clock-jump detection; or an INS CSV streamed line by line.
/// Pure; time is a parameter.

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/gnss/framer.hpp"
#include "cooptraj/gnss/ins_csv.hpp"
#include "cooptraj/gnss/nmea.hpp"
#include "cooptraj/gnss/novatel.hpp"
#include "cooptraj/gnss/sample.hpp"

namespace cooptraj::gnss {

/// Which protocols to look for.
enum class StreamFormat : std::uint8_t {
  kAuto,     ///< NovAtel and NMEA, told apart per message
  kNovatel,
  kNmea,
  kInsCsv,   ///< INS CSV rows, one per line (`ins_csv` gives the columns and conventions)
};

/// The format named "auto", "novatel", "nmea" or "ins_csv" (the agent config's gnss.format and
/// decode-gnss's --format); nullopt for another name.
[[nodiscard]] std::optional<StreamFormat> parse_stream_format(std::string_view name);

/// Options of a stream decoder.
struct StreamDecoderConfig {
  StreamFormat format = StreamFormat::kAuto;  ///< kAuto: NovAtel and NMEA
  FramerConfig framer;
  NovatelConfig novatel;
  NmeaConfig nmea;
  InsCsvConfig ins_csv;  ///< kInsCsv: columns (a header line in the stream, else `ins_csv.header`) and units
  /// Sensor time of a message stepping back, or forward by more than this,
  /// relative to the previous message of the same name counts as a clock
  /// jump [ns]. The sample is still delivered.
  DurationNs max_forward_jump_ns = 10 * kNsPerSecond;
  /// Use the GPS-UTC offset of NovAtel TIME logs (when valid) for later logs.
  bool use_receiver_utc_offset = true;
};

/// Counters of one source.
struct DecodeStats {
  std::uint64_t bytes = 0;
  std::uint64_t frames = 0;          ///< checksum-valid messages found
  std::uint64_t decoded = 0;         ///< messages turned into samples
  std::uint64_t garbage_bytes = 0;
  std::uint64_t bad_checksum = 0;
  std::uint64_t truncated = 0;       ///< cut-off messages or bodies shorter than the log needs
  std::uint64_t malformed = 0;       ///< valid checksum, unparsable field
  std::uint64_t unsupported = 0;     ///< valid messages of a type not decoded (GSV, PSRDOP2, responses, ...)
  std::uint64_t oversize = 0;
  std::uint64_t clock_jumps = 0;     ///< sensor time backwards or jumping forward
  std::uint64_t no_sensor_time = 0;  ///< decoded samples without a usable device time
  std::uint64_t before_header = 0;   ///< INS CSV rows before any header line (none configured)
  std::map<std::string, std::uint64_t> by_message;  ///< decoded samples per message name
  std::map<std::string, std::uint64_t> unsupported_by_message;  ///< unsupported per name
  /// Adds another source's counters.
  void merge(const DecodeStats& other);
};

/// One problem for rate-limited logging by the caller.
struct DecodeProblem {
  Status status;
  TimestampNs receive_stamp_ns = 0;
};

/// Decodes one byte stream. Not thread-safe; one per source (per TCP connection).
class StreamDecoder {
 public:
  explicit StreamDecoder(StreamDecoderConfig config = {});

  /// Feeds bytes that arrived at `receive_stamp_ns` (has_receive_time false:
  /// the source has no arrival time, e.g. a plain log file). Decoded samples are
  /// appended to `samples`; problems (bad checksum, truncated, malformed, clock
  /// jump — not unsupported messages) to `problems` when it is not null.
  void push(std::span<const std::uint8_t> bytes, bool has_receive_time, TimestampNs receive_stamp_ns,
            std::vector<GnssSample>& samples, std::vector<DecodeProblem>* problems = nullptr);
  /// Ends the stream: a trailing partial message is counted as truncated, and
  /// complete messages found behind it are decoded into `samples` (if not null).
  void finish(std::vector<GnssSample>* samples = nullptr, std::vector<DecodeProblem>* problems = nullptr);

  /// Counters so far (framer counters included).
  [[nodiscard]] DecodeStats stats() const;

 private:
  void decode_frame(const Frame& frame, std::vector<GnssSample>& samples, std::vector<DecodeProblem>* problems,
                    bool has_receive_time, TimestampNs receive_stamp_ns);
  /// INS CSV: the rows completed by the bytes pushed (or by the end).
  void decode_rows(std::vector<Result<GnssSample>>& rows, std::vector<GnssSample>& samples,
                   std::vector<DecodeProblem>* problems, bool has_receive_time, TimestampNs receive_stamp_ns);
  /// A decoded sample: stamps, clock-jump check, counters; appended to `samples`.
  void accept(GnssSample s, std::vector<GnssSample>& samples, std::vector<DecodeProblem>* problems,
              bool has_receive_time, TimestampNs receive_stamp_ns);
  void count_failure(const Status& status, const std::string& name, std::vector<DecodeProblem>* problems,
                     TimestampNs receive_stamp_ns);

  StreamDecoderConfig config_;
  Framer framer_;
  std::optional<InsCsvLineDecoder> ins_csv_;  ///< format kInsCsv
  NmeaContext nmea_context_;
  DecodeStats stats_;
  std::map<std::string, TimestampNs> last_sensor_stamp_ns_;
};

/// Clock-jump check shared by every source: true when `stamp_ns` goes back
/// from, or jumps more than `max_forward_jump_ns` past, `previous_ns`.
[[nodiscard]] bool is_clock_jump(TimestampNs previous_ns, TimestampNs stamp_ns, DurationNs max_forward_jump_ns) noexcept;

}  // namespace cooptraj::gnss
