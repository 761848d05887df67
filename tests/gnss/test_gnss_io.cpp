#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cooptraj/common/error.hpp"
#include "cooptraj/gnss/stream_decoder.hpp"
#include "cooptraj/gnss_io/byte_source.hpp"
#include "cooptraj/gnss_io/serial_source.hpp"
#include "cooptraj/gnss_io/socket_sources.hpp"
#include "cooptraj/gnss_io/tcp_reassembler.hpp"
#include "test_helpers.hpp"

namespace cooptraj::gnss_io {
namespace {

using gnss::test::bytes_of;
using gnss::test::nmea;

const std::string kGga = nmea("GPGGA,222306.75,2926.6326,N,09836.8840,W,1,08,1.2,255.75,M,-26.00,M,,") + "\r\n";
const std::string kRmc = nmea("GPRMC,222306.75,A,2926.6326482,N,09836.8840339,W,0.044,80.0,120717,0.0,E,A") + "\r\n";

// Reads from `source` until `want` samples are decoded or ~2 s pass.
std::vector<gnss::GnssSample> decode_from(ByteSource& source, std::size_t want) {
  gnss::StreamDecoder decoder;
  std::vector<gnss::GnssSample> samples;
  ByteChunk chunk;
  for (int i = 0; i < 200 && samples.size() < want && !source.at_end(); ++i) {
    if (source.read(chunk, 10 * kNsPerMs)) decoder.push(chunk.bytes, chunk.has_receive_time, chunk.receive_stamp_ns, samples);
  }
  return samples;
}

TEST(MemoryByteSource, DeliversChunksInOrderThenEnds) {
  MemoryByteSource s({{bytes_of(kGga.substr(0, 10)), true, 5, 0}, {bytes_of(kGga.substr(10)), true, 6, 0}});
  const auto samples = decode_from(s, 1);
  ASSERT_EQ(samples.size(), 1U);
  EXPECT_EQ(samples[0].receive_stamp_ns, 6);  // stamped when the message completed
  EXPECT_TRUE(s.at_end());
  ByteChunk c;
  EXPECT_EQ(s.read(c, 0).code(), StatusCode::kUnavailable);
}

TEST(FileByteSource, ReadsALogInChunksWithoutReceiveTime) {
  const auto path = std::filesystem::temp_directory_path() / "cooptraj_gnss_file_source.log";
  {
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 50; ++i) out << kGga << kRmc;
  }
  FileByteSource s(path, 97);  // odd chunk size: sentences split across reads
  const auto samples = decode_from(s, 1000);
  EXPECT_EQ(samples.size(), 100U);
  EXPECT_FALSE(samples[0].has_receive_time);
  std::filesystem::remove(path);
  EXPECT_THROW(FileByteSource("/nonexistent/gnss.log"), IoError);
}

TEST(SerialByteSource, ReadsFromAPseudoTerminalConfiguredRaw8N1) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  const std::string slave = ptsname(master);
  SerialConfig config{slave, 460800};
  SerialByteSource serial(config, [] { return TimestampNs{42}; });
  termios tio{};
  ASSERT_EQ(tcgetattr(serial.fd(), &tio), 0);
  EXPECT_EQ(cfgetispeed(&tio), static_cast<speed_t>(B460800));
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB), 0U);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO), 0U);  // raw: no line discipline
  EXPECT_EQ(tio.c_iflag & (ICRNL | IXON), 0U);
  // Write the sentences in pieces through the master side, as a receiver would.
  const std::string data = "garbage" + kGga + kRmc;
  for (std::size_t i = 0; i < data.size(); i += 13) {
    ASSERT_GT(::write(master, data.data() + i, std::min<std::size_t>(13, data.size() - i)), 0);
  }
  const auto samples = decode_from(serial, 2);
  ASSERT_EQ(samples.size(), 2U);
  EXPECT_EQ(samples[1].message, "RMC");
  EXPECT_EQ(samples[1].receive_stamp_ns, 42);
  ::close(master);
}

TEST(SerialByteSource, RejectsUnsupportedBaudAndMissingDevice) {
  EXPECT_THROW(SerialByteSource(SerialConfig{"/dev/null", 12345}), ConfigError);
  EXPECT_THROW(SerialByteSource(SerialConfig{"/dev/does_not_exist_gnss", 115200}), IoError);
  EXPECT_THROW(SerialByteSource(SerialConfig{"/dev/null", 115200}), IoError);  // not a tty
  EXPECT_EQ(serial_speed_constant(115200), static_cast<unsigned>(B115200));
  EXPECT_EQ(serial_speed_constant(1), 0U);
}

