// Foxglove messages of the live view and its browser page (see viz_scene.hpp).

#include "viz_scene.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace cooptraj::fusion::viz {

namespace {

using nlohmann::json;

json stamp(TimestampNs t) { return {{"sec", t / kNsPerSecond}, {"nsec", t % kNsPerSecond}}; }

json colour(double r, double g, double b, double a) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

/// A yaw-only pose.
json pose(double x, double y, double z, double yaw_rad) {
  return {{"position", {{"x", x}, {"y", y}, {"z", z}}},
          {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(0.5 * yaw_rad)}, {"w", std::cos(0.5 * yaw_rad)}}}};
}

json entity(const std::string& id, TimestampNs t) {
  return {{"timestamp", stamp(t)}, {"frame_id", "map"}, {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}}, {"frame_locked", false}, {"metadata", json::array()},
          {"arrows", json::array()}, {"cubes", json::array()}, {"spheres", json::array()},
          {"cylinders", json::array()}, {"lines", json::array()}, {"triangles", json::array()},
          {"texts", json::array()}, {"models", json::array()}};
}

/// Replaces everything published before on the channel.
json scene_replacing(TimestampNs t) {
  return {{"deletions", json::array({{{"timestamp", stamp(t)}, {"type", 1}, {"id", ""}}})}, {"entities", json::array()}};
}

const char* kSceneUpdateSchema = R"({"title":"foxglove.SceneUpdate","type":"object","properties":{
"deletions":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object"},"type":{"type":"integer"},"id":{"type":"string"}}}},
"entities":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},
"id":{"type":"string"},"lifetime":{"type":"object"},"frame_locked":{"type":"boolean"},"metadata":{"type":"array"},
"arrows":{"type":"array"},"cubes":{"type":"array"},"spheres":{"type":"array"},"cylinders":{"type":"array"},
"lines":{"type":"array"},"triangles":{"type":"array"},"texts":{"type":"array"},"models":{"type":"array"}}}}}})";

}  // namespace

std::vector<VizChannel> channels() {
  return {{kTracksChannel, "/tracks", "foxglove.SceneUpdate", kSceneUpdateSchema, false},
          {kDetectionsChannel, "/detections", "foxglove.SceneUpdate", kSceneUpdateSchema, false},
          {kMapChannel, "/map", "foxglove.SceneUpdate", kSceneUpdateSchema, true},
          {kAgentsChannel, "/agents", "foxglove.SceneUpdate", kSceneUpdateSchema, false},
          {kStatusChannel, "/status", "cooptraj.ServerStatus",
           R"({"title":"cooptraj.ServerStatus","type":"object","properties":{"live_agents":{"type":"integer"},)"
           R"("ticks":{"type":"integer"},"rows":{"type":"integer"},"agents":{"type":"object"}}})",
           true}};
}

std::string tracks_scene(const std::vector<output::OutputRow>& rows, TimestampNs stamp_ns) {
  json scene = scene_replacing(stamp_ns);
  for (const output::OutputRow& r : rows) {
    json e = entity("track/" + std::to_string(r.id), stamp_ns);
    const double yaw = r.heading_sv_m_deg * 0.017453292519943295;
    e["cubes"].push_back({{"pose", pose(r.pos_x_sv_m, r.pos_y_sv_m, r.pos_z_sv_m, yaw)},
                          {"size", {{"x", r.dim_x_sv}, {"y", r.dim_y_sv}, {"z", r.dim_z_sv}}},
                          {"color", colour(0.90, 0.16, 0.16, 0.85)}});
    e["texts"].push_back({{"pose", pose(r.pos_x_sv_m, r.pos_y_sv_m, r.pos_z_sv_m + r.dim_z_sv, 0.0)},
                          {"billboard", true}, {"font_size", 14.0}, {"scale_invariant", true},
                          {"color", colour(1, 1, 1, 1)}, {"text", std::to_string(r.id)}});
    e["metadata"].push_back({{"key", "speed_mps"}, {"value", std::to_string(r.speed_sv)}});
    if (r.lane_id_sv) e["metadata"].push_back({{"key", "lane"}, {"value", std::to_string(*r.lane_id_sv)}});
    scene["entities"].push_back(std::move(e));
  }
  return scene.dump();
}

