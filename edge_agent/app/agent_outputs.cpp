// Where the sensor agent's messages go (see agent_outputs.hpp).

#include "agent_outputs.hpp"

#include <algorithm>
#include <mutex>

#include <spdlog/fmt/fmt.h>

#include "cooptraj/dds/dds.hpp"

namespace cooptraj::edge {

namespace {

dds::QosProfile qos(const std::string& name) { return dds::parse_qos_profile(name); }

/// The agent's DDS writers (created after every source opened).
class DdsAgentOutput final : public AgentOutput {
 public:
  explicit DdsAgentOutput(const EdgeAgentConfig& config)
      : participant_(
            dds::Participant::create(app::participant_config(config.dds, "edge_agent/" + config.agent.id))),
        detections_(*participant_, config.sensors.topics.detections, qos(config.sensors.qos.detections)),
        ego_(*participant_, config.sensors.topics.ego_state, qos(config.sensors.qos.ego_state)),
        vehicle_(*participant_, config.sensors.topics.vehicle_state, qos(config.sensors.qos.vehicle_state)),
        status_(*participant_, config.sensors.topics.agent_status, qos(config.sensors.qos.agent_status)) {
    if (config.sensors.camera_enabled) {
      image_ = std::make_unique<dds::Publisher<CompressedImage>>(*participant_, config.sensors.topics.camera_image,
                                                                 qos(config.sensors.qos.camera_image));
    }
  }
  Status detections(const DetectionArray& m, TimestampNs stamp_ns) override { return detections_.publish(m, stamp_ns); }
  Status ego_state(const EgoState& m, TimestampNs stamp_ns) override { return ego_.publish(m, stamp_ns); }
  Status vehicle_state(const VehicleState& m, TimestampNs stamp_ns) override { return vehicle_.publish(m, stamp_ns); }
  Status status(const AgentStatus& m, TimestampNs stamp_ns) override { return status_.publish(m, stamp_ns); }
  Status image(const CompressedImage& m, TimestampNs stamp_ns) override {
    return image_ ? image_->publish(m, stamp_ns) : Status::ok();
  }
  [[nodiscard]] std::size_t matched_readers() const override {
    return static_cast<std::size_t>(std::max(0, detections_.matched_readers()));
  }
  [[nodiscard]] std::string describe() const override {
    return fmt::format("{} domain {}", dds::to_string(participant_->vendor()), participant_->domain_id());
  }

 private:
  std::unique_ptr<dds::Participant> participant_;
  dds::Publisher<DetectionArray> detections_;
  dds::Publisher<EgoState> ego_;
  dds::Publisher<VehicleState> vehicle_;
  dds::Publisher<AgentStatus> status_;
  std::unique_ptr<dds::Publisher<CompressedImage>> image_;  ///< with a camera section
};

}  // namespace

std::unique_ptr<AgentOutput> make_dds_output(const EdgeAgentConfig& config) {
  return std::make_unique<DdsAgentOutput>(config);
}

}  // namespace cooptraj::edge
