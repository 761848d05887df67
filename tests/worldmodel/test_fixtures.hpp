#pragma once
// Small Lanelet2 maps written as OSM text, for the world-model tests.
// Nodes use local_x/local_y without mgrs_code, so map coordinates are exactly
// the numbers drawn in each test's ASCII art.

#include <fstream>
#include <iomanip>
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cooptraj/worldmodel/osm.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::worldmodel::testing {

/// Builds an OSM document element by element.
class OsmText {
 public:
  using Tags = std::vector<std::pair<std::string, std::string>>;
  OsmText& node(Id id, double x, double y) {
    body_ << std::setprecision(17) << "  <node id=\"" << id << "\" lat=\"0\" lon=\"0\">\n    <tag k=\"local_x\" v=\"" << x
          << "\"/>\n    <tag k=\"local_y\" v=\"" << y << "\"/>\n  </node>\n";
    return *this;
  }
  OsmText& way(Id id, std::initializer_list<Id> nodes, const Tags& tags = {{"type", "line_thin"}, {"subtype", "dashed"}}) {
    body_ << "  <way id=\"" << id << "\">\n";
    for (const Id n : nodes) body_ << "    <nd ref=\"" << n << "\"/>\n";
    write_tags(tags);
    body_ << "  </way>\n";
    return *this;
  }
  OsmText& lanelet(Id id, Id left, Id right, const Tags& tags = {{"subtype", "road"}}) {
    body_ << "  <relation id=\"" << id << "\">\n    <member type=\"way\" role=\"left\" ref=\"" << left
          << "\"/>\n    <member type=\"way\" role=\"right\" ref=\"" << right << "\"/>\n";
    body_ << "    <tag k=\"type\" v=\"lanelet\"/>\n";
    write_tags(tags);
    body_ << "  </relation>\n";
    return *this;
  }
  OsmText& raw(const std::string& text) {
    body_ << text;
    return *this;
  }
  [[nodiscard]] std::string str() const {
    return "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n" + body_.str() + "</osm>\n";
  }

 private:
  void write_tags(const Tags& tags) {
    for (const auto& [k, v] : tags) body_ << "    <tag k=\"" << k << "\" v=\"" << v << "\"/>\n";
  }
  std::ostringstream body_;
};

/// Loads OSM text strictly into a world model.
inline WorldModel model_of(const std::string& text, const WorldModelConfig& config = {}) {
  return WorldModel(load_osm(std::string_view(text)).map, config);
}

/// Index of a lanelet id (the test fails loudly through .at() when absent).
inline std::size_t index_of(const WorldModel& model, Id id) { return model.map().lanelet_index(id).value(); }

/// Contents of a shared data file, or empty when it is absent.
inline std::string read_shared(const std::string& relative) {
  std::ifstream in(std::string(COOPTRAJ_SHARED_DATA_DIR) + "/" + relative, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace cooptraj::worldmodel::testing
