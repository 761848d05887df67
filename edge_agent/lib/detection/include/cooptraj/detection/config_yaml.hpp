#pragma once
/// @file config_yaml.hpp
/// YAML bindings of the detector settings (for cooptraj::config::load_file).
/// Keys are the field names; enums are spelled
///   cluster.backend: grid | pcl_euclidean
///   box.heading: three_point | l_shape | min_area_rect
/// An unknown key is a ConfigError naming file, line and key.

#include "cooptraj/config/config.hpp"
#include "cooptraj/detection/detector_config.hpp"

namespace cooptraj::detection {

/// The unusable values of `config` by YAML key ("ground.sector_count"; see
/// config::Problem): the binding reports the first at its place in the file,
/// `validate` throws it for a config built in code.
[[nodiscard]] config::Problems problems(const DetectorConfig& config);

/// Binds RoiConfig.
void bind(config::Node& n, RoiConfig& c);
/// Binds GroundConfig.
void bind(config::Node& n, GroundConfig& c);
/// Binds ClusterConfig.
void bind(config::Node& n, ClusterConfig& c);
/// Binds one ClassSize.
void bind(config::Node& n, ClassSize& c);
/// Binds BoxFitConfig.
void bind(config::Node& n, BoxFitConfig& c);
/// Binds DetectorConfig (sections roi, ground, cluster, box; keep_unknown, min_score).
void bind(config::Node& n, DetectorConfig& c);

}  // namespace cooptraj::detection
