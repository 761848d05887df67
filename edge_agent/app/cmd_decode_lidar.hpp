#pragma once
#include "subcommand.hpp"

namespace cooptraj::edge {
/// The `decode-lidar` subcommand: Velodyne packets (pcap / pcapng, rosbag2
/// VelodyneScan) or ROS 1 PointCloud2 bags to one PCD per rotation.
SubcommandAction add_decode_lidar_command(CLI::App& parent);
}  // namespace cooptraj::edge