TEST(UdpByteSource, ReceivesDatagramsFromALoopbackPeer) {
  UdpByteSource udp(UdpConfig{"127.0.0.1", 0, 1 << 16});
  ASSERT_NE(udp.port(), 0);
  const int peer = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(udp.port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  for (const std::string& d : {kGga, kRmc}) {
    ASSERT_EQ(::sendto(peer, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(d.size()));
  }
  const auto samples = decode_from(udp, 2);
  ASSERT_EQ(samples.size(), 2U);
  EXPECT_TRUE(samples[0].has_receive_time);
  EXPECT_GT(samples[0].receive_stamp_ns, 1'600'000'000LL * kNsPerSecond);
  ::close(peer);
  ByteChunk c;
  EXPECT_EQ(udp.read(c, kNsPerMs).code(), StatusCode::kUnavailable);  // timeout, no data
  EXPECT_THROW(UdpByteSource(UdpConfig{"not-an-ip", 0}), ConfigError);
}

TEST(TcpClientByteSource, ReadsAStreamSplitAcrossSendsUntilThePeerCloses) {
  const int server = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(server, 1), 0);
  socklen_t len = sizeof addr;
  getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
  const std::uint16_t port = ntohs(addr.sin_port);
  std::thread peer([server] {
    const int c = ::accept(server, nullptr, nullptr);
    const std::string data = kGga + kRmc + kGga;
    for (std::size_t i = 0; i < data.size(); i += 50) {
      (void)::send(c, data.data() + i, std::min<std::size_t>(50, data.size() - i), 0);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ::close(c);
  });
  TcpClientByteSource tcp(TcpClientConfig{"127.0.0.1", port, kNsPerSecond});
  auto samples = decode_from(tcp, 3);
  peer.join();
  ::close(server);
  EXPECT_EQ(samples.size(), 3U);
  ByteChunk c;
  for (int i = 0; i < 10 && !tcp.at_end(); ++i) (void)tcp.read(c, 10 * kNsPerMs);
  EXPECT_TRUE(tcp.at_end());
}

TEST(TcpClientByteSource, RefusedConnectionNamesTheAddress) {
  // Bind a port, then close it, so nothing listens there.
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len);
  const std::uint16_t port = ntohs(addr.sin_port);
  ::close(s);
  try {
    TcpClientByteSource tcp(TcpClientConfig{"127.0.0.1", port, kNsPerSecond});
    FAIL() << "connected";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(port)), std::string::npos) << e.what();
  }
}

TEST(TcpReassembler, OrdersSegmentsDropsDuplicatesAndSurvivesWrapAround) {
  TcpReassembler r;
  std::vector<std::uint8_t> out;
  const std::uint32_t isn = 0xFFFFFFF0U;  // wraps after 16 bytes
  auto seg = [](const std::string& s) { return std::vector<std::uint8_t>(s.begin(), s.end()); };
  r.add(isn, seg("0123456789"), out);
  r.add(isn + 20, seg("KLMNOPQRST"), out);  // ahead of a gap
  r.add(isn + 5, seg("56789ABCDE"), out);   // overlaps 5 bytes already seen
  r.add(isn + 15, seg("FGHIJ"), out);       // fills the gap across the wrap
  r.add(isn, seg("0123"), out);             // retransmission
  EXPECT_EQ(std::string(out.begin(), out.end()), "0123456789ABCDEFGHIJKLMNOPQRST");
  EXPECT_EQ(r.stats().duplicate_bytes, 9U);
  EXPECT_EQ(r.stats().out_of_order, 1U);
  EXPECT_EQ(r.stats().gaps, 0U);
}

TEST(TcpReassembler, SkipsAGapThatNeverFills) {
  TcpReassembler r(2);
  std::vector<std::uint8_t> out;
  const std::vector<std::uint8_t> a = {'a'}, b = {'b'}, c = {'c'};
  r.add(100, a, out);
  r.add(110, b, out);
  r.add(111, c, out);
  EXPECT_EQ(out.size(), 1U);
  r.add(120, a, out);  // third held segment: give up on bytes 101..109
  EXPECT_EQ(std::string(out.begin(), out.end()), "abc");
  EXPECT_EQ(r.stats().gaps, 1U);
  EXPECT_EQ(r.stats().gap_bytes, 9U);
  r.flush(out);
  EXPECT_EQ(std::string(out.begin(), out.end()), "abca");
}

}  // namespace
}  // namespace cooptraj::gnss_io
