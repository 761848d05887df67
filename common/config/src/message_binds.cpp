#include "cooptraj/config/message_binds.hpp"

namespace cooptraj {

void bind(config::Node& node, Pose3D& pose) {
  node.optional("x", pose.x);
  node.optional("y", pose.y);
  node.optional("z", pose.z);
  node.optional("roll", pose.roll);
  node.optional("pitch", pose.pitch);
  node.optional("yaw", pose.yaw);
}

}  // namespace cooptraj