std::string detections_scene(const std::vector<MapDetection>& boxes, TimestampNs stamp_ns) {
  json scene = scene_replacing(stamp_ns);
  for (const MapDetection& d : boxes) {
    json e = entity(d.agent_id + "/" + std::to_string(d.sequence_number) + "/" + std::to_string(d.box_index), stamp_ns);
    e["cubes"].push_back({{"pose", pose(d.box.center_x, d.box.center_y, d.box.center_z, d.box.yaw)},
                          {"size", {{"x", d.box.length}, {"y", d.box.width}, {"z", d.box.height}}},
                          {"color", colour(0.2, 0.6, 1.0, 0.35)}});
    e["metadata"].push_back({{"key", "agent"}, {"value", d.agent_id}});
    scene["entities"].push_back(std::move(e));
  }
  return scene.dump();
}

std::string agents_scene(const std::map<std::string, AgentPose>& agents, TimestampNs stamp_ns) {
  json scene = scene_replacing(stamp_ns);
  for (const auto& [id, p] : agents) {
    json e = entity("agent/" + id, stamp_ns);
    e["arrows"].push_back({{"pose", pose(p.x_m, p.y_m, p.z_m, p.yaw_rad)}, {"shaft_length", 3.0},
                           {"shaft_diameter", 0.4}, {"head_length", 1.5}, {"head_diameter", 1.2},
                           {"color", colour(0.25, 0.75, 1.0, 1.0)}});
    e["texts"].push_back({{"pose", pose(p.x_m, p.y_m, p.z_m + 3.0, 0.0)}, {"billboard", true}, {"font_size", 14.0},
                          {"scale_invariant", true}, {"color", colour(0.25, 0.75, 1.0, 1.0)}, {"text", id}});
    scene["entities"].push_back(std::move(e));
  }
  return scene.dump();
}

std::string map_scene(const worldmodel::LaneletMap& map, TimestampNs stamp_ns) {
  json scene = scene_replacing(stamp_ns);
  json e = entity("map", stamp_ns);
  for (const worldmodel::LineString& line : map.line_strings) {
    const std::string type = worldmodel::attribute_or(line.attributes, "type", "");
    const bool border = type == "road_border" || type == "curbstone" ||
                        worldmodel::attribute_or(line.attributes, "subtype", "") == "solid";
    json points = json::array();
    for (const std::size_t i : line.points) {
      points.push_back({{"x", map.points[i].x_m}, {"y", map.points[i].y_m}, {"z", map.points[i].z_m}});
    }
    e["lines"].push_back({{"type", 0}, {"pose", pose(0, 0, 0, 0)}, {"thickness", border ? 0.25 : 0.12},
                          {"scale_invariant", false}, {"points", std::move(points)},
                          {"color", border ? colour(0.85, 0.85, 0.85, 1) : colour(0.55, 0.55, 0.55, 1)},
                          {"colors", json::array()}, {"indices", json::array()}});
  }
  scene["entities"].push_back(std::move(e));
  return scene.dump();
}

