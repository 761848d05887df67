#!/usr/bin/env python3
"""Writes the vertical slice's scripted drives (slice/cav1.csv, slice/cav2.csv).

A straight three-lane road heading ENU yaw 0.3 rad from the default origin
(34.0689 N, 118.4452 W); CAV1 and CAV2 (40 m behind, same lane) at 25 m/s among
six surrounding vehicles; each CAV reports the vehicles within 70 m of its
LiDAR as boxes in the LiDAR frame, with a little seeded noise. 10 s at 10 Hz.
The full simulator (later) replaces this; the files are committed so the demo
needs no Python.
"""
import math
import pathlib
import random

LAT0, LON0 = 34.0689, -118.4452
R_EARTH = 6378137.0
HEADING = 0.3            # road direction, ENU yaw [rad]
LANE_W = 3.7
LIDAR_MOUNT = (1.0, 0.0, 1.8)
RANGE = 70.0
HZ, DURATION = 10, 10.0

# (name, lane, s0 [m], speed [m/s], length, width, height, class)
VEHICLES = [
    ("cav1", 1, 60.0, 25.0, 4.9, 1.9, 1.5, "car"),
    ("cav2", 1, 20.0, 25.0, 5.0, 2.0, 1.8, "car"),
    ("sv1", 0, 45.0, 27.0, 4.5, 1.8, 1.45, "car"),
    ("sv2", 2, 80.0, 23.0, 11.0, 2.5, 3.5, "truck"),
    ("sv3", 1, 100.0, 25.5, 4.7, 1.9, 1.6, "car"),
    ("sv4", 0, 0.0, 28.0, 5.2, 2.0, 1.9, "car"),
    ("sv5", 2, 30.0, 24.0, 4.4, 1.8, 1.5, "car"),
    ("sv6", 1, -10.0, 25.0, 4.6, 1.85, 1.5, "car"),
]


def enu(lane, s):
    d = (1 - lane) * LANE_W  # lane 0 is leftmost (d > 0 = left)
    e = s * math.cos(HEADING) - d * math.sin(HEADING)
    n = s * math.sin(HEADING) + d * math.cos(HEADING)
    return e, n


def geo(e, n):
    lat = LAT0 + math.degrees(n / R_EARTH)
    lon = LON0 + math.degrees(e / (R_EARTH * math.cos(math.radians(LAT0))))
    return lat, lon


def main():
    out_dir = pathlib.Path(__file__).parent / "slice"
    out_dir.mkdir(exist_ok=True)
    for agent in ("cav1", "cav2"):
        rng = random.Random(7 if agent == "cav1" else 11)
        me = next(v for v in VEHICLES if v[0] == agent)
        lines = [f"# scripted drive of {agent}, written by deploy/demo/make_slice_drive.py",
                 "# ego,t_s,lat_deg,lon_deg,alt_m,roll_rad,pitch_rad,yaw_rad,speed_mps,yaw_rate_rps",
                 "# box,t_s,x_m,y_m,z_m,length_m,width_m,height_m,yaw_rad,score,class,points"]
        for k in range(int(DURATION * HZ)):
            t = k / HZ
            e, n = enu(me[1], me[2] + me[3] * t)
            lat, lon = geo(e, n)
            lines.append(f"ego,{t:.3f},{lat:.9f},{lon:.9f},100.000,0.0,0.0,{HEADING:.6f},{me[3]:.3f},0.0")
            # LiDAR position in ENU
            le = e + LIDAR_MOUNT[0] * math.cos(HEADING)
            ln = n + LIDAR_MOUNT[0] * math.sin(HEADING)
            for v in VEHICLES:
                if v[0] == agent:
                    continue
                ve, vn = enu(v[1], v[2] + v[3] * t)
                dx, dy = ve - le, vn - ln
                if math.hypot(dx, dy) > RANGE:
                    continue
                x = math.cos(HEADING) * dx + math.sin(HEADING) * dy + rng.gauss(0, 0.05)
                y = -math.sin(HEADING) * dx + math.cos(HEADING) * dy + rng.gauss(0, 0.05)
                z = v[6] / 2 - LIDAR_MOUNT[2]
                yaw = rng.gauss(0, 0.01)
                points = max(20, int(3000 / max(5.0, math.hypot(dx, dy))))
                score = min(0.99, 0.5 + points / 600)
                lines.append(f"box,{t:.3f},{x:.3f},{y:.3f},{z:.3f},{v[4]:.2f},{v[5]:.2f},{v[6]:.2f},"
                             f"{yaw:.4f},{score:.3f},{v[7]},{points}")
        (out_dir / f"{agent}.csv").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
