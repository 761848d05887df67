#include <gtest/gtest.h>

#include "cooptraj/gnss/checksum.hpp"

namespace cooptraj::gnss {
namespace {

TEST(NovatelCrc32, MatchesReflectedCrcWithZeroInitAndNoFinalXor) {
  // Reference: zlib CRC-32 run with an internal start of 0 and no final inversion.
  EXPECT_EQ(novatel_crc32(std::string_view("123456789")), 0x2DFD2D88U);
  EXPECT_EQ(novatel_crc32(std::string_view("")), 0U);
}

TEST(NovatelCrc32, MatchesARealReceiverAsciiLog) {
  // From gpgga-gprmc-bestpos.pcap (NovAtel receiver, 2017); the CRC covers the text between '#' and '*'.
  const std::string_view body =
      "BESTPOSA,ICOM1,0,80.0,FINESTEERING,1957,339804.750,00000800,7145,6938;SOL_COMPUTED,SINGLE,"
      "29.44387747069,-98.61473389841,255.7484,-26.0000,WGS84,2.1423,2.2259,4.1807,\"\",0.000,0.000,8,8,8,0,0,02,00,01";
  EXPECT_EQ(novatel_crc32(body), 0xb52aef0cU);
}

TEST(NmeaChecksum, MatchesRealSentences) {
  EXPECT_EQ(nmea_checksum("GPGGA,222306.75,2926.6326,N,09836.8840,W,1,08,1.2,255.75,M,-26.00,M,,"), 0x57);
  EXPECT_EQ(nmea_checksum("GNRMC,132819.60,A,4134.49795459,N,09345.03431408,W,0.148,124.888,180320,11.5985,E,D"), 0x3F);
}

}  // namespace
}  // namespace cooptraj::gnss
