// DBC encoding (encoder.hpp) against the decoder: raw bit placement in both
// byte orders, sign, floats, quantisation, clamping of out-of-range / NaN
// values, multiplexing and the frame a message encodes to.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "cooptraj/can/decoder.hpp"
#include "cooptraj/can/encoder.hpp"

namespace cooptraj::can {
namespace {

DbcSignal make_signal(std::uint32_t start, std::uint32_t length, ByteOrder order, bool is_signed, double scale = 1.0,
                      double offset = 0.0, double min = 0.0, double max = 0.0) {
  DbcSignal s;
  s.name = "S";
  s.start_bit = start;
  s.length = length;
  s.byte_order = order;
  s.is_signed = is_signed;
  s.scale = scale;
  s.offset = offset;
  s.minimum = min;
  s.maximum = max;
  return s;
}

/// A Motorola start bit (MSB, sawtooth numbering) from the MSB's linear position.
std::uint32_t motorola_start(std::uint32_t msb_linear) { return (msb_linear / 8U) * 8U + (7U - msb_linear % 8U); }

TEST(DbcEncoder, RawBitsRoundTripInBothByteOrdersAndLeaveOtherBitsAlone) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 4000; ++trial) {
    const auto length = static_cast<std::uint32_t>(1 + rng() % 64);
    const bool intel = (rng() & 1U) != 0;
    const auto first = static_cast<std::uint32_t>(rng() % (64 - length + 1));  // first bit in the frame's bit order
    const DbcSignal s = make_signal(intel ? first : motorola_start(first), length,
                                    intel ? ByteOrder::kIntel : ByteOrder::kMotorola, false);
    ASSERT_TRUE(signal_fits(s, 8));
    std::array<std::uint8_t, 8> payload{};
    for (auto& b : payload) b = static_cast<std::uint8_t>(rng());
    const std::array<std::uint8_t, 8> before = payload;
    const std::uint64_t mask = length == 64 ? ~0ULL : (1ULL << length) - 1;
    const std::uint64_t raw = rng() & mask;
    insert_raw_bits(s, raw, payload);
    ASSERT_EQ(extract_raw_bits(s, payload), raw) << "length " << length << (intel ? " intel" : " motorola");
    // Writing the old bits back restores the payload: nothing else was touched.
    insert_raw_bits(s, extract_raw_bits(s, before), payload);
    ASSERT_EQ(payload, before);
  }
}

TEST(DbcEncoder, KnownMotorolaAndIntelLayouts) {
  // Motorola 16 bits from start bit 7: byte 0 = MSB, byte 1 = LSB.
  std::array<std::uint8_t, 8> p{};
  insert_raw_bits(make_signal(7, 16, ByteOrder::kMotorola, false), 0x1234, p);
  EXPECT_EQ(p[0], 0x12);
  EXPECT_EQ(p[1], 0x34);
  // Intel 12 bits from bit 12: low nibble of the value in byte 1's high nibble.
  p = {};
  insert_raw_bits(make_signal(12, 12, ByteOrder::kIntel, false), 0xABC, p);
  EXPECT_EQ(p[1], 0xC0);
  EXPECT_EQ(p[2], 0xAB);
}

TEST(DbcEncoder, QuantisesWithinHalfAFactorStepSignedAndUnsigned) {
  std::mt19937 rng(11);
  const DbcSignal signals[] = {
      make_signal(7, 16, ByteOrder::kMotorola, true, 0.0002, 0.0, -6.5, 6.5),
      make_signal(0, 16, ByteOrder::kIntel, true, 0.0001, 0.0, -3.2768, 3.2767),
      make_signal(12, 12, ByteOrder::kIntel, false, 0.08, -40.0, -40.0, 287.6),
      make_signal(7, 15, ByteOrder::kMotorola, false, 0.1, -1600.0, -1600.0, 1676.7),
      make_signal(20, 7, ByteOrder::kIntel, true, 0.5, 3.0, 0.0, 0.0),  // no DBC range: the bits' range
  };
  for (const DbcSignal& s : signals) {
    const double lo = s.has_range() ? s.minimum : (s.is_signed ? -64 : 0) * s.scale + s.offset;
    const double hi = s.has_range() ? s.maximum : (s.is_signed ? 63 : 127) * s.scale + s.offset;
    std::uniform_real_distribution<double> value(lo, hi);
    for (int i = 0; i < 500; ++i) {
      const double v = value(rng);
      const SignalEncoding e = physical_to_raw(s, v);
      EXPECT_FALSE(e.clamped) << v;
      std::array<std::uint8_t, 8> p{};
      insert_raw_bits(s, e.raw_bits, p);
      const double decoded = raw_to_physical(s, extract_raw_bits(s, p));
      EXPECT_NEAR(decoded, v, 0.5 * s.scale + 1e-9) << "start " << s.start_bit;
      EXPECT_DOUBLE_EQ(decoded, e.encoded_value);
    }
  }
  // A negative value really is two's complement in the frame.
  const DbcSignal yaw = signals[0];
  EXPECT_EQ(physical_to_raw(yaw, -0.0002).raw_bits, 0xFFFFU);
}

