// System test: every program fed the bad inputs of the audit (issue 25). Each case builds its bad
// input from a good one (the shared captures, a 0.2 s simulated drive), runs the real program from
// build/bin and asserts either one clear error (exit code, the file or key named, no raw library
// message) or a counted skip with the good part of the input kept. Seconds in all.

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/app/app.hpp"
#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/error.hpp"
#include "process.hpp"
#include "rotating_file.hpp"
#include "text_file.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::read_text;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const fs::path kSource = COOPTRAJ_SOURCE_DIR;
const fs::path kData = COOPTRAJ_SHARED_DATA_DIR;

#define REQUIRE_DATA(path) \
  if (!fs::exists(path)) GTEST_SKIP() << "shared test data absent: " << (path)

struct Outcome {
  int rc = -1;
  std::string output;  ///< stdout and stderr
};

/// This process's scratch folder, removed at exit.
fs::path scratch() {
  struct Scratch {
    fs::path dir = fs::temp_directory_path() / ("cooptraj_bad_inputs_" + std::to_string(::getpid()));
    Scratch() {
      fs::remove_all(dir);
      fs::create_directories(dir);
    }
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  };
  static const Scratch s;
  return s.dir;
}

Outcome run(const std::string& program, const std::vector<std::string>& args) {
  static int n = 0;
  const fs::path log = scratch() / ("run" + std::to_string(n++) + ".log");
  testing::Process p(kBin + program, args, log.string());
  Outcome r;
  r.rc = p.wait(60s);
  r.output = p.output();
  return r;
}

std::string bytes_of(const fs::path& path) { return read_text(path); }

void write(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The one number after `label` in `text` (e.g. "damaged records 1"), or -1.
long long number_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  if (at == std::string::npos) return -1;
  return std::atoll(text.c_str() + at + label.size());
}

/// A 0.2 s simulated drive: INS CSV, candump + DBC, a Lanelet2 map (made once).
const fs::path& sim_drive() {
  static const fs::path dir = [] {
    const fs::path d = scratch() / "sim";
    const Outcome r = run("cooptraj-sim", {"--duration", "0.2", "--out", d.string(), "--quiet"});
    EXPECT_EQ(r.rc, 0) << r.output;
    return d;
  }();
  return dir;
}

// ---- 1. captures with a damaged record header ----------------------------------------------------

