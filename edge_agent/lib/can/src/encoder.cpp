#include "cooptraj/can/encoder.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "cooptraj/can/decoder.hpp"

namespace cooptraj::can {
namespace {

/// Same numbering as decoder.cpp: Motorola MSB position in linear (MSB-first) numbering.
std::uint32_t motorola_msb_linear(std::uint32_t start_bit) noexcept {
  return (start_bit / 8U) * 8U + (7U - start_bit % 8U);
}

std::uint64_t mask_of(std::uint32_t length) noexcept {
  return length >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << length) - 1U;
}

/// Physical interval [lo, hi] the signal can carry: its bits, intersected with the DBC range.
struct Limits {
  double lo = 0.0;
  double hi = 0.0;
};

Limits physical_limits(const DbcSignal& s, double raw_lo, double raw_hi) noexcept {
  double a = raw_lo * s.scale + s.offset;
  double b = raw_hi * s.scale + s.offset;
  if (a > b) std::swap(a, b);
  if (s.has_range() && s.minimum <= s.maximum) {
    // Only a DBC range that overlaps the bit range narrows it (a bad range is ignored).
    const double lo = std::max(a, s.minimum), hi = std::min(b, s.maximum);
    if (lo <= hi) return {lo, hi};
  }
  return {a, b};
}

/// The physical target after clamping, and the flags.
double clamp_target(double physical, const Limits& lim, SignalEncoding& out) noexcept {
  if (std::isnan(physical)) {
    out.not_finite = out.clamped = true;
    return std::clamp(0.0, lim.lo, lim.hi);
  }
  if (std::isinf(physical)) out.not_finite = true;
  if (physical < lim.lo || physical > lim.hi) {
    out.clamped = true;
    return std::clamp(physical, lim.lo, lim.hi);
  }
  return physical;
}

SignalEncoding encode_float(const DbcSignal& s, double physical) noexcept {
  SignalEncoding out;
  const double scale = s.scale == 0.0 ? 1.0 : s.scale;
  const double raw_max = s.value_type == ValueType::kFloat32 ? static_cast<double>(std::numeric_limits<float>::max())
                                                             : std::numeric_limits<double>::max();
  // Scale the raw limits without overflowing to inf.
  const double reach = raw_max / std::max(1.0, std::fabs(scale));
  const Limits lim = physical_limits(s, -reach, reach);
  const double target = clamp_target(physical, lim, out);
  const double raw = (target - s.offset) / scale;
  if (s.value_type == ValueType::kFloat32) {
    const auto f = static_cast<float>(std::clamp(raw, -raw_max, raw_max));
    out.raw_bits = std::bit_cast<std::uint32_t>(f);
  } else {
    out.raw_bits = std::bit_cast<std::uint64_t>(raw);
  }
  out.encoded_value = raw_to_physical(s, out.raw_bits);
  return out;
}

}  // namespace

SignalEncoding physical_to_raw(const DbcSignal& s, double physical) noexcept {
  if (s.value_type != ValueType::kInteger) return encode_float(s, physical);
  SignalEncoding out;
  const std::uint32_t n = std::clamp<std::uint32_t>(s.length, 1U, 64U);
  // Raw integer range of the bits, as doubles (exact up to 2^53; beyond, the
  // clamp below keeps the conversion in range).
  const double raw_lo = s.is_signed ? -std::ldexp(1.0, static_cast<int>(n) - 1) : 0.0;
  const double raw_hi = s.is_signed ? std::ldexp(1.0, static_cast<int>(n) - 1) - 1.0 : std::ldexp(1.0, static_cast<int>(n)) - 1.0;
  if (s.scale == 0.0) {  // a degenerate DBC signal: every raw value means `offset`
    out.clamped = !(physical == s.offset);
    out.not_finite = !std::isfinite(physical);
    out.encoded_value = s.offset;
    return out;
  }
  const Limits lim = physical_limits(s, raw_lo, raw_hi);
  const double target = clamp_target(physical, lim, out);
  // Raw limits that decode inside [lo, hi] (the DBC bounds are often written
  // rounded, so the nearest raw value may lie just outside).
  double r_lo = (lim.lo - s.offset) / s.scale, r_hi = (lim.hi - s.offset) / s.scale;
  if (r_lo > r_hi) std::swap(r_lo, r_hi);
  r_lo = std::max(raw_lo, std::ceil(r_lo - 1e-9));
  r_hi = std::min(raw_hi, std::floor(r_hi + 1e-9));
  double raw = std::nearbyint((target - s.offset) / s.scale);
  if (r_lo <= r_hi) raw = std::clamp(raw, r_lo, r_hi);
  raw = std::clamp(raw, raw_lo, raw_hi);
  if (s.is_signed) {
    const auto v = raw >= 9.2233720368547758e18 ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(raw);
    out.raw_bits = static_cast<std::uint64_t>(v) & mask_of(n);
  } else {
    out.raw_bits = raw >= 1.8446744073709552e19 ? mask_of(n) : static_cast<std::uint64_t>(raw);
  }
  out.encoded_value = raw_to_physical(s, out.raw_bits);
  return out;
}

