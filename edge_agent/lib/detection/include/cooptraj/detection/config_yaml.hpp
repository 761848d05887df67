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
/// The unusable values of one section by its own keys ("sector_count"):
/// `problems(const DetectorConfig&)` holds them under the section's key
/// ("ground.sector_count") with the rules that span sections; the stages'
/// constructors (GroundSegmenter, GridClusterer, BoxFitter) throw them.
[[nodiscard]] config::Problems problems(const RoiConfig& config);
[[nodiscard]] config::Problems problems(const GroundConfig& config);
[[nodiscard]] config::Problems problems(const ClusterConfig& config);
[[nodiscard]] config::Problems problems(const ClassSize& config);
[[nodiscard]] config::Problems problems(const BoxFitConfig& config);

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
