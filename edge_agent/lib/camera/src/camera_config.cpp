#include "cooptraj/camera/camera.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/config/message_binds.hpp"

namespace cooptraj::camera {

void bind(config::Node& node, CameraConfig& config) {
  node.optional("source", config.source);
  node.optional("frame_id", config.frame_id);
  node.optional("width", config.width, config::at_least(0));
  node.optional("height", config.height, config::at_least(0));
  node.optional("fps", config.fps, config::at_least(0.0));
  node.optional("fourcc", config.fourcc);
  node.optional("stamp_source", config.stamp_source, kStampSourceNames);
  node.optional("file_start_ns", config.file_start_ns, config::at_least(TimestampNs{0}));
  node.optional("file_realtime", config.file_realtime);
  node.optional("jpeg", config.jpeg);
  node.optional("jpeg_quality", config.jpeg_quality, config::Range{1, 100});
  node.optional("record_path", config.record_path);
  node.optional("record_fourcc", config.record_fourcc);
  node.optional("record_fps", config.record_fps, config::at_least(0.0));
}

}  // namespace cooptraj::camera
