#pragma once
/// @file decoder.hpp
/// Decoding CAN frames with a DBC database: raw bit extraction (Intel and
/// Motorola), sign, IEEE floats, scale/offset, value-table labels and simple
/// multiplexing.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/frame.hpp"
#include "cooptraj/common/status.hpp"

namespace cooptraj::can {

/// Whether `signal`'s bits lie inside a payload of `payload_len` bytes.
[[nodiscard]] bool signal_fits(const DbcSignal& signal, std::size_t payload_len) noexcept;

/// The raw bits of `signal` in `payload` as an unsigned integer (right-aligned).
/// Precondition: signal_fits(signal, payload.size()).
[[nodiscard]] std::uint64_t extract_raw_bits(const DbcSignal& signal, std::span<const std::uint8_t> payload) noexcept;

/// The physical value of raw bits: sign extension or IEEE reinterpretation,
/// then raw * scale + offset.
[[nodiscard]] double raw_to_physical(const DbcSignal& signal, std::uint64_t raw_bits) noexcept;

/// The raw integer value of raw bits (sign-extended for signed signals); used
/// for value tables and multiplexor values.
[[nodiscard]] std::int64_t raw_to_integer(const DbcSignal& signal, std::uint64_t raw_bits) noexcept;

/// One decoded signal.
struct DecodedSignal {
  const DbcSignal* signal = nullptr;  ///< into the decoder's database
  std::uint64_t raw_bits = 0;
  double value = 0.0;         ///< physical value [signal->unit]
  bool out_of_range = false;  ///< outside [minimum, maximum] where the DBC gives a range
  /// The value-table label of the raw value, empty when there is none.
  std::string_view label;
};

/// One decoded frame.
struct DecodedMessage {
  const DbcMessage* message = nullptr;        ///< into the decoder's database
  std::vector<DecodedSignal> signals;         ///< present signals in DBC order
  std::uint32_t signals_outside_payload = 0;  ///< signals skipped because the frame is shorter than their bits
  std::uint32_t signals_not_selected = 0;     ///< multiplexed signals whose multiplexor value did not match
  std::uint32_t signals_not_finite = 0;       ///< signals whose physical value overflows (or a float signal's NaN), dropped
};

/// Decodes frames with one database. The database must outlive the decoder.
class DbcDecoder {
 public:
  explicit DbcDecoder(const DbcDatabase& database) : database_(database) {}

  /// Decodes `frame`. Errors: kNotFound (no message with this id),
  /// kInvalidArgument (remote or error frame), kTruncated (the payload holds
  /// none of the message's signals although it has some).
  [[nodiscard]] Result<DecodedMessage> decode(const CanFrame& frame) const;

  [[nodiscard]] const DbcDatabase& database() const noexcept { return database_; }

 private:
  const DbcDatabase& database_;
};

}  // namespace cooptraj::can
