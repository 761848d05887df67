// Unit tests of the scripted-drive CSV parser (edge_agent/lib/scripted_drive).
// Every input is an in-memory string; no file is touched.

#include "cooptraj/edge/scripted_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using cooptraj::DetectedBox;
using cooptraj::ObjectClass;
using cooptraj::edge::parse_scripted_drive;
using cooptraj::edge::ParseReport;
using cooptraj::edge::ScriptedFrame;

/// What one parse returned.
struct Parsed {
  std::vector<ScriptedFrame> frames;
  ParseReport report;
};

Parsed parse(const std::string& text, const std::string& name = "drive.csv") {
  std::istringstream in(text);
  Parsed out;
  out.frames = parse_scripted_drive(in, name, out.report);
  return out;
}

/// A well-formed ego record at `t`.
std::string ego(const std::string& t) { return "ego," + t + ",34.0689,-118.4452,10.5,0.01,-0.02,1.5,5.0,0.1\n"; }

/// A well-formed box record at `t`.
std::string box(const std::string& t) { return "box," + t + ",10.0,-2.0,0.5,4.5,1.8,1.5,0.3,0.9,car,120\n"; }

/// True when `problem` starts with "name:line: ".
::testing::AssertionResult names_line(const std::string& problem, const std::string& name, std::size_t line) {
  const std::string prefix = name + ":" + std::to_string(line) + ": ";
  if (problem.rfind(prefix, 0) == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << problem << "' does not start with '" << prefix << "'";
}

/// One bad record between two good frames: the bad record (line 3) is skipped,
/// counted and reported; both good frames survive with their one box each.
void expect_single_bad_record(const std::string& bad_line, const std::string& reason_part) {
  SCOPED_TRACE("bad record: " + bad_line);
  const Parsed p = parse(ego("0.0") + box("0.0") + bad_line + "\n" + ego("0.1") + box("0.1"));
  EXPECT_EQ(p.report.records, 5u);
  EXPECT_EQ(p.report.skipped, 1u);
  ASSERT_EQ(p.report.problems.size(), 1u);
  EXPECT_TRUE(names_line(p.report.problems[0], "drive.csv", 3));
  EXPECT_NE(p.report.problems[0].find(reason_part), std::string::npos)
      << "'" << p.report.problems[0] << "' lacks '" << reason_part << "'";
  ASSERT_EQ(p.frames.size(), 2u);
  EXPECT_EQ(p.frames[0].boxes.size(), 1u);
  EXPECT_EQ(p.frames[1].boxes.size(), 1u);
}

// ------------------------------------------------------------- good input --

TEST(ScriptedDrive, ParsesFramesWithTheirEgoAndBoxes) {
  const std::string text =
      "ego,0.0,34.0689,-118.4452,10.5,0.01,-0.02,1.5707963,5.0,0.1\n"
      "box,0.0,10.0,-2.0,0.5,4.5,1.8,1.5,0.3,0.9,car,120\n"
      "box,0.0,20,3,0.8,12,2.5,3.5,-0.1,0.5,truck,40\n"
      "ego,0.1,34.0690,-118.4451,10.6,0,0,1.6,5.5,-0.2\n"
      "box,0.1,-5.5,1.25,0.0,0.6,0.6,1.7,3.0,1,pedestrian,7\n"
      "box,0.1,3,4,0,1.8,0.6,1.6,0,0,cyclist,0\n"
      "box,0.1,1,1,1,1,1,1,0,0.25,unknown,3\n"
      "ego,0.25,-33.9,151.2,-4,0,0,-3.1,0,0\n";
  const Parsed p = parse(text);

  EXPECT_EQ(p.report.records, 8u);
  EXPECT_EQ(p.report.skipped, 0u);
  EXPECT_TRUE(p.report.problems.empty());
  ASSERT_EQ(p.frames.size(), 3u);

  const ScriptedFrame& f0 = p.frames[0];
  EXPECT_EQ(f0.t_ns, 0);
  EXPECT_DOUBLE_EQ(f0.ego.latitude_deg, 34.0689);
  EXPECT_DOUBLE_EQ(f0.ego.longitude_deg, -118.4452);
  EXPECT_DOUBLE_EQ(f0.ego.altitude_m, 10.5);
  EXPECT_DOUBLE_EQ(f0.ego.roll, 0.01);
  EXPECT_DOUBLE_EQ(f0.ego.pitch, -0.02);
  EXPECT_DOUBLE_EQ(f0.ego.yaw, 1.5707963);
  EXPECT_DOUBLE_EQ(f0.ego.speed_mps, 5.0);
  EXPECT_DOUBLE_EQ(f0.ego.yaw_rate, 0.1);
  ASSERT_EQ(f0.boxes.size(), 2u);
  const DetectedBox& car = f0.boxes[0];
  EXPECT_DOUBLE_EQ(car.center_x, 10.0);
  EXPECT_DOUBLE_EQ(car.center_y, -2.0);
  EXPECT_DOUBLE_EQ(car.center_z, 0.5);
  EXPECT_DOUBLE_EQ(car.length, 4.5);
  EXPECT_DOUBLE_EQ(car.width, 1.8);
  EXPECT_DOUBLE_EQ(car.height, 1.5);
  EXPECT_DOUBLE_EQ(car.yaw, 0.3);
  EXPECT_FLOAT_EQ(car.score, 0.9F);
  EXPECT_EQ(car.class_label, ObjectClass::kCar);
  EXPECT_EQ(car.point_count, 120u);
  for (const double c : car.position_covariance) EXPECT_EQ(c, 0.0);
  EXPECT_EQ(f0.boxes[1].class_label, ObjectClass::kTruck);
  EXPECT_EQ(f0.boxes[1].point_count, 40u);

  const ScriptedFrame& f1 = p.frames[1];
  EXPECT_EQ(f1.t_ns, 100'000'000);
  ASSERT_EQ(f1.boxes.size(), 3u);
  EXPECT_EQ(f1.boxes[0].class_label, ObjectClass::kPedestrian);
  EXPECT_FLOAT_EQ(f1.boxes[0].score, 1.0F);
  EXPECT_DOUBLE_EQ(f1.boxes[0].center_x, -5.5);
  EXPECT_EQ(f1.boxes[1].class_label, ObjectClass::kCyclist);
  EXPECT_FLOAT_EQ(f1.boxes[1].score, 0.0F);
  EXPECT_EQ(f1.boxes[1].point_count, 0u);
  EXPECT_EQ(f1.boxes[2].class_label, ObjectClass::kUnknown);

  const ScriptedFrame& f2 = p.frames[2];
  EXPECT_EQ(f2.t_ns, 250'000'000);
  EXPECT_DOUBLE_EQ(f2.ego.latitude_deg, -33.9);
  EXPECT_DOUBLE_EQ(f2.ego.altitude_m, -4.0);
  EXPECT_TRUE(f2.boxes.empty());
}

TEST(ScriptedDrive, ConvertsTimesToExactNanoseconds) {
  const Parsed p = parse(ego("0.1") + ego("0.3") + ego("1.000000001") + ego("1234.567891234") + ego("86400"));
  ASSERT_EQ(p.frames.size(), 5u);
  EXPECT_EQ(p.frames[0].t_ns, 100'000'000);
  EXPECT_EQ(p.frames[1].t_ns, 300'000'000);  // 0.3 * 1e9 is 299999999.99999994 in double
  EXPECT_EQ(p.frames[2].t_ns, 1'000'000'001);
  EXPECT_EQ(p.frames[3].t_ns, 1'234'567'891'234);
  EXPECT_EQ(p.frames[4].t_ns, 86'400'000'000'000);
}

TEST(ScriptedDrive, AcceptsAFirstFrameAtANegativeTime) {
  const Parsed p = parse(ego("-0.5") + box("-0.5") + ego("0"));
  EXPECT_EQ(p.report.skipped, 0u);
  ASSERT_EQ(p.frames.size(), 2u);
  EXPECT_EQ(p.frames[0].t_ns, -500'000'000);
  EXPECT_EQ(p.frames[0].boxes.size(), 1u);
}

TEST(ScriptedDrive, IgnoresCommentsBlankLinesAndSpacesAroundFields) {
  const std::string text =
      "# scripted drive of cav1\n"
      "\n"
      "   \t \n"
      "ego,0.0,34.0689,-118.4452,10.5,0,0,0,0,0  # frame 0\n"
      "   # an indented comment\n"
      "box , 0.0 , 1 , 2 , 3 , 4 , 2 , 1.5 , 0 , 0.5 , car , 9\n"
      "\tbox,0.0,1,2,3,4,2,1.5,0,0.5,truck,9\t\n"
      "#box,0.0,1,2,3,4,2,1.5,0,0.5,car,9\n"
      "#\n";
  const Parsed p = parse(text);
  EXPECT_EQ(p.report.records, 3u);
  EXPECT_EQ(p.report.skipped, 0u);
  EXPECT_TRUE(p.report.problems.empty());
  ASSERT_EQ(p.frames.size(), 1u);
  ASSERT_EQ(p.frames[0].boxes.size(), 2u);
  EXPECT_DOUBLE_EQ(p.frames[0].boxes[0].center_y, 2.0);
  EXPECT_EQ(p.frames[0].boxes[0].class_label, ObjectClass::kCar);
  EXPECT_EQ(p.frames[0].boxes[0].point_count, 9u);
  EXPECT_EQ(p.frames[0].boxes[1].class_label, ObjectClass::kTruck);
}

TEST(ScriptedDrive, EmptyOrCommentOnlyInputGivesNoFrames) {
  for (const std::string text : {"", "\n\n", "# nothing here\n# at all", "   "}) {
    const Parsed p = parse(text);
    EXPECT_TRUE(p.frames.empty());
    EXPECT_EQ(p.report.records, 0u);
    EXPECT_EQ(p.report.skipped, 0u);
  }
}

TEST(ScriptedDrive, ParsesCrlfLineEndingsLikeLf) {
  const std::string lf = "# comment\n" + ego("0.0") + box("0.0") + "\n" + ego("0.1") + box("0.1") + box("0.1");
  std::string crlf;
  for (const char c : lf) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const Parsed a = parse(lf);
  const Parsed b = parse(crlf);
  EXPECT_EQ(b.report.records, a.report.records);
  EXPECT_EQ(b.report.skipped, 0u);
  EXPECT_TRUE(b.report.problems.empty());
  ASSERT_EQ(b.frames.size(), 2u);
  ASSERT_EQ(a.frames.size(), 2u);
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(b.frames[i].t_ns, a.frames[i].t_ns);
    EXPECT_EQ(b.frames[i].boxes, a.frames[i].boxes);  // last field "120\r" still a point count
  }
}

TEST(ScriptedDrive, ProblemLineNumbersCountCommentsAndBlankLines) {
  const Parsed p = parse("# header\n\n" + ego("0.0") + "\n# note\nbox,0.0,1,2,3\n");
  ASSERT_EQ(p.report.problems.size(), 1u);
  EXPECT_TRUE(names_line(p.report.problems[0], "drive.csv", 6));
}

TEST(ScriptedDrive, ProblemsNameTheGivenSource) {
  const Parsed p = parse("bogus\n", "drives/cav2.csv");
  ASSERT_EQ(p.report.problems.size(), 1u);
  EXPECT_EQ(p.report.problems[0], "drives/cav2.csv:1: unknown record type 'bogus'");
}

// -------------------------------------------------------------- bad records --

TEST(ScriptedDrive, SkipsRecordsWithTheWrongFieldCount) {
  expect_single_bad_record("ego,0.05,34.0689,-118.4452,10.5,0,0,0,0", "ego record has 9 fields, expected 10");
  expect_single_bad_record("ego,0.05,34.0689,-118.4452,10.5,0,0,0,0,0,7", "ego record has 11 fields, expected 10");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,car", "box record has 11 fields, expected 12");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,car,9,9", "box record has 13 fields, expected 12");
  expect_single_bad_record("ego", "ego record has 1 fields, expected 10");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,car,", "point count ''");  // 12 fields, last empty
}

