// System test of `decode-gnss` (run through its harness binary).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct CliRun {
  int exit_code = -1;
  std::string output;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(DECODE_GNSS_BIN) + " decode-gnss " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::vector<std::string> lines_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> v;
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

const std::filesystem::path kData = COOPTRAJ_SHARED_DATA_DIR;
const std::filesystem::path kTmp = std::filesystem::temp_directory_path();

TEST(DecodeGnssCli, WritesOneRowPerSolutionFromAnInsCapture) {
  const auto in = kData / "gnss/corrimudata.pcap";
  if (!std::filesystem::exists(in)) GTEST_SKIP() << "shared data missing: " << in;
  const auto out = kTmp / "cooptraj_decode_gnss_ins.csv";
  const CliRun r = run("--input " + in.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("INSPVAX=28"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rejected: bad_checksum=0"), std::string::npos) << r.output;
  const auto rows = lines_of(out);
  ASSERT_EQ(rows.size(), 57U);  // header + 28 INSPVAX + 28 BESTPOS
  EXPECT_EQ(rows[0], "unix_time,lat,lon,alt,roll,pitch,yaw,vel_e,vel_n,vel_u,fix_quality,source");
  EXPECT_NE(rows[1].find(",INSPVAX"), std::string::npos);
  std::filesystem::remove(out);
}

TEST(DecodeGnssCli, NmeaLogWithFormatAndCounts) {
  const auto in = kData / "gnss/nmea/nmea-rtk.log";
  if (!std::filesystem::exists(in)) GTEST_SKIP() << "shared data missing: " << in;
  const auto out = kTmp / "cooptraj_decode_gnss_nmea.csv";
  const CliRun r = run("--input " + in.string() + " --format nmea --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("GGA=122 RMC=122"), std::string::npos) << r.output;
  // 244 fixes; the first GGA comes before any date (RMC) and a plain file has no
  // receive time, so it has no stamp and is skipped: header + 243 rows.
  EXPECT_NE(r.output.find("no_stamp=1"), std::string::npos) << r.output;
  EXPECT_EQ(lines_of(out).size(), 244U);
  std::filesystem::remove(out);
}

TEST(DecodeGnssCli, InsCsvWithAColumnMap) {
  const auto in = kTmp / "cooptraj_decode_gnss_in.csv";
  {
    std::ofstream f(in);
    f << "t,la,lo,h,hdg\n1700000000.5,34.0,-118.0,10,90\n1700000001.5,34.0001,-118.0,10,90\n";
  }
  const auto out = kTmp / "cooptraj_decode_gnss_ins_out.csv";
  const CliRun r = run("--input " + in.string() + " --format ins-csv --ins-time unix --ins-column time=t --ins-column latitude=la"
                    " --ins-column longitude=lo --ins-column altitude=h --ins-column heading=hdg --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = lines_of(out);
  ASSERT_EQ(rows.size(), 3U);
  EXPECT_EQ(rows[1].substr(0, 21), "1700000000.500000000,");
  EXPECT_NE(rows[1].find(",0.000000,"), std::string::npos) << rows[1];  // heading east = ENU yaw 0
  std::filesystem::remove(in);
  std::filesystem::remove(out);
}

TEST(DecodeGnssCli, InsOptionsTakeTheConfigSpellingsWithDashOrUnderscore) {
  const auto in = kTmp / "cooptraj_decode_gnss_week.csv";
  {
    std::ofstream f(in);
    f << "Time,Week,Lat,Long,Alt\n345600.0,2300,34.0,-118.0,10\n";
  }
  const auto out = kTmp / "cooptraj_decode_gnss_week_out.csv";
  for (const char* spelling : {"gps_week", "gps-week"}) {
    const CliRun r = run("--input " + in.string() + " --format ins-csv --ins-time " + spelling +
                         " --ins-column week=Week --ins-pitch nose_down --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << spelling << ": " << r.output;
    const auto rows = lines_of(out);
    ASSERT_EQ(rows.size(), 2U) << spelling;
    // GPS week 2300 + 345600 s = 2024-02-08T00:00:00 GPS = 1707350382 s UTC (18 leap seconds).
    EXPECT_EQ(rows[1].substr(0, 11), "1707350382.") << rows[1];
  }
  const CliRun bad = run("--input " + in.string() + " --format ins-csv --ins-time weekly --out " + out.string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("weekly"), std::string::npos) << bad.output;
  std::filesystem::remove(in);
  std::filesystem::remove(out);
}

TEST(DecodeGnssCli, UnreadableInputFailsWithOneLineNamingIt) {
  const CliRun r = run("--input /nonexistent/drive.gnss --out " + (kTmp / "cooptraj_never.csv").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("/nonexistent/drive.gnss"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(DecodeGnssCli, MissingCsvColumnIsAConfigError) {
  const auto in = kTmp / "cooptraj_decode_gnss_bad.csv";
  {
    std::ofstream f(in);
    f << "a,b,c,d\n1,2,3,4\n";
  }
  const CliRun r = run("--input " + in.string() + " --format ins-csv --out " + (kTmp / "cooptraj_never.csv").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("column 'Time'"), std::string::npos) << r.output;
  std::filesystem::remove(in);
}

TEST(DecodeGnssCli, GarbageFileDecodesNothingAndSaysSo) {
  const auto in = kTmp / "cooptraj_decode_gnss_garbage.bin";
  {
    std::ofstream f(in, std::ios::binary);
    for (int i = 0; i < 5000; ++i) f.put(static_cast<char>((i * 7919) & 0xFF));
  }
  const auto out = kTmp / "cooptraj_decode_gnss_garbage.csv";
  const CliRun r = run("--input " + in.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("solutions: 0 rows"), std::string::npos) << r.output;
  std::filesystem::remove(in);
  std::filesystem::remove(out);
}

}  // namespace