void insert_raw_bits(const DbcSignal& s, std::uint64_t raw_bits, std::span<std::uint8_t> payload) noexcept {
  if (s.byte_order == ByteOrder::kIntel) {
    for (std::uint32_t i = 0; i < s.length; ++i) {
      const std::uint32_t pos = s.start_bit + i;
      const auto bit = static_cast<std::uint8_t>(1U << (pos % 8U));
      if ((raw_bits >> i) & 1U) {
        payload[pos / 8U] |= bit;
      } else {
        payload[pos / 8U] &= static_cast<std::uint8_t>(~bit);
      }
    }
  } else {
    // MSB first: linear position msb + i carries bit (length - 1 - i).
    const std::uint32_t msb = motorola_msb_linear(s.start_bit);
    for (std::uint32_t i = 0; i < s.length; ++i) {
      const std::uint32_t lin = msb + i;
      const auto bit = static_cast<std::uint8_t>(1U << (7U - lin % 8U));
      if ((raw_bits >> (s.length - 1U - i)) & 1U) {
        payload[lin / 8U] |= bit;
      } else {
        payload[lin / 8U] &= static_cast<std::uint8_t>(~bit);
      }
    }
  }
}

Result<CanFrame> DbcEncoder::encode(const DbcMessage& message, std::span<const SignalValue> values,
                                    TimestampNs receive_stamp_ns, std::string_view interface,
                                    EncodeReport* report) const {
  if (message.pseudo) return Status{StatusCode::kInvalidArgument, message.name + " is no frame (pseudo message)"};
  if (message.dlc > kMaxFdLen || (message.dlc > kMaxClassicLen && !is_valid_fd_len(message.dlc))) {
    return Status{StatusCode::kInvalidArgument,
                  message.name + ": DLC " + std::to_string(message.dlc) + " is no CAN / CAN FD length"};
  }
  EncodeReport local;
  EncodeReport& r = report != nullptr ? *report : local;
  r = EncodeReport{};
  CanFrame frame;
  frame.id = message.id;
  frame.extended = message.extended;
  frame.len = static_cast<std::uint8_t>(message.dlc);
  frame.fd = message.dlc > kMaxClassicLen;
  frame.interface = std::string(interface);
  frame.receive_stamp_ns = receive_stamp_ns;
  const std::span<std::uint8_t> payload(frame.data.data(), frame.len);

  for (const SignalValue& v : values) {
    if (message.find_signal(v.signal) == nullptr) ++r.unknown_signals;
  }
  auto value_of = [&](const DbcSignal& s) -> const SignalValue* {
    for (const SignalValue& v : values) {
      if (v.signal == s.name) return &v;
    }
    return nullptr;
  };
  // The multiplexor's encoded raw value selects the m<n> signals.
  std::uint64_t mux_value = 0;
  if (const DbcSignal* mux = message.multiplexor(); mux != nullptr) {
    if (const SignalValue* v = value_of(*mux)) {
      mux_value = static_cast<std::uint64_t>(raw_to_integer(*mux, physical_to_raw(*mux, v->value).raw_bits));
    }
  }
  for (const DbcSignal& s : message.signals) {
    if (s.mux_role == MuxRole::kMultiplexed && s.mux_value != mux_value) {
      ++r.not_selected;
      continue;
    }
    if (!signal_fits(s, payload.size())) continue;  // parse_dbc allows bits past the DLC; they cannot be sent
    const SignalValue* v = value_of(s);
    if (v == nullptr) {
      ++r.defaulted;
      continue;
    }
    const SignalEncoding e = physical_to_raw(s, v->value);
    insert_raw_bits(s, e.raw_bits, payload);
    ++r.signals_written;
    if (e.clamped) {
      ++r.clamped;
      r.clamped_names.push_back(s.name);
    }
    if (e.not_finite) ++r.not_finite;
  }
  return frame;
}

Result<CanFrame> DbcEncoder::encode(std::string_view message_name, std::span<const SignalValue> values,
                                    TimestampNs receive_stamp_ns, std::string_view interface,
                                    EncodeReport* report) const {
  const DbcMessage* m = database_.find_message(message_name);
  if (m == nullptr) return Status{StatusCode::kNotFound, "no message '" + std::string(message_name) + "' in " + database_.source};
  return encode(*m, values, receive_stamp_ns, interface, report);
}

}  // namespace cooptraj::can