TEST(ScriptedDrive, SkipsUnknownRecordTypes) {
  expect_single_bad_record("pose,0.0,1,2,3", "unknown record type 'pose'");
  expect_single_bad_record("EGO,0.05,34.0689,-118.4452,10.5,0,0,0,0,0", "unknown record type 'EGO'");
  expect_single_bad_record(",,,", "unknown record type ''");
}

TEST(ScriptedDrive, SkipsNonNumericFields) {
  expect_single_bad_record("ego,0.05,north,-118.4452,10.5,0,0,0,0,0", "field 3 'north' is not a finite number");
  expect_single_bad_record("ego,0.05,34.0689,-118.4452,10.5m,0,0,0,0,0", "field 5 '10.5m' is not a finite number");
  expect_single_bad_record("ego,,34.0689,-118.4452,10.5,0,0,0,0,0", "field 2 '' is not a finite number");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,high,car,9", "field 10 'high' is not a finite number");
  expect_single_bad_record("box,0.0,1,2 3,3,4,2,1.5,0,0.5,car,9", "field 4 '2 3' is not a finite number");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,car,many", "point count 'many'");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,car,-5", "point count '-5'");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,car,2.5", "point count '2.5'");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,car,99999999999", "point count '99999999999'");
}

TEST(ScriptedDrive, SkipsNanAndInfiniteValues) {
  expect_single_bad_record("ego,0.05,nan,-118.4452,10.5,0,0,0,0,0", "field 3 'nan'");
  expect_single_bad_record("ego,inf,34.0689,-118.4452,10.5,0,0,0,0,0", "field 2 'inf'");
  expect_single_bad_record("ego,0.05,34.0689,-118.4452,10.5,0,0,-infinity,0,0", "field 8 '-infinity'");
  expect_single_bad_record("ego,0.05,34.0689,-118.4452,1e999,0,0,0,0,0", "field 5 '1e999'");
  expect_single_bad_record("box,0.0,NaN,2,3,4,2,1.5,0,0.5,car,9", "field 3 'NaN'");
  expect_single_bad_record("box,0.0,1,2,3,INF,2,1.5,0,0.5,car,9", "field 6 'INF'");
}

