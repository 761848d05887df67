#include <gtest/gtest.h>

#include <sstream>

#include "cooptraj/output/output_table.hpp"

namespace cooptraj::output {
namespace {

OutputRow full_row() {
  OutputRow r;
  r.id = 17;
  r.time_ns = 1'700'000'000'123'456'789LL;
  r.distance_sv = 40.125;
  r.pos_x_sv_f = 1520.75;
  r.pos_y_sv_f = -0.375;
  r.pos_x_sv_m = 120.5;
  r.pos_y_sv_m = -45.25;
  r.heading_sv_m_deg = 17.5;
  r.dim_x_sv = 4.7;
  r.dim_y_sv = 1.85;
  r.dim_z_sv = 1.5;
  r.speed_sv = 25.125;
  r.acc_sv = -0.25;
  r.closest_distance_longitudinal = 39.5;
  r.closest_distance_lateral = 3.75;
  r.lanelet_id_sv = 1234567;
  r.lane_id_sv = 2;
  r.total_lanes = 3;
  r.pos_z_sv_m = 0.75;
  r.vel_x_sv_m = 24.0;
  r.vel_y_sv_m = 7.5;
  r.yaw_rate_sv_deg = 0.5;
  r.object_class = ObjectClass::kTruck;
  r.score = 0.875;
  r.status = TrackStatus::kCoasting;
  r.observed_by = {"cav1", "rsu1"};
  return r;
}

std::vector<OutputRow> read(const std::string& text, ReadReport& report) {
  std::istringstream in(text);
  auto rows = read_csv(in, "t.csv", report);
  EXPECT_TRUE(rows.is_ok()) << rows.status().to_string();
  return rows.is_ok() ? *rows : std::vector<OutputRow>{};
}

TEST(OutputTable, ColumnsStartWithThePapersTableInOrder) {
  const std::vector<std::string> paper = {"ID", "Time", "distance_sv", "pos_x_sv_f", "pos_y_sv_f", "pos_x_sv_m",
                                          "pos_y_sv_m", "heading_sv_m", "dim_x_sv", "dim_y_sv", "dim_z_sv",
                                          "speed_sv", "acc_sv", "closest_distance_longitudinal",
                                          "closest_distance_lateral", "lanelet_id_sv", "lane_id_sv", "total_lanes"};
  ASSERT_GE(column_names().size(), paper.size());
  for (std::size_t i = 0; i < paper.size(); ++i) EXPECT_EQ(column_names()[i], paper[i]);
}

TEST(OutputTable, CsvRoundTripKeepsEveryField) {
  const OutputRow row = full_row();
  ReadReport report;
  const auto rows = read(csv_header() + "\n" + csv_row(row) + "\n", report);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_EQ(rows[0], row);
  EXPECT_EQ(report.skipped, 0U);
}

TEST(OutputTable, UnknownValuesAreEmptyCellsAndReadBackAsUnknown) {
  OutputRow row = full_row();
  row.distance_sv.reset();
  row.pos_x_sv_f.reset();
  row.lanelet_id_sv.reset();
  row.observed_by.clear();
  const std::string line = csv_row(row);
  EXPECT_NE(line.find("17,1700000000.123456789,,"), std::string::npos) << line;
  ReadReport report;
  const auto rows = read(csv_header() + "\n" + line + "\n", report);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_EQ(rows[0], row);
}

TEST(OutputTable, ExtraColumnsAreKeptInOrder) {
  OutputRow row = full_row();
  row.extra = {{"outlier_replaced", "1"}, {"merged_from", "12|15"}};
  const std::vector<std::string> extra = {"outlier_replaced", "merged_from"};
  ReadReport report;
  const auto rows = read(csv_header(extra) + "\n" + csv_row(row, extra) + "\n", report);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_EQ(rows[0].extra, row.extra);
  EXPECT_EQ(report.extra_columns, extra);
}

TEST(OutputTable, MissingColumnIsAnErrorNamingIt) {
  std::string header = csv_header();
  header.erase(header.find(",speed_sv"), std::string(",speed_sv").size());
  std::istringstream in(header + "\n");
  ReadReport report;
  const auto rows = read_csv(in, "t.csv", report);
  ASSERT_FALSE(rows.is_ok());
  EXPECT_NE(rows.status().message().find("speed_sv"), std::string::npos);
}

TEST(OutputTable, ATableWithExactlyThePapersColumnsReadsWithDocumentedDefaults) {
  // The paper's 18 columns, in another order, one quoted cell, CoopTraj's extras absent.
  const std::string text =
      "Time,ID,pos_x_sv_m,pos_y_sv_m,heading_sv_m,dim_x_sv,dim_y_sv,dim_z_sv,speed_sv,acc_sv,distance_sv,"
      "pos_x_sv_f,pos_y_sv_f,closest_distance_longitudinal,closest_distance_lateral,lanelet_id_sv,lane_id_sv,"
      "total_lanes\n"
      "1700000000.5,3,100.0,-20.0,90.0,4.5,1.8,1.5,10.0,,\"12.5\",800.0,-1.75,12.0,3.5,1001,2,3\n";
  ReadReport report;
  const auto rows = read(text, report);
  ASSERT_EQ(rows.size(), 1U);
  const OutputRow& r = rows[0];
  EXPECT_EQ(r.id, 3);
  EXPECT_EQ(r.time_ns, 1'700'000'000'500'000'000LL);
  EXPECT_EQ(r.distance_sv, 12.5);
  EXPECT_FALSE(r.acc_sv.has_value());
  EXPECT_EQ(r.lanelet_id_sv, 1001);
  EXPECT_EQ(r.pos_z_sv_m, 0.0);
  EXPECT_NEAR(r.vel_x_sv_m, 0.0, 1e-12);  // speed along the heading: 10 m/s north
  EXPECT_NEAR(r.vel_y_sv_m, 10.0, 1e-12);
  EXPECT_EQ(r.yaw_rate_sv_deg, 0.0);
  EXPECT_EQ(r.object_class, ObjectClass::kUnknown);
  EXPECT_EQ(r.score, 1.0);
  EXPECT_EQ(r.status, TrackStatus::kConfirmed);
  EXPECT_TRUE(r.observed_by.empty());
  EXPECT_TRUE(r.extra.empty());
  const std::vector<std::string> defaulted = {"pos_z_sv_m", "vel_x_sv_m", "vel_y_sv_m", "yaw_rate_sv",
                                              "class",      "score",      "status",     "observed_by"};
  EXPECT_EQ(report.defaulted_columns, defaulted);
}

TEST(OutputTable, AMissingRequiredPaperColumnIsOneErrorListingTheRequiredOnes) {
  std::istringstream in("ID,Time,pos_x_sv_m,pos_y_sv_m,dim_x_sv,dim_y_sv,dim_z_sv,speed_sv\n1,2.0,3,4,5,6,7,8\n");
  ReadReport report;
  const auto rows = read_csv(in, "paper.csv", report);
  ASSERT_FALSE(rows.is_ok());
  EXPECT_NE(rows.status().message().find("paper.csv:1: missing column 'heading_sv_m'"), std::string::npos)
      << rows.status().message();
  EXPECT_NE(rows.status().message().find("required: ID, Time"), std::string::npos);
}

TEST(OutputTable, JsonLinesReadBackEveryFieldWithTheExactTime) {
  OutputRow second = full_row();
  second.id = 18;
  second.acc_sv.reset();
  second.observed_by.clear();
  std::istringstream in(json_row(full_row()) + "\n\n" + json_row(second) + "\nnot json\n");
  ReadReport report;
  const auto rows = read_table(in, "t.jsonl", report);
  ASSERT_TRUE(rows.is_ok()) << rows.status().to_string();
  ASSERT_EQ(rows->size(), 2U);
  EXPECT_EQ((*rows)[0], full_row());
  EXPECT_EQ((*rows)[1], second);
  EXPECT_EQ(report.skipped, 1U);
  ASSERT_EQ(report.problems.size(), 1U);
  EXPECT_NE(report.problems[0].find("t.jsonl:4"), std::string::npos) << report.problems[0];
  // A CSV through the same entry point.
  std::istringstream csv("\n" + csv_header() + "\n" + csv_row(second) + "\n");
  ReadReport csv_report;
  const auto csv_rows = read_table(csv, "t.csv", csv_report);
  ASSERT_TRUE(csv_rows.is_ok());
  ASSERT_EQ(csv_rows->size(), 1U);
  EXPECT_EQ((*csv_rows)[0], second);
}

TEST(OutputTable, ExtraTextWithCommasAndQuotesRoundTrips) {
  OutputRow row = full_row();
  row.extra["note"] = "cut in, \"hard\" brake";
  ReadReport report;
  const auto rows = read(csv_header({"note"}) + "\n" + csv_row(row, {"note"}) + "\n", report);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_EQ(rows[0].extra.at("note"), "cut in, \"hard\" brake");
}

TEST(OutputTable, MalformedRowsAreSkippedAndReported) {
  const std::string good = csv_row(full_row());
  std::string nan_row = good;
  nan_row.replace(nan_row.find("25.125"), 6, "nan");
  std::string bad_time = good;
  bad_time.replace(0, good.find(',', 3), "17,12x.5");
  ReadReport report;
  const auto rows = read(csv_header() + "\n" + good + "\n" + nan_row + "\n" + "1,2,3\n" + bad_time + "\n\n", report);
  EXPECT_EQ(rows.size(), 1U);
  EXPECT_EQ(report.skipped, 3U);
  ASSERT_EQ(report.problems.size(), 3U);
  EXPECT_NE(report.problems[0].find("t.csv:3:"), std::string::npos) << report.problems[0];
  EXPECT_NE(report.problems[0].find("speed_sv"), std::string::npos) << report.problems[0];
}

TEST(OutputTable, JsonRowUsesTheSameNamesAndNullForUnknown) {
  OutputRow row = full_row();
  row.acc_sv.reset();
  const std::string json = json_row(row);
  EXPECT_NE(json.find("\"heading_sv_m\":17.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"acc_sv\":null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"observed_by\":[\"cav1\",\"rsu1\"]"), std::string::npos) << json;
}

TEST(OutputTable, JsonRowWritesTextThatIsNotUtf8AsReplacementCharacters) {
  // Found by fuzz_output_table: a CSV cell with a byte that is not UTF-8 (here Latin-1 'é')
  // made json_row throw nlohmann's type_error.
  OutputRow row = full_row();
  row.observed_by = {"caf\xe9"};
  row.extra["note"] = "\x94";
  std::string json;
  ASSERT_NO_THROW(json = json_row(row));
  EXPECT_NE(json.find("\"observed_by\":[\"caf\xef\xbf\xbd\"]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"note\":\"\xef\xbf\xbd\""), std::string::npos) << json;
}

}  // namespace
}  // namespace cooptraj::output