const std::string& page_html() {
  static const std::string kPage = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>CoopTraj live</title>
<style>body{margin:0;background:#111;color:#ddd;font:13px sans-serif}#bar{position:fixed;top:0;left:0;padding:6px 10px;
background:rgba(0,0,0,.6)}canvas{display:block}</style></head><body>
<div id="bar">CoopTraj live view: <span id="state">connecting</span> &middot; tracks <span id="tracks">0</span></div>
<canvas id="c"></canvas>
<script>
// Foxglove WebSocket protocol v1 (JSON encoding): subscribe to /map and /tracks, draw them top-down.
const canvas = document.getElementById('c'), ctx = canvas.getContext('2d');
let lines = [], cubes = [], labels = [], agents = [], bounds = null, channelOf = {};
function resize() { canvas.width = innerWidth; canvas.height = innerHeight; draw(); }
addEventListener('resize', resize);
function scene(msg) {
  const out = {lines: [], cubes: [], labels: [], arrows: []};
  for (const e of msg.entities || []) {
    for (const l of e.lines || []) out.lines.push(l.points.map(p => [p.x, p.y]));
    for (const c of e.cubes || []) {
      const q = c.pose.orientation, yaw = 2 * Math.atan2(q.z, q.w);
      out.cubes.push({x: c.pose.position.x, y: c.pose.position.y, l: c.size.x, w: c.size.y, yaw: yaw});
    }
    for (const t of e.texts || []) out.labels.push({x: t.pose.position.x, y: t.pose.position.y, text: t.text});
    for (const a of e.arrows || []) {
      const q = a.pose.orientation;
      out.arrows.push({x: a.pose.position.x, y: a.pose.position.y, yaw: 2 * Math.atan2(q.z, q.w), id: e.id.replace('agent/', '')});
    }
  }
  return out;
}
function fit() {
  const pts = lines.flat().concat(cubes.map(c => [c.x, c.y]));
  if (!pts.length) return;
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const [x, y] of pts) { x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y); }
  bounds = {x0, y0, x1, y1};
}
function draw() {
  ctx.fillStyle = '#111'; ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (!bounds) return;
  const pad = 30, sx = (canvas.width - 2 * pad) / Math.max(1, bounds.x1 - bounds.x0),
        sy = (canvas.height - 2 * pad) / Math.max(1, bounds.y1 - bounds.y0), s = Math.min(sx, sy);
  const X = x => pad + (x - bounds.x0) * s, Y = y => canvas.height - pad - (y - bounds.y0) * s;
  ctx.strokeStyle = '#888'; ctx.lineWidth = 1;
  for (const l of lines) { ctx.beginPath(); l.forEach(([x, y], i) => i ? ctx.lineTo(X(x), Y(y)) : ctx.moveTo(X(x), Y(y))); ctx.stroke(); }
  ctx.fillStyle = 'rgb(230,40,40)';
  for (const c of cubes) {
    ctx.save(); ctx.translate(X(c.x), Y(c.y)); ctx.rotate(-c.yaw);
    const L = Math.max(6, c.l * s), W = Math.max(4, c.w * s); ctx.fillRect(-L / 2, -W / 2, L, W); ctx.restore();
  }
  ctx.fillStyle = 'rgb(64,190,255)';
  for (const a of agents) {
    ctx.save(); ctx.translate(X(a.x), Y(a.y)); ctx.rotate(-a.yaw);
    ctx.beginPath(); ctx.moveTo(9, 0); ctx.lineTo(-6, 5); ctx.lineTo(-6, -5); ctx.closePath(); ctx.fill(); ctx.restore();
    ctx.fillText(a.id, X(a.x) + 8, Y(a.y) + 14);
  }
  ctx.fillStyle = '#fff'; ctx.font = '11px sans-serif';
  for (const t of labels) ctx.fillText(t.text, X(t.x) + 6, Y(t.y) - 6);
}
const ws = new WebSocket('ws://' + location.host + '/', ['foxglove.websocket.v1']);
ws.binaryType = 'arraybuffer';
ws.onopen = () => { document.getElementById('state').textContent = 'connected'; };
ws.onclose = () => { document.getElementById('state').textContent = 'disconnected'; };
ws.onmessage = ev => {
  if (typeof ev.data === 'string') {
    const m = JSON.parse(ev.data);
    if (m.op === 'advertise') {
      const subs = [];
      for (const c of m.channels) if (c.topic === '/map' || c.topic === '/tracks' || c.topic === '/agents') { channelOf[c.id] = c.topic; subs.push({id: c.id, channelId: c.id}); }
      ws.send(JSON.stringify({op: 'subscribe', subscriptions: subs}));
    }
    return;
  }
  const v = new DataView(ev.data);
  if (v.getUint8(0) !== 1) return;
  const topic = channelOf[v.getUint32(1, true)];
  const msg = JSON.parse(new TextDecoder().decode(new Uint8Array(ev.data, 13)));
  const s = scene(msg);
  if (topic === '/map') { lines = s.lines; fit(); }
  if (topic === '/agents') agents = s.arrows;
  if (topic === '/tracks') { cubes = s.cubes; labels = s.labels; document.getElementById('tracks').textContent = cubes.length; if (!bounds) fit(); }
  draw();
};
resize();
</script></body></html>
)HTML";
  return kPage;
}

}  // namespace cooptraj::fusion::viz