TEST(ScriptedDrive, SkipsBoxesOfAnUnknownClass) {
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,bus,9", "unknown class 'bus'");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,0.5,,9", "unknown class ''");
}

TEST(ScriptedDrive, SkipsBoxesWithoutAPositiveSize) {
  expect_single_bad_record("box,0.0,1,2,3,-4,2,1.5,0,0.5,car,9", "box size must be positive");
  expect_single_bad_record("box,0.0,1,2,3,4,0,1.5,0,0.5,car,9", "box size must be positive");
  expect_single_bad_record("box,0.0,1,2,3,4,2,-0.001,0,0.5,car,9", "box size must be positive");
}

TEST(ScriptedDrive, SkipsBoxesWithAScoreOutsideZeroToOne) {
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,1.5,car,9", "score must be in [0, 1]");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,-0.1,car,9", "score must be in [0, 1]");
  expect_single_bad_record("box,0.0,1,2,3,4,2,1.5,0,1.0000001,car,9", "score must be in [0, 1]");
}

TEST(ScriptedDrive, SkipsEgoRecordsWithLatitudeOrLongitudeOutOfRange) {
  expect_single_bad_record("ego,0.05,90.5,-118.4452,10.5,0,0,0,0,0", "latitude/longitude out of range");
  expect_single_bad_record("ego,0.05,34.0689,-180.01,10.5,0,0,0,0,0", "latitude/longitude out of range");
}

