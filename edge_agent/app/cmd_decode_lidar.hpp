#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::edge {
/// The `decode-lidar` subcommand: Velodyne packets (pcap / pcapng, rosbag2
/// VelodyneScan) or ROS 1 PointCloud2 bags to one PCD per rotation.
app::SubcommandAction add_decode_lidar_command(CLI::App& parent);
}  // namespace cooptraj::edge
