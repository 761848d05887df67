// System test of `edge_agent detect --input FILE --out FILE.csv` (through its
// harness binary): PCD, KITTI .bin and Velodyne pcap inputs, --config, errors.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/lidar_io/cloud_files.hpp"
#include "synthetic_lidar.hpp"

namespace {

using namespace cooptraj;

struct CliRun {
  int exit_code = -1;
  std::string output;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(DETECT_BIN) + " detect " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// CSV rows split into fields (header included).
std::vector<std::vector<std::string>> rows_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

const std::filesystem::path kData = COOPTRAJ_SHARED_DATA_DIR;
const std::filesystem::path kTmp = std::filesystem::temp_directory_path();
const std::string kHeader = "frame,time,x,y,z,length,width,height,yaw,score,label,points";

TEST(DetectCli, WritesOneRowPerBoxOfAPcdFrame) {
  // A synthetic street with one car, written as a PCD by the project's codec.
  const auto cloud = detection::testing::scan({{12.0, -3.0, 4.5, 1.8, 1.5, 0.3, -1.9}},
                                              detection::testing::flat_ground(1.9),
                                              detection::testing::vlp32c_pattern(), 1, nullptr, -90, 90);
  const auto pcd = kTmp / "cooptraj_detect_cli_car.pcd";
  const auto out = kTmp / "cooptraj_detect_cli_car.csv";
  lidar_io::write_pcd_file(pcd, cloud, lidar::PcdEncoding::kBinary);
  const CliRun r = run("--input " + pcd.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote: 1 boxes of 1 frames"), std::string::npos) << r.output;
  const auto rows = rows_of(out);
  ASSERT_EQ(rows.size(), 2U);
  std::string header;
  for (std::size_t i = 0; i < rows[0].size(); ++i) header += (i ? "," : "") + rows[0][i];
  EXPECT_EQ(header, kHeader);
  const auto& b = rows[1];
  ASSERT_EQ(b.size(), 12U);
  EXPECT_EQ(b[0], "0");
  EXPECT_NEAR(std::stod(b[2]), 12.0, 0.5);
  EXPECT_NEAR(std::stod(b[3]), -3.0, 0.5);
  EXPECT_NEAR(std::stod(b[4]), -1.15, 0.2);  // centre z
  EXPECT_NEAR(std::stod(b[5]), 4.5, 0.5);
  EXPECT_NEAR(std::stod(b[8]), 0.3, 0.1);    // yaw [rad]
  EXPECT_EQ(b[10], "car");
  std::filesystem::remove(pcd);
  std::filesystem::remove(out);
}

TEST(DetectCli, WritesOneCsvPerCloudFileIntoAnOutputFolder) {
  const auto in = kTmp / "cooptraj_detect_cli_frames";
  const auto out = kTmp / "cooptraj_detect_cli_frames_out";
  std::filesystem::remove_all(in);
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(in);
  const auto car = detection::testing::scan({{12.0, -3.0, 4.5, 1.8, 1.5, 0.3, -1.9}}, detection::testing::flat_ground(1.9),
                                            detection::testing::vlp32c_pattern(), 1, nullptr, -90, 90);
  const auto empty = detection::testing::scan({}, detection::testing::flat_ground(1.9),
                                              detection::testing::vlp32c_pattern(), 1, nullptr, -90, 90);
  lidar_io::write_pcd_file(in / "000001.pcd", car, lidar::PcdEncoding::kBinary);
  lidar_io::write_pcd_file(in / "000002.pcd", empty, lidar::PcdEncoding::kBinary);
  std::ofstream(in / "000003.bin") << "not 16-byte records";  // truncated: skipped, the others kept
  const CliRun r = run("--input " + in.string() + " --out " + out.string() + "/");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote: 1 boxes of 2 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 unreadable files skipped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("000003.bin"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out / "000003.csv"));
  ASSERT_EQ(rows_of(out / "000001.csv").size(), 2U);  // header + the car
  ASSERT_EQ(rows_of(out / "000002.csv").size(), 1U);  // header only: a frame without boxes still has its file
  EXPECT_EQ(rows_of(out / "000001.csv")[1][0], "0");
  // A recording cannot be split per file.
  std::ofstream(in / "drive.pcap") << "not read";
  const CliRun bad = run("--input " + (in / "drive.pcap").string() + " --out " + out.string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("is a folder"), std::string::npos) << bad.output;
  std::filesystem::remove_all(in);
  std::filesystem::remove_all(out);
}

TEST(DetectCli, FindsTheKittiPedestrianWithAConfigFile) {
  const auto bin = kData / "pointclouds/kitti_object/velodyne/000000.bin";
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "shared data missing: " << bin;
  const auto cfg = kTmp / "cooptraj_detect_cli_kitti.yaml";
  std::ofstream(cfg) << "ground:\n  sensor_height_m: 1.73\n";
  const auto out = kTmp / "cooptraj_detect_cli_kitti.csv";
  const CliRun r = run("--input " + bin.string() + " --out " + out.string() + " --config " + cfg.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  bool found = false;
  for (const auto& row : rows_of(out)) {
    if (row.size() != 12 || row[0] == "frame") continue;
    if (std::hypot(std::stod(row[2]) - 8.74, std::stod(row[3]) + 1.87) < 0.5 && row[10] == "pedestrian") found = true;
  }
  EXPECT_TRUE(found) << "no pedestrian row near (8.74, -1.87)";
  std::filesystem::remove(cfg);
  std::filesystem::remove(out);
}

TEST(DetectCli, DecodesVelodynePacketsOfAPcapRotationByRotation) {
  const auto pcap = kData / "lidar/vlp32c_nebula/nebula_vlp32c_converted.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "shared data missing: " << pcap;
  // The nebula test capture: a VLP-32C about 0.3 m above a floor.
  const auto cfg = kTmp / "cooptraj_detect_cli_vlp32c.yaml";
  std::ofstream(cfg) << "ground: {sensor_height_m: 0.3}\nroi: {remove_self_vehicle: false}\n";
  const auto out = kTmp / "cooptraj_detect_cli_vlp32c.csv";
  const CliRun r = run("--input " + pcap.string() + " --out " + out.string() + " --config " + cfg.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("decoded: vlp32c, 379 data packets"), std::string::npos) << r.output;
  const auto rows = rows_of(out);
  ASSERT_GT(rows.size(), 5U);
  int last_frame = -1;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 12U);
    const int frame = std::stoi(rows[i][0]);
    EXPECT_GE(frame, last_frame);
    last_frame = frame;
    EXPECT_GT(std::stod(rows[i][1]), 1.7e9);  // capture time [s]
  }
  EXPECT_GE(last_frame, 3);
  std::filesystem::remove(cfg);
  std::filesystem::remove(out);
}

TEST(DetectCli, AnUnknownConfigKeyIsAnErrorNamingFileAndKey) {
  const auto cfg = kTmp / "cooptraj_detect_cli_bad.yaml";
  std::ofstream(cfg) << "ground:\n  sensor_hieght_m: 1.9\n";
  const CliRun r = run("--input /dev/null --out " + (kTmp / "x.csv").string() + " --config " + cfg.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(cfg.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ground.sensor_hieght_m"), std::string::npos) << r.output;
  std::filesystem::remove(cfg);
}

TEST(DetectCli, AMissingInputFailsWithOneLine) {
  const CliRun r = run("--input /nonexistent/cloud.pcd --out " + (kTmp / "x.csv").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/cloud.pcd"), std::string::npos) << r.output;
}

}  // namespace