TEST(ScriptedDrive, SkipsABoxBeforeAnyEgoRecord) {
  const Parsed p = parse(box("0.0") + ego("0.0") + box("0.0"));
  EXPECT_EQ(p.report.skipped, 1u);
  ASSERT_EQ(p.report.problems.size(), 1u);
  EXPECT_TRUE(names_line(p.report.problems[0], "drive.csv", 1));
  EXPECT_NE(p.report.problems[0].find("has no ego record for its frame"), std::string::npos);
  ASSERT_EQ(p.frames.size(), 1u);
  EXPECT_EQ(p.frames[0].boxes.size(), 1u);
}

TEST(ScriptedDrive, SkipsABoxWhoseTimeDiffersFromTheOpenFrame) {
  const Parsed p = parse(ego("0.1") + box("0.1") + box("0.2") + box("0.0") + box("0.1000001"));
  EXPECT_EQ(p.report.skipped, 3u);
  ASSERT_EQ(p.report.problems.size(), 3u);
  EXPECT_TRUE(names_line(p.report.problems[0], "drive.csv", 3));
  EXPECT_TRUE(names_line(p.report.problems[1], "drive.csv", 4));
  EXPECT_TRUE(names_line(p.report.problems[2], "drive.csv", 5));
  EXPECT_NE(p.report.problems[0].find("box at 0.2 s has no ego record"), std::string::npos);
  ASSERT_EQ(p.frames.size(), 1u);
  EXPECT_EQ(p.frames[0].boxes.size(), 1u);
}

