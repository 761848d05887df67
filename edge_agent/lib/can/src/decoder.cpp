#include "cooptraj/can/decoder.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace cooptraj::can {
namespace {

/// Motorola bits are numbered MSB first across bytes ("linear" numbering):
/// linear = byte * 8 + (7 - bit_in_byte). A signal occupies `length`
/// consecutive linear positions starting at its MSB.
std::uint32_t motorola_msb_linear(std::uint32_t start_bit) noexcept {
  return (start_bit / 8U) * 8U + (7U - start_bit % 8U);
}

}  // namespace

bool signal_fits(const DbcSignal& signal, std::size_t payload_len) noexcept {
  const std::uint64_t bits = static_cast<std::uint64_t>(payload_len) * 8U;
  if (signal.length == 0 || signal.length > 64) return false;
  if (signal.byte_order == ByteOrder::kIntel) {
    return static_cast<std::uint64_t>(signal.start_bit) + signal.length <= bits;
  }
  return static_cast<std::uint64_t>(motorola_msb_linear(signal.start_bit)) + signal.length <= bits;
}

std::uint64_t extract_raw_bits(const DbcSignal& signal, std::span<const std::uint8_t> payload) noexcept {
  std::uint64_t raw = 0;
  if (signal.byte_order == ByteOrder::kIntel) {
    // LSB at start_bit, increasing bit numbers (bit b of byte k is k*8+b).
    for (std::uint32_t i = 0; i < signal.length; ++i) {
      const std::uint32_t pos = signal.start_bit + i;
      const std::uint64_t bit = (payload[pos / 8U] >> (pos % 8U)) & 1U;
      raw |= bit << i;
    }
  } else {
    const std::uint32_t msb = motorola_msb_linear(signal.start_bit);
    for (std::uint32_t i = 0; i < signal.length; ++i) {
      const std::uint32_t lin = msb + i;
      const std::uint64_t bit = (payload[lin / 8U] >> (7U - lin % 8U)) & 1U;
      raw = (raw << 1U) | bit;
    }
  }
  return raw;
}

std::int64_t raw_to_integer(const DbcSignal& signal, std::uint64_t raw_bits) noexcept {
  if (signal.is_signed && signal.length < 64 && ((raw_bits >> (signal.length - 1U)) & 1U) != 0) {
    raw_bits |= ~((std::uint64_t{1} << signal.length) - 1U);  // sign-extend
  }
  return static_cast<std::int64_t>(raw_bits);
}

double raw_to_physical(const DbcSignal& signal, std::uint64_t raw_bits) noexcept {
  double raw = 0.0;
  switch (signal.value_type) {
    case ValueType::kFloat32:
      raw = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw_bits)));
      break;
    case ValueType::kFloat64: raw = std::bit_cast<double>(raw_bits); break;
    case ValueType::kInteger:
      raw = signal.is_signed ? static_cast<double>(raw_to_integer(signal, raw_bits)) : static_cast<double>(raw_bits);
      break;
  }
  return raw * signal.scale + signal.offset;
}

Result<DecodedMessage> DbcDecoder::decode(const CanFrame& frame) const {
  if (frame.error) return Status{StatusCode::kInvalidArgument, "error frame"};
  if (frame.remote) return Status{StatusCode::kInvalidArgument, "remote frame carries no data"};
  const DbcMessage* message = database_.find_message(frame.id, frame.extended);
  if (message == nullptr) return Status{StatusCode::kNotFound, "no DBC message for this id"};
  DecodedMessage out;
  out.message = message;
  out.signals.reserve(message->signals.size());
  const std::span<const std::uint8_t> payload = frame.payload();

  // Simple multiplexing: the multiplexor's raw value selects the m<n> signals.
  bool have_mux = false;
  std::uint64_t mux_value = 0;
  if (const DbcSignal* mux = message->multiplexor(); mux != nullptr && signal_fits(*mux, payload.size())) {
    have_mux = true;
    mux_value = static_cast<std::uint64_t>(raw_to_integer(*mux, extract_raw_bits(*mux, payload)));
  }
  for (const DbcSignal& signal : message->signals) {
    if (signal.mux_role == MuxRole::kMultiplexed && (!have_mux || signal.mux_value != mux_value)) {
      ++out.signals_not_selected;
      continue;
    }
    if (!signal_fits(signal, payload.size())) {
      ++out.signals_outside_payload;
      continue;
    }
    DecodedSignal d;
    d.signal = &signal;
    d.raw_bits = extract_raw_bits(signal, payload);
    d.value = raw_to_physical(signal, d.raw_bits);
    if (!std::isfinite(d.value)) {
      // A scale like 1e308 overflows, a float signal may carry NaN: never hand out inf / nan.
      ++out.signals_not_finite;
      continue;
    }
    if (signal.has_range()) {
      // Half a raw step of slack: DBC bounds are written rounded (645.35 for 65535 * 0.01 - 10).
      const double slack = 0.5 * std::fabs(signal.scale) + 1e-9 * std::fabs(signal.maximum - signal.minimum);
      d.out_of_range = d.value < signal.minimum - slack || d.value > signal.maximum + slack;
    }
    if (!signal.value_table.empty()) {
      const auto it = signal.value_table.find(raw_to_integer(signal, d.raw_bits));
      if (it != signal.value_table.end()) d.label = it->second;
    }
    out.signals.push_back(d);
  }
  if (out.signals.empty() && out.signals_outside_payload > 0 && out.signals_not_finite == 0) {
    return Status{StatusCode::kTruncated, "frame of " + std::to_string(frame.len) + " bytes holds none of " +
                                              message->name + "'s signals (DLC " + std::to_string(message->dlc) + ")"};
  }
  return out;
}

}  // namespace cooptraj::can
