#set inner.gain=0.25
enabled: true
port: 2368
offset_ns: -1500
scale: 1.5
rate_hz: 10
name: cav1
kind: rsu
file: maps/town.osm
mode: safe
period: 250ms
timeout: 2s
xyz: [1.0, -2.5, 0.75]
inners:
  left: {gain: 0.1, lanes: [1, 2, 3]}
  right: {label: "outer"}
list:
  - {gain: 1.0}
  - {lanes: []}
inner: {gain: 0.5, label: ~}
mount: {x: 1.2, y: 0.0, z: 1.8, roll: 0.0, pitch: 0.01, yaw: 0.0}
stamps: sensor_else_receive
