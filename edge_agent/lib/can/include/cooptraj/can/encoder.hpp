#pragma once
/// @file encoder.hpp
/// The inverse of decoder.hpp: physical signal values -> raw bits -> CAN
/// frame payloads with a DBC database (Intel and Motorola byte order, signed,
/// IEEE float, scale/offset, simple multiplexing).
///
/// Quantisation: raw = round((physical - offset) / scale), so a decoded value
/// is within scale / 2 of what was encoded. A value outside the signal's DBC
/// range [minimum, maximum] (where given) or outside what its bits can hold is
/// clamped to the nearest representable value inside both, and reported. A
/// non-finite value is reported too: NaN encodes as the representable value
/// nearest to physical 0 (so a missing input reads "0 / at rest", never a full
/// scale step), +inf / -inf as the upper / lower limit. Nothing throws per value.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/frame.hpp"
#include "cooptraj/common/status.hpp"

namespace cooptraj::can {

/// Raw bits of one physical value and what the conversion had to change.
struct SignalEncoding {
  std::uint64_t raw_bits = 0;  ///< right-aligned, `length` bits (two's complement for signed)
  double encoded_value = 0.0;  ///< the physical value the raw bits decode to [signal unit]
  bool clamped = false;        ///< the value was outside the DBC range or the bit range and was clamped
  bool not_finite = false;     ///< the value was NaN or infinite
};

/// Converts a physical value [signal unit] to raw bits: round, clamp, two's
/// complement / IEEE bits. Never fails (see the file comment for clamping).
[[nodiscard]] SignalEncoding physical_to_raw(const DbcSignal& signal, double physical) noexcept;

/// Writes `raw_bits` into `payload` at the signal's position (the inverse of
/// extract_raw_bits); other bits stay as they are. Precondition:
/// signal_fits(signal, payload.size()).
void insert_raw_bits(const DbcSignal& signal, std::uint64_t raw_bits, std::span<std::uint8_t> payload) noexcept;

/// One physical value for a signal of a message, by signal name.
struct SignalValue {
  std::string_view signal;  ///< DBC signal name
  double value = 0.0;       ///< physical value [signal unit]
};

/// What encoding one message did, per signal problem.
struct EncodeReport {
  std::uint32_t signals_written = 0;
  std::uint32_t clamped = 0;             ///< values clamped to range (not_finite ones included)
  std::uint32_t not_finite = 0;          ///< NaN / infinite values
  std::uint32_t unknown_signals = 0;     ///< values naming no signal of the message (ignored)
  std::uint32_t defaulted = 0;           ///< signals without a value: raw bits left 0
  std::uint32_t not_selected = 0;        ///< multiplexed signals not selected by the multiplexor value given
  std::vector<std::string> clamped_names;  ///< names of the clamped signals, for logging
};

/// Encodes messages of one database. The database must outlive the encoder.
class DbcEncoder {
 public:
  explicit DbcEncoder(const DbcDatabase& database) : database_(database) {}

  /// A frame of `message` (id, extended flag, len = DLC, FD when DLC > 8)
  /// carrying `values`, stamped `receive_stamp_ns` on `interface`. Signals
  /// without a value keep raw 0; multiplexed signals are written only when
  /// the multiplexor's value (given in `values`, else 0) selects them.
  /// Errors: kInvalidArgument for a pseudo message or a DLC no frame can carry.
  [[nodiscard]] Result<CanFrame> encode(const DbcMessage& message, std::span<const SignalValue> values,
                                        TimestampNs receive_stamp_ns, std::string_view interface,
                                        EncodeReport* report = nullptr) const;
  /// Same by message name; kNotFound when the database has no such message.
  [[nodiscard]] Result<CanFrame> encode(std::string_view message_name, std::span<const SignalValue> values,
                                        TimestampNs receive_stamp_ns, std::string_view interface,
                                        EncodeReport* report = nullptr) const;

  [[nodiscard]] const DbcDatabase& database() const noexcept { return database_; }

 private:
  const DbcDatabase& database_;
};

}  // namespace cooptraj::can