TEST(ScriptedDrive, SkipsAnEgoRecordWhoseTimeRepeatsOrGoesBackwards) {
  const Parsed p = parse(ego("1.0") + ego("1.0") + ego("0.5") + ego("2.0"));
  EXPECT_EQ(p.report.skipped, 2u);
  ASSERT_EQ(p.report.problems.size(), 2u);
  EXPECT_EQ(p.report.problems[0], "drive.csv:2: time 1.0 s does not increase");
  EXPECT_EQ(p.report.problems[1], "drive.csv:3: time 0.5 s does not increase");
  ASSERT_EQ(p.frames.size(), 2u);
  EXPECT_EQ(p.frames[0].t_ns, 1'000'000'000);
  EXPECT_EQ(p.frames[1].t_ns, 2'000'000'000);
}

TEST(ScriptedDrive, DoesNotAttachBoxesOfARepeatedEgoToThePreviousFrame) {
  // The second ego repeats t = 1.0 and is rejected; its boxes (same t_s as
  // the earlier frame) must not be merged into that earlier frame.
  const Parsed p = parse(ego("1.0") + box("1.0") + ego("1.0") + box("1.0") + box("1.0") + ego("2.0") + box("2.0"));
  EXPECT_EQ(p.report.skipped, 3u);
  ASSERT_EQ(p.frames.size(), 2u);
  EXPECT_EQ(p.frames[0].boxes.size(), 1u);
  EXPECT_EQ(p.frames[1].boxes.size(), 1u);
}

TEST(ScriptedDrive, DoesNotAttachBoxesOfABackwardsEgoToThePreviousFrame) {
  const Parsed p = parse(ego("1.0") + box("1.0") + ego("0.5") + box("0.5") + box("1.0"));
  EXPECT_EQ(p.report.skipped, 3u);
  ASSERT_EQ(p.frames.size(), 1u);
  EXPECT_EQ(p.frames[0].boxes.size(), 1u);
}

TEST(ScriptedDrive, DoesNotAttachBoxesOfAnOutOfRangeEgoToThePreviousFrame) {
  const Parsed p = parse(ego("1.0") + "ego,1.5,95,0,0,0,0,0,0,0\n" + box("1.0") + box("1.5"));
  EXPECT_EQ(p.report.skipped, 3u);
  ASSERT_EQ(p.frames.size(), 1u);
  EXPECT_TRUE(p.frames[0].boxes.empty());
}

TEST(ScriptedDrive, DoesNotAttachBoxesOfAMalformedEgoToThePreviousFrame) {
  // ego 1.0 ok; a malformed ego record (NaN latitude; or 9 fields) at the same t;
  // then its box: the box is skipped, not attached to frame 1.0.
  for (const std::string bad : {"ego,1.0,nan,-118.4452,10.5,0,0,0,0,0\n", "ego,1.0,34.0689,-118.4452,10.5,0,0,0,0\n"}) {
    SCOPED_TRACE(bad);
    const Parsed p = parse(ego("1.0") + bad + box("1.0"));
    EXPECT_EQ(p.report.skipped, 2u);
    ASSERT_EQ(p.frames.size(), 1u);
    EXPECT_TRUE(p.frames[0].boxes.empty());
  }
}

TEST(ScriptedDrive, SkipsAnEgoTimeBeyondTheNanosecondRange) {
  const Parsed p = parse("ego,1e20,34.0689,-118.4452,10.5,0,0,0,0,0\n" + ego("0.0"));
  EXPECT_EQ(p.report.skipped, 1u);
  ASSERT_EQ(p.frames.size(), 1u);
  EXPECT_EQ(p.frames[0].t_ns, 0);
}

TEST(ScriptedDrive, KeepsGoodRecordsAroundManyBadOnes) {
  std::string text = ego("0.0");
  for (int i = 0; i < 10; ++i) text += "box,0.0,1,2,3,4,2,1.5,0,7,car,9\n";  // bad score
  text += box("0.0") + ego("0.1") + box("0.1");
  const Parsed p = parse(text);
  EXPECT_EQ(p.report.records, 14u);
  EXPECT_EQ(p.report.skipped, 10u);
  ASSERT_EQ(p.frames.size(), 2u);
  EXPECT_EQ(p.frames[0].boxes.size(), 1u);
  EXPECT_EQ(p.frames[1].boxes.size(), 1u);
}

TEST(ScriptedDrive, CapsTheProblemListButCountsEverySkip) {
  std::string text = ego("0.0");
  constexpr std::size_t kBad = ParseReport::kMaxProblems + 30;
  for (std::size_t i = 0; i < kBad; ++i) text += "nonsense\n";
  const Parsed p = parse(text);
  EXPECT_EQ(p.report.records, kBad + 1);
  EXPECT_EQ(p.report.skipped, kBad);
  ASSERT_EQ(p.report.problems.size(), ParseReport::kMaxProblems);
  EXPECT_TRUE(names_line(p.report.problems.front(), "drive.csv", 2));
  EXPECT_TRUE(names_line(p.report.problems.back(), "drive.csv", ParseReport::kMaxProblems + 1));
  EXPECT_EQ(p.frames.size(), 1u);
}

// ----------------------------------------------------------------- garbage --

/// Invariants every parse must keep, whatever the input.
void expect_sane(const Parsed& p, const std::string& name) {
  EXPECT_LE(p.report.skipped, p.report.records);
  EXPECT_LE(p.report.problems.size(), ParseReport::kMaxProblems);
  EXPECT_LE(p.report.problems.size(), p.report.skipped);
  for (const std::string& problem : p.report.problems) EXPECT_EQ(problem.rfind(name + ":", 0), 0u) << problem;
  std::size_t kept = p.frames.size();
  for (std::size_t i = 0; i < p.frames.size(); ++i) {
    const ScriptedFrame& f = p.frames[i];
    if (i > 0) {
      EXPECT_GT(f.t_ns, p.frames[i - 1].t_ns);
    }
    EXPECT_LE(std::abs(f.ego.latitude_deg), 90.0);
    EXPECT_LE(std::abs(f.ego.longitude_deg), 180.0);
    EXPECT_TRUE(std::isfinite(f.ego.altitude_m) && std::isfinite(f.ego.roll) && std::isfinite(f.ego.pitch) &&
                std::isfinite(f.ego.yaw) && std::isfinite(f.ego.speed_mps) && std::isfinite(f.ego.yaw_rate));
    for (const DetectedBox& b : f.boxes) {
      EXPECT_TRUE(std::isfinite(b.center_x) && std::isfinite(b.center_y) && std::isfinite(b.center_z) &&
                  std::isfinite(b.yaw));
      EXPECT_TRUE(b.length > 0 && b.width > 0 && b.height > 0 && std::isfinite(b.length) &&
                  std::isfinite(b.width) && std::isfinite(b.height));
      EXPECT_GE(b.score, 0.0F);
      EXPECT_LE(b.score, 1.0F);
    }
    kept += f.boxes.size();
  }
  EXPECT_EQ(kept + p.report.skipped, p.report.records);
}

TEST(ScriptedDrive, RandomBytesNeverCrashTheParser) {
  std::mt19937 rng(20240501);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> length(0, 2000);
  for (int round = 0; round < 300; ++round) {
    std::string text(length(rng), '\0');
    for (char& c : text) c = static_cast<char>(byte(rng));
    const Parsed p = parse(text, "random.bin");
    SCOPED_TRACE("round " + std::to_string(round));
    expect_sane(p, "random.bin");
  }
}

TEST(ScriptedDrive, CsvLikeGarbageNeverCrashesTheParser) {
  // Tokens that reach deeper into the parser than random bytes do.
  const std::vector<std::string> tokens = {"ego", "box", ",", ",", ",", "\n", "\r\n", "#", " ",  "0",
                                           "0.1", "1",   "-1", "1e308", "1e400", "nan", "inf", "car",
                                           "truck", "unknown", "0.5", "34.0", "-118.4", std::string(1, '\0'), "\xff", "+1",
                                           "0x10", "1.", ".5", "-0", "99999999999999999999"};
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, tokens.size() - 1);
  std::uniform_int_distribution<int> count(0, 400);
  for (int round = 0; round < 300; ++round) {
    std::string text;
    const int n = count(rng);
    for (int i = 0; i < n; ++i) text += tokens[pick(rng)];
    const Parsed p = parse(text, "tokens.csv");
    SCOPED_TRACE("round " + std::to_string(round));
    expect_sane(p, "tokens.csv");
  }
}

TEST(ScriptedDrive, MutatedGoodFilesNeverCrashTheParser) {
  std::string good;
  for (int i = 0; i < 20; ++i) {
    const std::string t = std::to_string(i) + ".5";
    good += ego(t) + box(t) + box(t);
  }
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> where(0, good.size() - 1);
  for (int round = 0; round < 300; ++round) {
    std::string text = good;
    for (int m = 0; m < 8; ++m) text[where(rng)] = static_cast<char>(byte(rng));
    const Parsed p = parse(text, "mutated.csv");
    SCOPED_TRACE("round " + std::to_string(round));
    expect_sane(p, "mutated.csv");
  }
}

TEST(ScriptedDrive, HandlesAVeryLongLine) {
  const std::string long_line = "box," + std::string(1 << 20, '9') + "\n";
  const Parsed p = parse(ego("0.0") + long_line + box("0.0"));
  EXPECT_EQ(p.report.skipped, 1u);
  ASSERT_EQ(p.frames.size(), 1u);
  EXPECT_EQ(p.frames[0].boxes.size(), 1u);
}

}  // namespace