TEST(DbcEncoder, ClampsOutOfRangeAndNonFiniteValuesAndReportsThem) {
  const DbcSignal speed = make_signal(12, 12, ByteOrder::kIntel, false, 0.08, -40.0, -40.0, 287.6);
  SignalEncoding e = physical_to_raw(speed, 1000.0);
  EXPECT_TRUE(e.clamped);
  EXPECT_FALSE(e.not_finite);
  EXPECT_NEAR(e.encoded_value, 287.6, 1e-9);
  e = physical_to_raw(speed, -100.0);
  EXPECT_TRUE(e.clamped);
  EXPECT_NEAR(e.encoded_value, -40.0, 1e-9);
  e = physical_to_raw(speed, std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(e.clamped && e.not_finite);
  EXPECT_NEAR(e.encoded_value, 0.0, 0.04 + 1e-9);  // NaN -> nearest to physical 0
  e = physical_to_raw(speed, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(e.clamped && e.not_finite);
  EXPECT_NEAR(e.encoded_value, 287.6, 1e-9);
  // DBC range wider than the bits: the bits win (8-bit signed, scale 1 -> [-128, 127]).
  const DbcSignal narrow = make_signal(0, 8, ByteOrder::kIntel, true, 1.0, 0.0, -1000.0, 1000.0);
  e = physical_to_raw(narrow, 500.0);
  EXPECT_TRUE(e.clamped);
  EXPECT_DOUBLE_EQ(e.encoded_value, 127.0);
  EXPECT_DOUBLE_EQ(physical_to_raw(narrow, -500.0).encoded_value, -128.0);
  // A range bound that is no whole raw step never encodes past it.
  const DbcSignal rounded = make_signal(0, 16, ByteOrder::kIntel, false, 0.03, 0.0, 0.0, 100.01);
  e = physical_to_raw(rounded, 100.01);
  EXPECT_LE(e.encoded_value, 100.01);
  EXPECT_FALSE(e.clamped);
}

TEST(DbcEncoder, FloatSignalsRoundTrip) {
  DbcSignal f32 = make_signal(0, 32, ByteOrder::kIntel, false);
  f32.value_type = ValueType::kFloat32;
  DbcSignal f64 = make_signal(7, 64, ByteOrder::kMotorola, false, 2.0, 1.0);
  f64.value_type = ValueType::kFloat64;
  std::array<std::uint8_t, 8> p{};
  insert_raw_bits(f32, physical_to_raw(f32, -12.375).raw_bits, p);
  EXPECT_DOUBLE_EQ(raw_to_physical(f32, extract_raw_bits(f32, p)), -12.375);
  insert_raw_bits(f64, physical_to_raw(f64, 3.0e10 + 0.125).raw_bits, p);
  EXPECT_DOUBLE_EQ(raw_to_physical(f64, extract_raw_bits(f64, p)), 3.0e10 + 0.125);
  EXPECT_TRUE(physical_to_raw(f32, std::numeric_limits<double>::quiet_NaN()).not_finite);
}

constexpr const char* kDbc = R"(VERSION ""
BO_ 291 Motion: 8 ECU
 SG_ Speed : 7|16@0+ (0.01,0) [0|655.35] "km/h" EDGE
 SG_ Yaw : 23|16@0- (0.001,0) [-32.768|32.767] "deg/s" EDGE
 SG_ Steer : 32|14@1- (0.1,0) [-819.2|819.1] "deg" EDGE
BO_ 2147484160 Muxed: 8 ECU
 SG_ Page M : 0|8@1+ (1,0) [0|255] "" EDGE
 SG_ A m0 : 8|16@1+ (0.5,0) [0|0] "" EDGE
 SG_ B m1 : 8|16@1- (0.25,0) [0|0] "" EDGE
BO_ 1024 Big: 64 ECU
 SG_ Last : 504|8@1+ (1,0) [0|255] "" EDGE
)";

DbcDatabase database() {
  std::istringstream in(kDbc);
  return parse_dbc(in, "encoder.dbc");
}

TEST(DbcEncoder, EncodesAFrameTheDecoderReadsBack) {
  const DbcDatabase db = database();
  const DbcEncoder encoder(db);
  const DbcDecoder decoder(db);
  const SignalValue values[] = {{"Speed", 88.88}, {"Yaw", -12.345}, {"Steer", -123.4}, {"Nope", 1.0}};
  EncodeReport report;
  const auto frame = encoder.encode("Motion", values, 1'700'000'000'123'456'000, "can0", &report);
  ASSERT_TRUE(frame) << frame.status().to_string();
  EXPECT_EQ(frame->id, 291U);
  EXPECT_FALSE(frame->extended);
  EXPECT_EQ(frame->len, 8);
  EXPECT_EQ(frame->interface, "can0");
  EXPECT_EQ(report.signals_written, 3U);
  EXPECT_EQ(report.unknown_signals, 1U);
  EXPECT_EQ(report.clamped, 0U);
  const auto decoded = decoder.decode(*frame);
  ASSERT_TRUE(decoded);
  ASSERT_EQ(decoded->signals.size(), 3U);
  EXPECT_NEAR(decoded->signals[0].value, 88.88, 0.005 + 1e-9);
  EXPECT_NEAR(decoded->signals[1].value, -12.345, 0.0005 + 1e-9);
  EXPECT_NEAR(decoded->signals[2].value, -123.4, 0.05 + 1e-9);
  for (const DecodedSignal& s : decoded->signals) EXPECT_FALSE(s.out_of_range);

  EXPECT_EQ(encoder.encode("Nope", values, 0, "can0").status().code(), StatusCode::kNotFound);
}

TEST(DbcEncoder, WritesOnlyTheMultiplexedSignalsTheMultiplexorSelects) {
  const DbcDatabase db = database();
  const DbcEncoder encoder(db);
  const DbcDecoder decoder(db);
  const SignalValue values[] = {{"Page", 1}, {"A", 100.0}, {"B", -7.25}};
  EncodeReport report;
  const auto frame = encoder.encode("Muxed", values, 0, "can1", &report);
  ASSERT_TRUE(frame);
  EXPECT_TRUE(frame->extended);
  EXPECT_EQ(frame->id, 512U);
  EXPECT_EQ(report.not_selected, 1U);
  const auto decoded = decoder.decode(*frame);
  ASSERT_TRUE(decoded);
  ASSERT_EQ(decoded->signals.size(), 2U);
  EXPECT_EQ(decoded->signals[1].signal->name, "B");
  EXPECT_DOUBLE_EQ(decoded->signals[1].value, -7.25);
}

TEST(DbcEncoder, LongMessagesBecomeCanFdFrames) {
  const DbcDatabase db = database();
  const DbcEncoder encoder(db);
  const SignalValue values[] = {{"Last", 300.0}};
  EncodeReport report;
  const auto frame = encoder.encode("Big", values, 0, "can0", &report);
  ASSERT_TRUE(frame);
  EXPECT_TRUE(frame->fd);
  EXPECT_EQ(frame->len, 64);
  EXPECT_EQ(frame->data[63], 255);  // clamped to the maximum
  EXPECT_EQ(report.clamped, 1U);
  ASSERT_EQ(report.clamped_names.size(), 1U);
  EXPECT_EQ(report.clamped_names[0], "Last");
}

}  // namespace
}  // namespace cooptraj::can
