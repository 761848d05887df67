// libFuzzer harness: arbitrary bytes as a pcap / pcapng file through
// PcapReader (from a per-process temp file: the reader takes paths only; on
// tmpfs where there is one: a disk file per run is 15x slower), every TCP
// payload into the GNSS TCP reassembler, and the same bytes as one link-layer
// frame of each supported link type (parse_frame).
// IoError at open and a status on a damaged record are the documented
// answers; every packet handed out must fit in the captured frame.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cooptraj/capture/pcap_reader.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/gnss_io/tcp_reassembler.hpp"
#include "cooptraj/log/logging.hpp"

namespace {
void fail(const char* what) {
  std::fprintf(stderr, "fuzz_pcap invariant broken: %s\n", what);
  std::abort();
}

const std::filesystem::path& temp_file() {
  static const std::filesystem::path path =
      (std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path()) /
      ("cooptraj_fuzz_pcap." + std::to_string(::getpid()) + ".pcap");
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::capture;
  for (const int link_type : {1, 113, 276, 101, 12, 228, 0}) {
    CaptureStats stats;
    const auto packet = parse_frame(link_type, data, size, 0, stats);
    if (packet && packet->payload.size() > size) fail("payload larger than the frame");
  }
  {
    std::ofstream out(temp_file(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    PcapReader reader(temp_file());
    cooptraj::gnss_io::TcpReassembler tcp(8);
    std::vector<std::uint8_t> stream;
    std::uint64_t packets = 0;
    while (auto packet = reader.next()) {
      ++packets;
      if (packet->payload.size() > size) fail("payload larger than the file");
      if (packet->transport == Transport::kTcp) tcp.add(packet->tcp_sequence, packet->payload, stream);
    }
    tcp.flush(stream);
    const CaptureStats& s = reader.stats();
    if (s.udp + s.tcp < packets) fail("more packets than UDP + TCP counted");
    if (packets > s.frames) fail("more packets than frames");
    if (!reader.status() && reader.status().message().empty()) fail("read error without a message");
  } catch (const cooptraj::IoError&) {
  }
  return 0;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::atexit([] { std::filesystem::remove(temp_file()); });
  // Almost every input is damaged, and each new reader logs its first damaged record: a line per
  // run on stderr was most of the harness's time. The counts are checked, the lines are not.
  cooptraj::log::get("capture")->set_level(spdlog::level::err);
  return 0;
}
