#include "cooptraj/worldmodel/lanelet_map.hpp"

namespace cooptraj::worldmodel {

const std::string* find_attribute(const AttributeList& attributes, std::string_view key) {
  for (const Attribute& a : attributes) {
    if (a.key == key) return &a.value;
  }
  return nullptr;
}

std::string attribute_or(const AttributeList& attributes, std::string_view key, std::string_view fallback) {
  const std::string* value = find_attribute(attributes, key);
  return value != nullptr ? *value : std::string(fallback);
}

namespace {
std::optional<std::size_t> lookup(const std::unordered_map<Id, std::size_t>& table, Id id) {
  const auto it = table.find(id);
  if (it == table.end()) return std::nullopt;
  return it->second;
}
}  // namespace

std::optional<std::size_t> LaneletMap::point_index(Id id) const { return lookup(point_by_id_, id); }
std::optional<std::size_t> LaneletMap::line_string_index(Id id) const { return lookup(line_string_by_id_, id); }
std::optional<std::size_t> LaneletMap::lanelet_index(Id id) const { return lookup(lanelet_by_id_, id); }

void LaneletMap::rebuild_index() {
  point_by_id_.clear();
  line_string_by_id_.clear();
  lanelet_by_id_.clear();
  point_by_id_.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) point_by_id_.emplace(points[i].id, i);
  for (std::size_t i = 0; i < line_strings.size(); ++i) line_string_by_id_.emplace(line_strings[i].id, i);
  for (std::size_t i = 0; i < lanelets.size(); ++i) lanelet_by_id_.emplace(lanelets[i].id, i);
}

}  // namespace cooptraj::worldmodel
