#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::edge {
/// The `detect` subcommand: runs the LiDAR detector offline on a recording
/// (pcap / pcapng of Velodyne packets, rosbag2 VelodyneScan, ROS 1
/// PointCloud2 bag, a PCD or KITTI .bin file = one frame, or a folder of them)
/// and writes one CSV row per box.
app::SubcommandAction add_detect_command(CLI::App& parent);
}  // namespace cooptraj::edge
