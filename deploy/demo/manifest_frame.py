#!/usr/bin/python3
"""Prints what every stage of a simulated drive needs from cooptraj-sim's manifest, one value per line:
the map frame's origin (latitude, longitude, altitude) and the RSU's surveyed pose (latitude, longitude,
altitude, heading; zeros without an RSU). Used by run-demo.sh and tools/sweep/run-sweep.sh.

    deploy/demo/manifest_frame.py SIM/manifest.yaml
"""
import sys

import yaml

manifest = yaml.safe_load(open(sys.argv[1]))
origin = manifest["map_frame"]["origin"]
print(origin["latitude_deg"], origin["longitude_deg"], origin["altitude_m"], sep="\n")
rsu = next((a for a in manifest["agents"] if a["kind"] == "rsu"), None)
pose = rsu["surveyed_pose"] if rsu else {"latitude_deg": 0, "longitude_deg": 0, "altitude_m": 0, "heading_deg": 0}
print(pose["latitude_deg"], pose["longitude_deg"], pose["altitude_m"], pose["heading_deg"], sep="\n")
