// dds::encode_cdr / decode_cdr: the offline CDR codec the batch mode reads
// recordings with (no participant).
#include <gtest/gtest.h>

#include "cooptraj/dds/dds.hpp"
#include "sample_messages.hpp"

namespace cooptraj {
namespace {

template <typename T>
class CdrCodec : public ::testing::Test {};
using Types = ::testing::Types<DetectionArray, EgoState, VehicleState, TrackArray, AgentStatus>;
TYPED_TEST_SUITE(CdrCodec, Types);

TYPED_TEST(CdrCodec, RoundTripsEveryField) {
  const TypeParam message = testing::sample<TypeParam>(7);
  const auto cdr = dds::encode_cdr(message);
  ASSERT_TRUE(cdr) << cdr.status().to_string();
  ASSERT_GE(cdr->size(), 4u);
  EXPECT_EQ((*cdr)[0], 0x00);  // encapsulation: CDR little endian
  EXPECT_EQ((*cdr)[1], 0x01);
  const auto back = dds::decode_cdr<TypeParam>(*cdr);
  ASSERT_TRUE(back) << back.status().to_string();
  EXPECT_EQ(dds::encode_cdr(*back).value(), *cdr);  // float32 fields already rounded: stable after one trip
  EXPECT_EQ(back->header, message.header);
}

TYPED_TEST(CdrCodec, TruncatedOrGarbageBytesAreAnErrorNotACrash) {
  const auto cdr = dds::encode_cdr(testing::sample<TypeParam>(3)).value();
  for (std::size_t n = 0; n + 1 < cdr.size(); ++n) {
    const auto r = dds::decode_cdr<TypeParam>(std::span(cdr.data(), n));
    EXPECT_FALSE(r) << "decoded from " << n << " of " << cdr.size() << " bytes";
  }
  std::vector<std::uint8_t> garbage(cdr.size(), 0xFF);
  garbage[0] = 0x00;
  garbage[1] = 0x01;
  EXPECT_FALSE(dds::decode_cdr<TypeParam>(garbage));
}

TEST(CdrCodecDetections, KeepsBoxesAndPose) {
  const DetectionArray m = testing::sample_detection_array(11);
  const auto back = dds::decode_cdr<DetectionArray>(dds::encode_cdr(m).value()).value();
  ASSERT_EQ(back.boxes.size(), m.boxes.size());
  for (std::size_t i = 0; i < m.boxes.size(); ++i) {
    EXPECT_NEAR(back.boxes[i].center_x, m.boxes[i].center_x, 1e-3);
    EXPECT_EQ(back.boxes[i].point_count, m.boxes[i].point_count);
    EXPECT_EQ(back.boxes[i].capture_offset_ns, m.boxes[i].capture_offset_ns);
  }
  EXPECT_NEAR(back.sensor_pose.x, m.sensor_pose.x, 1e-9);
}

}  // namespace
}  // namespace cooptraj
