// `edge_agent decode-can` in process: the subcommand's options, its CSV and
// counts, and one clear error for unreadable inputs (main prints it and exits 1).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cmd_decode_can.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::edge {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDbc = R"(BO_ 535 WheelSpeed_CG1: 8 XXX
 SG_ WhlRr_W_Meas : 55|14@0+ (0.04,0) [0|0] "rad/s" XXX
 SG_ WhlFl_W_Meas : 7|14@0+ (0.04,0) [0|0] "rad/s" XXX
BO_ 2566844901 Ext: 2 XXX
 SG_ Label : 0|8@1+ (1,0) [0|0] "a,b" XXX
)";

class DecodeCanCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cooptraj_decode_can_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    std::ofstream(dir_ / "car.dbc") << kDbc;
    std::ofstream(dir_ / "drive.candump") << "(1.000000) can0 217#0FC00FC00FC00FB4\n"
                                             "(1.000100) can0 123#00\n"
                                             "garbage\n"
                                             "(1.000200123) can1 18FEF1E5#07\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  int run(std::vector<std::string> args) {
    CLI::App app{"test"};
    app::SubcommandAction action = add_decode_can_command(app);
    std::vector<std::string> argv_text = {"edge_agent"};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    app.parse(static_cast<int>(argv.size()), argv.data());
    return action();
  }

  std::string path(const char* name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

TEST_F(DecodeCanCommand, WritesOneRowPerSignalAndPrintsCounts) {
  testing::internal::CaptureStdout();
  const int rc =
      run({"decode-can", "--input", path("drive.candump"), "--dbc", path("car.dbc"), "--out", path("o.csv")});
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 0);
  std::ifstream csv(path("o.csv"));
  std::stringstream text;
  text << csv.rdbuf();
  EXPECT_EQ(text.str(),
            "time,interface,can_id,message,signal,value,unit\n"
            "1000000000,can0,0x217,WheelSpeed_CG1,WhlRr_W_Meas,40.2,rad/s\n"
            "1000000000,can0,0x217,WheelSpeed_CG1,WhlFl_W_Meas,40.32,rad/s\n"
            "1000200123,can1,0x18FEF1E5,Ext,Label,7,\"a,b\"\n");
  EXPECT_NE(printed.find("4 lines"), std::string::npos) << printed;
  EXPECT_NE(printed.find("3 frames, 1 rejected lines (truncated: 1)"), std::string::npos) << printed;
  EXPECT_NE(printed.find("decoded 2 frames into 3 signal rows"), std::string::npos) << printed;
  EXPECT_NE(printed.find("not decoded: 1 frames (not_found: 1)"), std::string::npos) << printed;
}

TEST_F(DecodeCanCommand, FiltersInterfaces) {
  testing::internal::CaptureStdout();
  EXPECT_EQ(run({"decode-can", "--input", path("drive.candump"), "--dbc", path("car.dbc"), "--out", path("o.csv"),
                 "--interface", "can1"}),
            0);
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_NE(printed.find("decoded 1 frames into 1 signal rows"), std::string::npos) << printed;
}

void expect_one_line_error(const std::function<int()>& body, const std::string& expected) {
  try {
    (void)body();
    FAIL() << "no error; expected " << expected;
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), expected);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST_F(DecodeCanCommand, UnreadableInputsFailWithOneClearLine) {
  const std::string out = path("o.csv");
  expect_one_line_error(
      [&] {
        return run({"decode-can", "--input", path("none.log"), "--dbc", path("car.dbc"), "--out", out});
      },
      path("none.log") + ": cannot open CAN log");
  expect_one_line_error(
      [&] {
        return run({"decode-can", "--input", dir_.string(), "--dbc", path("car.dbc"), "--out", out});
      },
      dir_.string() + ": is a directory, not a CAN log");
  std::ofstream(path("junk.bin")) << "\x01\x02\x03 binary\nmore junk\n";
  expect_one_line_error(
      [&] {
        return run({"decode-can", "--input", path("junk.bin"), "--dbc", path("car.dbc"), "--out", out});
      },
      path("junk.bin") + ": not a candump -l log (2 lines, none a frame; first: " + path("junk.bin") +
          ":1: expected '(stamp) interface id#data', got 2 field(s))");
  std::ofstream(path("bad.dbc")) << "BO_ 1 X: 8 A\n SG_ S : 0|8@3+ (1,0) [0|0] \"\" A\n";
  expect_one_line_error(
      [&] {
        return run({"decode-can", "--input", path("drive.candump"), "--dbc", path("bad.dbc"), "--out", out});
      },
      path("bad.dbc") + ":2: signal S: byte order and sign must be 0+, 0-, 1+ or 1-, got '3+'");
  expect_one_line_error(
      [&] {
        return run(
            {"decode-can", "--input", path("drive.candump"), "--dbc", path("car.dbc"), "--out", "/nonexistent/o.csv"});
      },
      "/nonexistent/o.csv: cannot write CSV");
  EXPECT_THROW(
      run({"decode-can", "--input", path("drive.candump"), "--dbc", path("car.dbc"), "--out", out, "--stamp", "x"}),
      CLI::ValidationError);
  EXPECT_THROW(run({"decode-can", "--input", path("drive.candump"), "--out", out}), CLI::RequiredError);
}

}  // namespace
}  // namespace cooptraj::edge
