// DBC parsing and decoding on hand-made databases: Intel, Motorola, signed,
// floats, multiplexing, extended ids, value tables, comments, errors.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/decoder.hpp"

namespace cooptraj::can {
namespace {

constexpr const char* kDbc = R"(VERSION "1.0"

NS_ :
    NS_DESC_
    CM_
    BA_DEF_
    SG_MUL_VAL_

BS_:

BU_: ECU1 ECU2
VAL_TABLE_ GearTable 0 "P" 1 "R" 2 "N" 3 "D" ;

BO_ 256 Intel: 8 ECU1
 SG_ U16 : 0|16@1+ (0.01,-10) [-10|645.35] "km/h" ECU2
 SG_ S12 : 16|12@1- (0.5,0) [-1024|1023.5] "deg" ECU2,ECU1
 SG_ Bit : 28|1@1+ (1,0) [0|1] "" ECU2
 SG_ Gear : 32|3@1+ (1,0) [0|3] "" ECU2

BO_ 512 Motorola: 8 ECU1
 SG_ M16 : 7|16@0+ (1,0) [0|0] "" ECU2
 SG_ M12s : 23|12@0- (1,0) [0|0] "" ECU2
 SG_ M4 : 27|4@0+ (1,0) [0|0] "" ECU2
 SG_ Cross : 39|10@0+ (2,1) [0|0] "" ECU2

BO_ 2566844901 ExtMux: 8 ECU2
 SG_ Mux M : 0|8@1+ (1,0) [0|0] "" ECU1
 SG_ A m0 : 8|16@1+ (1,0) [0|0] "" ECU1
 SG_ B m1 : 8|16@1- (1,0) [0|0] "" ECU1
 SG_ C : 56|8@1+ (1,0) [0|0] "" ECU1

BO_ 768 Floats: 8 ECU1
 SG_ F32 : 0|32@1- (2,0) [0|0] "" ECU2
 SG_ Tail : 32|32@1+ (1,0) [0|0] "" ECU2

BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX
 SG_ Unused : 0|8@1+ (1,0) [0|0] "" Vector__XXX

CM_ "database comment";
CM_ BO_ 256 "intel message";
CM_ SG_ 256 U16 "speed, on
two lines; with a \"quote\"";
CM_ BU_ ECU1 "node";
CM_ SG_ 999 Nope "dangling";
BA_DEF_ BO_ "GenMsgCycleTime" INT 0 10000;
BA_ "GenMsgCycleTime" BO_ 256 100;
VAL_ 256 Gear 0 "P" 1 "R" 2 "N" 3 "D" ;
VAL_ 999 Nope 0 "x" ;
SIG_VALTYPE_ 768 F32 : 1;
)";

DbcDatabase parse(const std::string& text, const char* name = "mem.dbc") {
  std::istringstream in(text);
  return parse_dbc(in, name);
}

CanFrame frame_of(std::uint32_t id, bool extended, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

const DecodedSignal* find(const DecodedMessage& m, std::string_view name) {
  for (const DecodedSignal& s : m.signals) {
    if (s.signal->name == name) return &s;
  }
  return nullptr;
}

TEST(DbcParser, ReadsMessagesSignalsAndAttributes) {
  const DbcDatabase db = parse(kDbc);
  EXPECT_EQ(db.version, "1.0");
  EXPECT_EQ(db.nodes, (std::vector<std::string>{"ECU1", "ECU2"}));
  ASSERT_EQ(db.messages.size(), 5U);
  EXPECT_EQ(db.signal_count(), 15U);
  const DbcMessage* intel = db.find_message(256, false);
  ASSERT_NE(intel, nullptr);
  EXPECT_EQ(intel->name, "Intel");
  EXPECT_EQ(intel->dlc, 8U);
  EXPECT_EQ(intel->transmitter, "ECU1");
  EXPECT_EQ(intel->comment, "intel message");
  EXPECT_EQ(intel->line, 14U);
  const DbcSignal* u16 = intel->find_signal("U16");
  ASSERT_NE(u16, nullptr);
  EXPECT_EQ(u16->byte_order, ByteOrder::kIntel);
  EXPECT_FALSE(u16->is_signed);
  EXPECT_DOUBLE_EQ(u16->scale, 0.01);
  EXPECT_DOUBLE_EQ(u16->offset, -10.0);
  EXPECT_DOUBLE_EQ(u16->minimum, -10.0);
  EXPECT_DOUBLE_EQ(u16->maximum, 645.35);
  EXPECT_EQ(u16->unit, "km/h");
  EXPECT_EQ(u16->comment, "speed, on\ntwo lines; with a \"quote\"");
  EXPECT_EQ(intel->find_signal("S12")->receivers, (std::vector<std::string>{"ECU2", "ECU1"}));
  EXPECT_EQ(intel->find_signal("Gear")->value_table.at(3), "D");
  EXPECT_EQ(db.value_tables.at("GearTable").at(1), "R");
  EXPECT_EQ(db.comment, "database comment");
  EXPECT_EQ(db.dangling_references, 2U);
  EXPECT_GE(db.skipped_statements, 2U);  // BA_DEF_, BA_
  EXPECT_EQ(db.find_message(768, false)->find_signal("F32")->value_type, ValueType::kFloat32);
}

TEST(DbcParser, Bit31MarksExtendedIds) {
  const DbcDatabase db = parse(kDbc);
  const DbcMessage* m = db.find_message(0x18FEF1E5, true);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->name, "ExtMux");
  EXPECT_TRUE(m->extended);
  EXPECT_EQ(db.find_message(0x18FEF1E5, false), nullptr);
  EXPECT_EQ(m->multiplexor()->name, "Mux");
  EXPECT_EQ(m->find_signal("B")->mux_role, MuxRole::kMultiplexed);
  EXPECT_EQ(m->find_signal("B")->mux_value, 1U);
  // The pseudo message is kept but never matched against the bus.
  const DbcMessage* pseudo = db.find_message("VECTOR__INDEPENDENT_SIG_MSG");
  ASSERT_NE(pseudo, nullptr);
  EXPECT_TRUE(pseudo->pseudo);
  EXPECT_EQ(db.find_message(0, true), nullptr);
}

TEST(DbcDecoder, DecodesIntelUnsignedSignedAndLabels) {
  const DbcDatabase db = parse(kDbc);
  const DbcDecoder decoder(db);
  const auto m = decoder.decode(frame_of(256, false, {0x34, 0x12, 0xFD, 0x1F, 0x03, 0, 0, 0}));
  ASSERT_TRUE(m) << m.status().to_string();
  ASSERT_EQ(m->signals.size(), 4U);
  EXPECT_NEAR(find(*m, "U16")->value, 0x1234 * 0.01 - 10.0, 1e-9);
  EXPECT_EQ(find(*m, "S12")->raw_bits, 0xFFDU);
  EXPECT_DOUBLE_EQ(find(*m, "S12")->value, -1.5);
  EXPECT_DOUBLE_EQ(find(*m, "Bit")->value, 1.0);
  EXPECT_DOUBLE_EQ(find(*m, "Gear")->value, 3.0);
  EXPECT_EQ(find(*m, "Gear")->label, "D");
  EXPECT_FALSE(find(*m, "Gear")->out_of_range);
}

TEST(DbcDecoder, FlagsValuesOutsideTheDbcRange) {
  const DbcDatabase db = parse(kDbc);
  const auto m = DbcDecoder(db).decode(frame_of(256, false, {0, 0, 0, 0, 0x07, 0, 0, 0}));
  ASSERT_TRUE(m);
  EXPECT_TRUE(find(*m, "Gear")->out_of_range);
  EXPECT_TRUE(find(*m, "Gear")->label.empty());
  // The largest raw value of U16 is exactly its (rounded) DBC maximum: in range.
  const auto top = DbcDecoder(db).decode(frame_of(256, false, {0xFF, 0xFF, 0, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(top);
  EXPECT_FALSE(find(*top, "U16")->out_of_range);
}

TEST(DbcDecoder, DecodesMotorolaSawtoothLayout) {
  const DbcDatabase db = parse(kDbc);
  const auto m = DbcDecoder(db).decode(frame_of(512, false, {0xAB, 0xCD, 0xFF, 0xE5, 0xA9, 0x40, 0, 0}));
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(find(*m, "M16")->value, 0xABCD);
  EXPECT_DOUBLE_EQ(find(*m, "M12s")->value, -2.0);
  EXPECT_DOUBLE_EQ(find(*m, "M4")->value, 5.0);
  EXPECT_EQ(find(*m, "Cross")->raw_bits, 0x2A5U);
  EXPECT_DOUBLE_EQ(find(*m, "Cross")->value, 0x2A5 * 2.0 + 1.0);
}

TEST(DbcDecoder, SelectsMultiplexedSignalsByMultiplexorValue) {
  const DbcDatabase db = parse(kDbc);
  const DbcDecoder decoder(db);
  const auto m0 = decoder.decode(frame_of(0x18FEF1E5, true, {0x00, 0x34, 0x12, 0, 0, 0, 0, 0x07}));
  ASSERT_TRUE(m0);
  EXPECT_DOUBLE_EQ(find(*m0, "A")->value, 0x1234);
  EXPECT_EQ(find(*m0, "B"), nullptr);
  EXPECT_DOUBLE_EQ(find(*m0, "C")->value, 7.0);
  const auto m1 = decoder.decode(frame_of(0x18FEF1E5, true, {0x01, 0xFE, 0xFF, 0, 0, 0, 0, 0x07}));
  ASSERT_TRUE(m1);
  EXPECT_EQ(find(*m1, "A"), nullptr);
  EXPECT_DOUBLE_EQ(find(*m1, "B")->value, -2.0);
  const auto m5 = decoder.decode(frame_of(0x18FEF1E5, true, {0x05, 0, 0, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(m5);
  EXPECT_EQ(m5->signals.size(), 2U);  // Mux and C
  EXPECT_EQ(m5->signals_not_selected, 2U);
  // The same id as a standard frame is a different message.
  EXPECT_EQ(decoder.decode(frame_of(0x18FEF1E5 & 0x7FF, false, {0})).status().code(), StatusCode::kNotFound);
}

TEST(DbcDecoder, ReinterpretsIeeeFloatSignals) {
  const DbcDatabase db = parse(kDbc);
  // 1.5f = 0x3FC00000, little endian.
  const auto m = DbcDecoder(db).decode(frame_of(768, false, {0x00, 0x00, 0xC0, 0x3F, 1, 0, 0, 0}));
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(find(*m, "F32")->value, 3.0);  // scale 2
  EXPECT_DOUBLE_EQ(find(*m, "Tail")->value, 1.0);
}

TEST(DbcDecoder, ShortFramesDecodeWhatFitsAndRejectEmptyOnes) {
  const DbcDatabase db = parse(kDbc);
  const DbcDecoder decoder(db);
  const auto part = decoder.decode(frame_of(256, false, {0x34, 0x12}));
  ASSERT_TRUE(part);
  EXPECT_EQ(part->signals.size(), 1U);
  EXPECT_EQ(part->signals_outside_payload, 3U);
  EXPECT_EQ(decoder.decode(frame_of(256, false, {})).status().code(), StatusCode::kTruncated);
  CanFrame remote = frame_of(256, false, {});
  remote.remote = true;
  EXPECT_EQ(decoder.decode(remote).status().code(), StatusCode::kInvalidArgument);
  CanFrame error = frame_of(256, false, {1, 2, 3, 4, 5, 6, 7, 8});
  error.error = true;
  EXPECT_EQ(decoder.decode(error).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(decoder.decode(frame_of(0x7FF, false, {1})).status().code(), StatusCode::kNotFound);
}

TEST(DbcDecoder, SixtyFourBitSignedSignalsKeepTheirSign) {
  const DbcDatabase db =
      parse("BO_ 1 W: 8 X\n SG_ I64 : 0|64@1- (1,0) [0|0] \"\" X\n SG_ M64 : 7|64@0+ (1,0) [0|0] \"\" X\n");
  const auto m = DbcDecoder(db).decode(frame_of(1, false, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(find(*m, "I64")->value, -1.0);
  EXPECT_EQ(find(*m, "M64")->raw_bits, ~std::uint64_t{0});
}

void expect_error(const std::string& text, const std::string& expected_prefix, const std::string& fragment) {
  try {
    (void)parse(text, "bad.dbc");
    FAIL() << "no error for: " << text;
  } catch (const DbcError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(expected_prefix, 0), 0U) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(DbcParser, ErrorsNameFileAndLine) {
  expect_error("BO_ 1 X: 8 A\n SG_ S : 0|8@2+ (1,0) [0|0] \"\" A\n", "bad.dbc:2: ", "byte order");
  expect_error("\n\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\n", "bad.dbc:3: ", "outside a message");
  expect_error("BO_ 1 X: 8 A\nBO_ 1 Y: 8 A\n", "bad.dbc:2: ", "duplicate message id");
  expect_error("BO_ 1 X: 8 A\n SG_ S : 0|0@1+ (1,0) [0|0] \"\" A\n", "bad.dbc:2: ", "length 0");
  expect_error("BO_ 1 X: 8 A\n SG_ S : 60|8@1+ (1,0) [0|0] \"\" A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\n",
               "bad.dbc:3: ", "duplicate signal");
  expect_error("BO_ 1 X: 8 A\n SG_ S : 0|8@1+ (x,0) [0|0] \"\" A\n", "bad.dbc:2: ", "scale");
  expect_error("BO_ 1 X: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"unit A\n", "bad.dbc:2: ", "unterminated string");
  expect_error("BO_ 1 X: 65 A\n", "bad.dbc:1: ", "above 64 bytes");
  expect_error("BO_ 1 X: 8 A\n SG_ S : 510|8@1+ (1,0) [0|0] \"\" A\n", "bad.dbc:2: ", "past 64 bytes");
  expect_error("BO_ 1073741824 X: 8 A\n", "bad.dbc:1: ", "above the 29-bit id");
  expect_error("VAL_ 1 S 0 \"a\" 1 ;\n", "bad.dbc:1: ", "value label");
  expect_error("BO_ 1 X: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\nSIG_VALTYPE_ 1 S : 1;\n",
               "bad.dbc:3: ", "float needs 32 bits");
  expect_error("VERSION \"\"\nroot:x:0:0:root:/root:/bin/bash\n", "bad.dbc:2: ", "not a DBC statement: 'root'");
}

TEST(DbcDecoder, ValuesThatOverflowAreDroppedAndCountedNeverInf) {
  const DbcDatabase db = parse("BO_ 1 X: 8 A\n SG_ Huge : 0|16@1+ (1e308,0) [0|0] \"\" A\n"
                               " SG_ Fine : 16|8@1+ (1,0) [0|0] \"\" A\n");
  const auto m = DbcDecoder(db).decode(frame_of(1, false, {0xFF, 0x7F, 9, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(m) << m.status().to_string();
  EXPECT_EQ(m->signals_not_finite, 1U);
  ASSERT_EQ(m->signals.size(), 1U);
  EXPECT_DOUBLE_EQ(find(*m, "Fine")->value, 9.0);
}

TEST(DbcParser, LeadingByteOrderMarkIsPassedOver) {
  const DbcDatabase db = parse("\xEF\xBB\xBFVERSION \"\"\nBO_ 1 X: 8 A\n");
  EXPECT_EQ(db.messages.size(), 1U);
}

TEST(DbcParser, SkipsUnknownStatementsAndEmptyInput) {
  const DbcDatabase empty = parse("");
  EXPECT_TRUE(empty.messages.empty());
  const DbcDatabase db = parse("EV_ x: 0 [0|0] \"\" 0 0 DUMMY_NODE_VECTOR0 Vector__XXX;\nBO_TX_BU_ 1 : A,B;\n");
  EXPECT_EQ(db.skipped_statements, 2U);
}

}  // namespace
}  // namespace cooptraj::can
