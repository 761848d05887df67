// The one CSV reader and field writer (common/core csv.hpp): RFC 4180 quoting,
// records over several lines, trimming, and a write -> read round trip.

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/common/csv.hpp"

namespace cooptraj {
namespace {

using Fields = std::vector<std::string>;

TEST(Csv, SplitsPlainFieldsAndTrimsThem) {
  EXPECT_EQ(split_csv("a,b,c"), (Fields{"a", "b", "c"}));
  EXPECT_EQ(split_csv(" 1.5 , -2 ,x\r"), (Fields{"1.5", "-2", "x"}));
  EXPECT_EQ(split_csv("a,,"), (Fields{"a", "", ""}));
  EXPECT_EQ(split_csv(""), (Fields{""}));
  EXPECT_EQ(split_csv("1;2", ';'), (Fields{"1", "2"}));
}

TEST(Csv, QuotedFieldsKeepDelimitersQuotesAndSpaces) {
  EXPECT_EQ(split_csv(R"(1,"a, b",3)"), (Fields{"1", "a, b", "3"}));
  EXPECT_EQ(split_csv(R"("say ""hi""",x)"), (Fields{R"(say "hi")", "x"}));
  EXPECT_EQ(split_csv(R"(" padded ",y)"), (Fields{" padded ", "y"}));
  EXPECT_EQ(split_csv(R"("",z)"), (Fields{"", "z"}));
  EXPECT_EQ(split_csv("\"two\nlines\",w"), (Fields{"two\nlines", "w"}));
  EXPECT_EQ(split_csv(R"("unterminated, still one)"), (Fields{"unterminated, still one"}));
}

TEST(Csv, ReadsARecordWhoseQuotedFieldSpansLines) {
  std::istringstream in("h1,h2\r\n1,\"first\nsecond\"\n2,plain\n");
  std::string record;
  std::size_t lines = 0;
  ASSERT_TRUE(read_csv_record(in, record, &lines));
  EXPECT_EQ(split_csv(record), (Fields{"h1", "h2"}));
  ASSERT_TRUE(read_csv_record(in, record, &lines));
  EXPECT_EQ(split_csv(record), (Fields{"1", "first\nsecond"}));
  EXPECT_EQ(lines, 3u);
  ASSERT_TRUE(read_csv_record(in, record, &lines));
  EXPECT_EQ(split_csv(record), (Fields{"2", "plain"}));
  EXPECT_FALSE(read_csv_record(in, record, &lines));
  EXPECT_EQ(lines, 4u);
}

TEST(Csv, AStrayQuoteInAPlainFieldDoesNotSwallowTheNextLines) {
  std::istringstream in("id,note\n1,12\" pipe\n2,ok\n3;\"a;b\"\n");
  std::string record;
  std::size_t lines = 0;
  ASSERT_TRUE(read_csv_record(in, record, &lines));
  ASSERT_TRUE(read_csv_record(in, record, &lines));
  EXPECT_EQ(split_csv(record), (Fields{"1", "12\" pipe"}));
  ASSERT_TRUE(read_csv_record(in, record, &lines));
  EXPECT_EQ(split_csv(record), (Fields{"2", "ok"}));
  ASSERT_TRUE(read_csv_record(in, record, &lines, ';'));
  EXPECT_EQ(split_csv(record, ';'), (Fields{"3", "a;b"}));
  EXPECT_EQ(lines, 4u);
}

TEST(Csv, WrittenFieldsReadBackUnchanged) {
  std::mt19937 rng(3);
  const std::string alphabet = "ab ,\"\n;x1";
  std::uniform_int_distribution<std::size_t> pick(0, alphabet.size() - 1), length(0, 8);
  for (int trial = 0; trial < 2000; ++trial) {
    Fields fields(1 + trial % 4);
    for (std::string& f : fields) {
      f.clear();
      for (std::size_t k = length(rng); k > 0; --k) f += alphabet[pick(rng)];
    }
    std::string record;
    for (std::size_t i = 0; i < fields.size(); ++i) record += (i ? "," : "") + csv_field(fields[i]);
    std::istringstream in(record + "\nnext\n");
    std::string read;
    ASSERT_TRUE(read_csv_record(in, read));
    EXPECT_EQ(split_csv(read), fields) << record;
    ASSERT_TRUE(read_csv_record(in, read));
    EXPECT_EQ(read, "next");
  }
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
}

TEST(Csv, TimeCellsAreExactToTheNanosecond) {
  TimestampNs t = 0;
  ASSERT_TRUE(parse_csv_time("1700000000.123456789", t));
  EXPECT_EQ(t, 1700000000123456789LL);
  ASSERT_TRUE(parse_csv_time("12.5", t));
  EXPECT_EQ(t, 12500000000LL);
  ASSERT_TRUE(parse_csv_time("-0.000000001", t));
  EXPECT_EQ(t, -1);
  EXPECT_FALSE(parse_csv_time("1.0000000001", t));
  EXPECT_FALSE(parse_csv_time("1e9", t));
  EXPECT_FALSE(parse_csv_time("", t));
  EXPECT_FALSE(parse_csv_time(".", t));
  ASSERT_TRUE(parse_csv_time(" +7 ", t));
  EXPECT_EQ(t, 7 * kNsPerSecond);
  EXPECT_FALSE(parse_csv_time("99999999999999999999", t));
  EXPECT_EQ(csv_time(1700000000123456789LL), "1700000000.123456789");
  EXPECT_EQ(csv_time(-1), "-0.000000001");
}

TEST(Csv, TimeCellJustBeyondInt64NanosecondsIsRefused) {
  // Found by fuzz_output_table: the whole seconds passed their check and seconds * 1e9 + the
  // fraction overflowed int64 (undefined behaviour; a wrapped, negative time in practice).
  TimestampNs t = 0;
  ASSERT_TRUE(parse_csv_time("9223372036.854775807", t));
  EXPECT_EQ(t, std::numeric_limits<TimestampNs>::max());
  t = 0;
  EXPECT_FALSE(parse_csv_time("9223372036.854775808", t));
  EXPECT_FALSE(parse_csv_time("9223372036.999999999", t));
  EXPECT_FALSE(parse_csv_time("-9223372036.9", t));
  EXPECT_EQ(t, 0);
}

TEST(Csv, NumbersAreWholeFiniteFields) {
  double v = 0;
  EXPECT_TRUE(parse_csv_number("1.25", v));
  EXPECT_EQ(v, 1.25);
  EXPECT_TRUE(parse_csv_number("+3e2", v));
  EXPECT_EQ(v, 300.0);
  EXPECT_TRUE(parse_csv_number("-0.5", v));
  for (const char* bad : {"", "+", "1.5x", "nan", "inf", "1e999", " 1"}) EXPECT_FALSE(parse_csv_number(bad, v)) << bad;
}

}  // namespace
}  // namespace cooptraj