TEST(BadInputs, PcapWithAFlippedBitInARecordHeaderIsReadOnAndTheSkipCounted) {
  const fs::path good = kData / "lidar/velodyne_vlp16.pcap";
  REQUIRE_DATA(good);
  std::string bytes = bytes_of(good);
  // Record 30's captured length (records of 16 + 1248 or 16 + 554 bytes): bit 3 of its high byte.
  std::size_t at = 24;
  for (int k = 0; k < 30; ++k) {
    std::uint32_t captured = 0;
    std::memcpy(&captured, bytes.data() + at + 8, 4);
    at += 16 + captured;
  }
  bytes[at + 9] = static_cast<char>(bytes[at + 9] ^ 0x08);
  const fs::path bad = scratch() / "flipped.pcap";
  write(bad, bytes);
  const Outcome r = run("edge_agent", {"decode-lidar", "--input", bad.string(), "--model", "vlp16", "--out",
                                   (scratch() / "lidar_flipped").string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(number_after(r.output, "damaged records "), 1) << r.output;
  // ../shared/data/README.md: 84 data + 16 position packets; only the damaged one is lost.
  EXPECT_EQ(number_after(r.output, "read: "), 99) << r.output;
  EXPECT_TRUE(contains(r.output, "damaged record header")) << r.output;  // the reader's warning
}

TEST(BadInputs, PcapngWithADamagedBlockLengthIsReadOnAndTheSkipCounted) {
  const fs::path good = kData / "gnss/corrimudata.pcap";
  REQUIRE_DATA(good);
  std::string bytes = bytes_of(good);
  std::vector<std::size_t> blocks;
  for (std::size_t at = 0; at + 12 <= bytes.size();) {
    blocks.push_back(at);
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + at + 4, 4);
    at += length;
  }
  ASSERT_GT(blocks.size(), 10U);
  bytes[blocks[blocks.size() / 2] + 5] = static_cast<char>(bytes[blocks[blocks.size() / 2] + 5] ^ 0x10);
  const fs::path bad = scratch() / "damaged.pcapng";
  write(bad, bytes);
  const Outcome r = run("edge_agent", {"decode-gnss", "--input", bad.string(), "--out", (scratch() / "g1.csv").string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(number_after(r.output, "damaged_records="), 1) << r.output;
  EXPECT_GT(number_after(r.output, "skipped_bytes="), 0) << r.output;
  EXPECT_GT(number_after(r.output, "solutions: "), 0) << r.output;  // the unit test compares with the whole file
}

// ---- 2. PCD -------------------------------------------------------------------------------------

std::string ascii_pcd(std::size_t points, const std::string& data_kind = "ascii") {
  std::ostringstream s;
  s << "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " << points
    << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points << "\nDATA " << data_kind << "\n";
  for (std::size_t i = 0; i < points; ++i) s << 5.0 + 0.01 * static_cast<double>(i) << " 1.5 -1.2 10\n";
  return s.str();
}

TEST(BadInputs, AsciiPcdWithAMalformedLineSkipsItNamingTheLine) {
  std::string text = ascii_pcd(200);
  // Line 11 + 50 = the 51st point: one value short.
  std::size_t at = 0;
  for (int k = 0; k < 60; ++k) at = text.find('\n', at) + 1;
  text.replace(at, text.find('\n', at) - at, "5.5 1.5");
  const fs::path bad = scratch() / "short_line.pcd";
  write(bad, text);
  const Outcome r = run("edge_agent", {"detect", "--input", bad.string(), "--out", (scratch() / "short.csv").string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_TRUE(contains(r.output, fs::absolute(bad).string() + ":61: point skipped")) << r.output;
  EXPECT_TRUE(contains(r.output, "1 malformed data lines skipped, 199 points read")) << r.output;
}

TEST(BadInputs, PcdDataOfTheOtherEncodingIsOneErrorNamingTheFile) {
  const fs::path text_as_binary = scratch() / "text_as_binary.pcd";
  write(text_as_binary, ascii_pcd(50, "binary"));
  Outcome r = run("edge_agent", {"detect", "--input", text_as_binary.string(), "--out", (scratch() / "t.csv").string()});
  EXPECT_NE(r.rc, 0);
  EXPECT_TRUE(contains(r.output, fs::absolute(text_as_binary).string())) << r.output;
  EXPECT_TRUE(contains(r.output, "DATA binary, but the data is text")) << r.output;

  std::string binary = ascii_pcd(0);
  binary = binary.substr(0, binary.find("WIDTH")) + "WIDTH 50\nHEIGHT 1\nPOINTS 50\nDATA ascii\n";
  for (int i = 0; i < 50; ++i) {
    const float v[4] = {5.0F + 0.1F * static_cast<float>(i), 1.0F, -1.0F, 3.0F};
    binary.append(reinterpret_cast<const char*>(v), sizeof v);
  }
  const fs::path binary_as_text = scratch() / "binary_as_text.pcd";
  write(binary_as_text, binary);
  r = run("edge_agent", {"detect", "--input", binary_as_text.string(), "--out", (scratch() / "b.csv").string()});
  EXPECT_NE(r.rc, 0);
  EXPECT_TRUE(contains(r.output, fs::absolute(binary_as_text).string())) << r.output;
  EXPECT_TRUE(contains(r.output, "holds binary bytes")) << r.output;
}

// ---- 3. Velodyne calibration -------------------------------------------------------------------

TEST(BadInputs, CalibrationWithNanOrHugeValuesIsOneErrorNamingFileLaserAndKey) {
  const fs::path good = kData / "lidar/calibration/VLP16.yaml";
  const fs::path capture = kData / "lidar/velodyne_vlp16.pcap";
  REQUIRE_DATA(good);
  REQUIRE_DATA(capture);
  const std::string text = bytes_of(good);
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
           {"vert_correction", ".nan"}}) {  // more values in test_lidar_decode
    // The key of laser_id 3's entry.
    const std::size_t laser = text.find("laser_id: 3,");
    ASSERT_NE(laser, std::string::npos);
    const std::size_t entry = text.rfind('{', laser);
    const std::size_t k = text.find(key + ":", entry);
    ASSERT_NE(k, std::string::npos);
    const std::size_t end = text.find_first_of(",\n}", k + key.size() + 1);
    std::string bad_text = text;
    bad_text.replace(k, end - k, key + ": " + value);
    const fs::path bad = scratch() / ("calibration_" + key + ".yaml");
    write(bad, bad_text);
    const Outcome r = run("edge_agent", {"decode-lidar", "--input", capture.string(), "--model", "vlp16", "--calibration",
                                     bad.string(), "--out", (scratch() / "cal_out").string()});
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_TRUE(contains(r.output, fs::absolute(bad).string())) << r.output;
    EXPECT_TRUE(contains(r.output, "laser_id 3")) << r.output;
    EXPECT_TRUE(contains(r.output, "." + key + " is")) << r.output;
  }
}

// ---- 4. UTF-8 byte-order marks -----------------------------------------------------------------

const std::string kBom = "\xEF\xBB\xBF";

TEST(BadInputs, ByteOrderMarkBeforeInsCsvDbcCandumpOsmAndYamlIsPassedOver) {
  const fs::path& sim = sim_drive();
  // INS CSV: as many rows as without the mark.
  const fs::path ins = scratch() / "bom_ins.csv";
  write(ins, kBom + bytes_of(sim / "cav1/ins.csv"));
  const Outcome marked = run("edge_agent", {"decode-gnss", "--input", ins.string(), "--out", (scratch() / "ins1.csv").string()});
  ASSERT_EQ(marked.rc, 0) << marked.output;
  EXPECT_GT(number_after(marked.output, "solutions: "), 10) << marked.output;
  const std::string rows = bytes_of(sim / "cav1/ins.csv");
  EXPECT_EQ(number_after(marked.output, "solutions: "), std::count(rows.begin(), rows.end(), '\n') - 1) << marked.output;

  // DBC and candump: every line a frame, every frame decoded.
  const fs::path dbc = kSource / "deploy/sim/dbc/cooptraj_sim_tesla.dbc";
  const fs::path bom_dbc = scratch() / "bom.dbc";
  const fs::path bom_log = scratch() / "bom_can.log";
  write(bom_dbc, kBom + bytes_of(dbc));
  write(bom_log, kBom + bytes_of(sim / "cav1/can.log"));
  const Outcome can1 = run("edge_agent", {"decode-can", "--input", bom_log.string(), "--dbc", bom_dbc.string(), "--out",
                                      (scratch() / "can1.csv").string()});
  ASSERT_EQ(can1.rc, 0) << can1.output;
  EXPECT_EQ(number_after(can1.output, " frames, "), 0) << can1.output;  // "... N frames, 0 rejected lines"
  EXPECT_EQ(number_after(can1.output, "not decoded: "), 0) << can1.output;
  EXPECT_GT(number_after(can1.output, "frames into "), 100) << can1.output;

  // Lanelet2 OSM.
  const fs::path osm = scratch() / "bom_map.osm";
  write(osm, kBom + bytes_of(sim / "map.osm"));
  const Outcome map = run("cooptraj-tools", {"map", "convert", "--in", osm.string(), "--out", (scratch() / "map_out.osm").string()});
  EXPECT_EQ(map.rc, 0) << map.output;

  // YAML configuration: read past the mark up to the (deliberately) bad output folder.
  const fs::path yaml = scratch() / "bom_server.yaml";
  write(yaml, kBom + bytes_of(kSource / "deploy/config/fusion_server.yaml"));
  write(scratch() / "a_file", "x");
  const Outcome server = run("fusion_server", {"-c", yaml.string(), "--set", "output.directory=" + (scratch() / "a_file").string()});
  EXPECT_NE(server.rc, 0);
  EXPECT_TRUE(contains(server.output, "is a file, not a folder")) << server.output;

  // The table CSV reader (every table: output rows, ground truth, INS, detections).
  std::istringstream table(kBom + "time,id\n1.0,7\n");
  std::string record;
  ASSERT_TRUE(read_csv_record(table, record));
  EXPECT_EQ(record, "time,id");
}

// ---- 5. DBC values that overflow ---------------------------------------------------------------

TEST(BadInputs, DbcScaleThatOverflowsDropsAndCountsTheValuesNeverWritingInf) {
  const fs::path& sim = sim_drive();
  std::string dbc = bytes_of(kSource / "deploy/sim/dbc/cooptraj_sim_tesla.dbc");
  // Every signal's scale 1e308: any raw value above 1 overflows.
  dbc = std::regex_replace(dbc, std::regex(R"(\(([-0-9.eE+]+),)"), "(1e308,");
  const fs::path bad = scratch() / "huge_scale.dbc";
  write(bad, dbc);
  const Outcome r = run("edge_agent", {"decode-can", "--input", (sim / "cav1/can.log").string(), "--dbc", bad.string(),
                                   "--out", (scratch() / "huge.csv").string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_GT(number_after(r.output, "values not finite (dropped): "), 0) << r.output;
  const std::string rows = bytes_of(scratch() / "huge.csv");
  EXPECT_FALSE(contains(rows, "inf")) << rows.substr(0, 400);
  EXPECT_FALSE(contains(rows, "nan"));
}

// ---- 6. an empty agents list -------------------------------------------------------------------

TEST(BadInputs, EmptyAgentsOverrideIsRefused) {
  Outcome r = run("cooptraj-sim", {"--duration", "0.2", "--out", (scratch() / "no_agents").string(), "--set", "agents=[]"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "agents")) << r.output;
  EXPECT_TRUE(contains(r.output, "empty list")) << r.output;
  EXPECT_FALSE(fs::exists(scratch() / "no_agents/manifest.yaml"));
  r = run("fusion_server", {"-c", (kSource / "deploy/config/fusion_server.yaml").string(), "--set", "agents=[]"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "agents (--set)")) << r.output;
}

// ---- 7. a file where an output folder belongs --------------------------------------------------

TEST(BadInputs, AFileGivenAsTheOutputFolderIsOneLineNamingIt) {
  const fs::path file = scratch() / "not_a_folder";
  write(file, "x");
  const std::string f = file.string();
  const fs::path pcap = kData / "lidar/velodyne_vlp16.pcap";
  std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"cooptraj-sim", {"--duration", "0.2", "--out", f}},
      {"cooptraj-sim", {"--duration", "0.2", "--out", f + "/inside"}},
      {"fusion_server", {"-c", (kSource / "deploy/config/fusion_server.yaml").string(), "--set", "output.directory=" + f}},
  };
  if (fs::exists(pcap)) {
    cases.push_back({"edge_agent", {"decode-lidar", "--input", pcap.string(), "--model", "vlp16", "--out", f}});
  }
  for (const auto& [program, args] : cases) {
    const Outcome r = run(program, args);
    SCOPED_TRACE(program + " " + args.back());
    EXPECT_NE(r.rc, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "'" + f + "'")) << r.output;
    EXPECT_TRUE(contains(r.output, "is a file")) << r.output;
    EXPECT_FALSE(contains(r.output, "filesystem error")) << r.output;
  }
}

// ---- 8. the server's table writer on a full or read-only disk ----------------------------------

/// Lines of `text` that are not whole rows of `columns` fields.
std::size_t partial_rows(const std::string& text, std::size_t columns) {
  std::size_t bad = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (split_csv(line).size() != columns) ++bad;
  }
  if (!text.empty() && text.back() != '\n') ++bad;
  return bad;
}

TEST(BadInputs, TableWriterOnAFullDiskReportsItAndKeepsWholeRows) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const fs::path link = scratch() / "full.csv";
  fs::create_symlink("/dev/full", link);
  fusion::RotatingFile full(link, "a,b,c", {});
  full.begin_batch(0);
  full.write_line("1,2,3");
  const Status s = full.flush();
  ASSERT_FALSE(s.is_ok());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_TRUE(contains(s.message(), fs::absolute(link).string())) << s.message();
  EXPECT_TRUE(contains(s.message(), std::strerror(ENOSPC))) << s.message();

  // A 64 KiB tmpfs (needs root): batches until the disk is full; the file holds only whole rows.
  const fs::path small = scratch() / "tiny_fs";
  fs::create_directories(small);
  if (::geteuid() != 0 || ::mount("tmpfs", small.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "a tiny tmpfs needs root (mount): only /dev/full was tested";
  }
  {
    fusion::RotatingFile table(small / "tracks.csv", "time,id,x,y", {});
    Status last = Status::ok();
    int batches = 0;
    for (; batches < 10000 && last.is_ok(); ++batches) {
      table.begin_batch(batches);
      for (int i = 0; i < 37; ++i) table.write_line(std::to_string(batches) + "," + std::to_string(i) + ",12.3456789,-45.678");
      last = table.flush();
    }
    EXPECT_FALSE(last.is_ok());
    EXPECT_TRUE(contains(last.message(), std::strerror(ENOSPC))) << last.message();
    EXPECT_GT(batches, 10);
    const std::string text = read_text(small / "tracks.csv");
    EXPECT_EQ(partial_rows(text, 4), 0U);
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n') % 37, 1);  // header + whole batches
  }
  // Read-only: the server's output folder check refuses it before writing anything.
  ASSERT_EQ(::mount("tmpfs", small.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=64k"), 0) << std::strerror(errno);
  try {
    app::make_output_folder(small, "output.directory");
    ADD_FAILURE() << "a read-only folder was accepted";
  } catch (const IoError& e) {
    EXPECT_TRUE(contains(e.what(), "output.directory '" + small.string() + "': the folder is not writable")) << e.what();
  }
  const Outcome r = run("fusion_server", {"-c", (kSource / "deploy/config/fusion_server.yaml").string(), "--set",
                                      "output.directory=" + small.string()});
  EXPECT_EQ(r.rc, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "not writable")) << r.output;
  ::umount(small.c_str());
}

// ---- 9. bad inputs fixed before: still one clear error -----------------------------------------

TEST(BadInputs, EarlierFixesStillGiveOneClearError) {
  const fs::path pcap = kData / "lidar/velodyne_vlp16.pcap";
  const std::string server_yaml = (kSource / "deploy/config/fusion_server.yaml").string();
  // NaN on the command line.
  Outcome r = run("edge_agent", {"decode-lidar", "--input", pcap.string(), "--model", "vlp16", "--min-range", "nan", "--out",
                             (scratch() / "nan").string()});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--min-range")) << r.output;
  // A zero duration.
  r = run("cooptraj-sim", {"--duration", "0", "--out", (scratch() / "zero").string()});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--duration")) << r.output;
  // A map without lanelets, and a folder given as the map.
  const fs::path empty_map = scratch() / "no_lanelets.osm";
  write(empty_map, "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n  <node id=\"1\" lat=\"34.0689\" lon=\"-118.4452\"/>\n</osm>\n");
  for (const fs::path& map : {empty_map, scratch()}) {
    r = run("fusion_server", {"-c", server_yaml, "--set", "world.map=" + map.string(), "--set",
                              "output.directory=" + (scratch() / "out_map").string()});
    SCOPED_TRACE(map.string());
    EXPECT_NE(r.rc, 0) << r.output;
    EXPECT_TRUE(contains(r.output, map.string())) << r.output;
  }
  // Two agents with one id.
  r = run("cooptraj-sim", {"--duration", "0.2", "--out", (scratch() / "dup").string(), "--set",
                           "agents=[{id: a, kind: cav}, {id: a, kind: cav}]"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "duplicate agent id 'a'")) << r.output;
}

}  // namespace
}  // namespace cooptraj
