#!/usr/bin/env python3
"""Tests of deploy/demo/make_report.py on tiny synthetic demo folders (standard library only).

Builds, in a temporary folder, a 12 s drive on a two-lane straight road (map.osm with lat/lon nodes,
manifest.yaml, truth_vehicles.csv, truth_agents.csv, clutter.csv), a fused table with noise, one ID
switch and an off-road false positive, its "post-processed" version with a merged, gap-filled track,
detections.csv and the eval / summary JSON files; then runs the report and checks its content. Also
checks that missing or malformed inputs only cost their own sections.

Usage: test_make_report.py [path/to/make_report.py]   (default: ../../deploy/demo/make_report.py)
Exit status 0 when every check passed.
"""

import csv
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
from html.parser import HTMLParser

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.abspath(os.path.join(HERE, "..", "..", "deploy", "demo", "make_report.py"))

LAT0, LON0, ALT0 = 34.0689, -118.4452, 100.0
T0 = 1780333200.0
TICK = 0.1
LANE_W = 3.7
HEADING = math.radians(20.0)  # the road runs 20 deg north of east


def road_point(s, d):
    """Map-frame point at downtrack s, crosstrack d (positive right) of the road reference line."""
    c, sn = math.cos(HEADING), math.sin(HEADING)
    return s * c + d * sn, s * sn - d * c


def latlon(x, y):
    """Inverse of a local tangent plane at the origin (spherical, accurate to mm over 400 m)."""
    r = 6378137.0
    return LAT0 + math.degrees(y / r), LON0 + math.degrees(x / (r * math.cos(math.radians(LAT0))))


def write_map(path):
    """Two lanes, 400 m, split into two lanelets per lane: bounds at d = 0, 3.7, 7.4."""
    nid = [1000]
    nodes, ways, rels = [], [], []

    def node(s, d):
        nid[0] += 1
        lat, lon = latlon(*road_point(s, d))
        nodes.append(f'  <node id="{nid[0]}" lat="{lat:.11f}" lon="{lon:.11f}"><tag k="ele" v="100.0"/></node>')
        return nid[0]

    wid = [5000]

    def way(s0, s1, d, dashed):
        wid[0] += 1
        refs = [node(s0 + (s1 - s0) * k / 4, d) for k in range(5)]
        nd = "".join(f'<nd ref="{r}"/>' for r in refs)
        sub = "dashed" if dashed else "solid"
        ways.append(f'  <way id="{wid[0]}">{nd}<tag k="type" v="line_thin"/><tag k="subtype" v="{sub}"/></way>')
        return wid[0]

    rid = 9000
    for s0, s1 in ((0, 200), (200, 400)):
        b = [way(s0, s1, 0.0, False), way(s0, s1, LANE_W, True), way(s0, s1, 2 * LANE_W, False)]
        for lane in range(2):
            rid += 1
            rels.append(f'  <relation id="{rid}"><member type="way" role="left" ref="{b[lane]}"/>'
                        f'<member type="way" role="right" ref="{b[lane + 1]}"/><tag k="type" v="lanelet"/>'
                        f'<tag k="subtype" v="highway"/></relation>')
    with open(path, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n<osm version="0.6" generator="test">\n')
        f.write("\n".join(nodes + ways + rels) + "\n</osm>\n")


MANIFEST = f"""# test manifest
scenario: tiny
seed: 3
duration_s: 12
start_time_s: {T0:.6f}
map_frame:
  kind: local_enu
  origin:
    latitude_deg: {LAT0}
    longitude_deg: {LON0}
    altitude_m: {ALT0}
map: map.osm
truth:
  vehicles: truth_vehicles.csv
  tick_s: 0.1
agents:
  - id: cav1
    kind: cav
    vehicle_id: 1
    clock_offset_s: 0.003
    lidar:
      model: vlp32c
    gnss: {{format: ins_csv, rate_hz: 100}}
  - id: cav2
    kind: cav
    vehicle_id: 2
    clock_offset_s: -0.004
  - id: rsu
    kind: rsu
    clock_offset_s: 0.0015
stats:
  vehicles: 5
  truth_rows: 600
"""

TRACK_COLS = ("ID,Time,distance_sv,pos_x_sv_f,pos_y_sv_f,pos_x_sv_m,pos_y_sv_m,heading_sv_m,dim_x_sv,dim_y_sv,"
              "dim_z_sv,speed_sv,acc_sv,closest_distance_longitudinal,closest_distance_lateral,lanelet_id_sv,"
              "lane_id_sv,total_lanes,pos_z_sv_m,vel_x_sv_m,vel_y_sv_m,yaw_rate_sv,class,score,status,"
              "observed_by").split(",")


def build_demo(root, seed=5):
    """A complete tiny demo output folder under root; returns facts the tests check against."""
    rng = random.Random(seed)
    sim = os.path.join(root, "sim")
    ev = os.path.join(root, "eval")
    os.makedirs(sim)
    os.makedirs(ev)
    write_map(os.path.join(sim, "map.osm"))
    with open(os.path.join(sim, "manifest.yaml"), "w") as f:
        f.write(MANIFEST)
    # Vehicles: 1 = CAV1 (lane 1, s from 60), 2 = CAV2 40 m behind, 3..5 others in lane 2.
    vehicles = {1: (60.0, 1, 20.0), 2: (20.0, 1, 20.0), 3: (10.0, 2, 22.0), 4: (70.0, 2, 18.0), 5: (30.0, 2, 24.0)}
    truth, agents = [], []
    n_ticks = 120
    for k in range(n_ticks):
        t = T0 + k * TICK
        for vid, (s0, lane, v) in vehicles.items():
            s = s0 + v * k * TICK
            d = (lane - 0.5) * LANE_W
            x, y = road_point(s, d)
            vis = {1: "cav2:80", 2: "cav1:60", 3: "rsu:30;cav1:25", 4: "cav1:40", 5: "cav2:22" if k < 60 else "rsu:21"}
            agent = {1: "cav1", 2: "cav2"}.get(vid, "")
            lanelet = 9001 + (lane - 1) + (2 if s >= 200 else 0)
            truth.append([vid, f"{t:.6f}", f"{x:.3f}", f"{y:.3f}", "0.5", f"{math.degrees(HEADING):.3f}", f"{v:.3f}",
                          "0", "4.7", "1.85", "1.45", lanelet, lane, 2, f"{s:.3f}", "0.000", vis[vid], "car", agent])
            if agent:
                rx, ry = road_point(s - 1.4, d)  # rear axle 1.4 m behind the centre
                agents.append([agent, f"{t:.6f}", f"{rx:.3f}", f"{ry:.3f}", "0.4", "0", "0",
                               f"{math.degrees(HEADING):.3f}", f"{v:.3f}", "0.003"])
        rx, ry = road_point(150.0, -12.0)
        agents.append(["rsu", f"{t:.6f}", f"{rx:.3f}", f"{ry:.3f}", "5", "0", "0", "20", "0", "0.0015"])
    with open(os.path.join(sim, "truth_vehicles.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow("id,time,x_m,y_m,z_m,heading_deg,speed,acc,length,width,height,lanelet_id,lane_id,total_lanes,"
                   "s,d,visible_by,class,agent".split(","))
        w.writerows(truth)
    with open(os.path.join(sim, "truth_agents.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow("agent,time,x_m,y_m,z_m,roll_deg,pitch_deg,heading_deg,speed,clock_offset_s".split(","))
        w.writerows(agents)
    tree = road_point(100.0, -20.0)
    with open(os.path.join(sim, "clutter.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow("id,kind,x_m,y_m,z_m,heading_deg,length,width,height".split(","))
        w.writerow([1000000, "tree", f"{tree[0]:.3f}", f"{tree[1]:.3f}", 0, 0, 2, 2, 6])
        w.writerow([1000001, "building", *map(lambda v: f"{v:.3f}", road_point(250.0, 30.0)), 0, 20, 15, 10, 8])

    # Fused table: vehicles 2..5 tracked (CAV1 is the reference); vehicle 3 switches ID 3 -> 13 at 5 s with
    # a 1 s gap; a clutter false positive (ID 20) off the road; an outlier on CAV2 at 6 s.
    fused, refined = [], []
    cav1_pos = {round((float(a[1]) - T0) / TICK): (float(a[2]), float(a[3])) for a in agents if a[0] == "cav1"}
    max_before = 0.0
    for k in range(n_ticks):
        t = T0 + k * TICK
        for vid in (2, 3, 4, 5):
            if vid == 3 and 50 <= k < 60:
                continue
            s0, lane, v = vehicles[vid]
            s = s0 + v * k * TICK
            d = (lane - 0.5) * LANE_W
            x, y = road_point(s, d)
            ex, ey = rng.gauss(0, 0.15), rng.gauss(0, 0.15)
            if vid == 2 and k == 60:
                ex += 1.5
            tid = 13 if vid == 3 and k >= 60 else vid
            cx, cy = cav1_pos[k]
            dist_true = math.hypot(x - cx, y - cy)
            dist = math.hypot(x + ex - cx, y + ey - cy)
            if vid == 2:
                max_before = max(max_before, abs(dist - dist_true))
            lanelet = 9001 + (lane - 1) + (2 if s >= 200 else 0)
            obs = {2: "cav1", 3: "rsu|cav1", 4: "cav1", 5: "cav2" if k < 60 else "rsu"}[vid]
            base = [tid, f"{t:.9f}", f"{dist:.3f}", f"{s + ex:.3f}", f"{d:.3f}", f"{x + ex:.3f}", f"{y + ey:.3f}",
                    f"{math.degrees(HEADING):.3f}", "4.7", "1.85", "1.45", f"{v:.3f}", "0", "", "", lanelet, lane, 2,
                    "0.5", "", "", "0", "car", "0.9", "confirmed", obs]
            fused.append(base)
            ref = list(base)
            ref[2] = f"{dist_true + 0.02:.3f}"
            ref[5], ref[6] = f"{x + 0.02:.3f}", f"{y:.3f}"
            ref[0] = 3 if tid == 13 else tid
            merged = str(tid) if vid == 3 else ""
            refined.append(ref + ["0", "0", merged])
        if k == 54:  # the gap filled by post-processing (rows 50..59 of vehicle 3)
            for kk in range(50, 60):
                s = vehicles[3][0] + vehicles[3][2] * kk * TICK
                x, y = road_point(s, 1.5 * LANE_W)
                refined.append([3, f"{T0 + kk * TICK:.9f}", "", f"{s:.3f}", "0", f"{x:.3f}", f"{y:.3f}",
                                f"{math.degrees(HEADING):.3f}", "4.7", "1.85", "1.45", "22", "0", "", "", 9002, 2, 2,
                                "0.5", "", "", "0", "car", "0.9", "confirmed", "", "0", "1", ""])
        if 20 <= k < 30:
            fused.append([20, f"{t:.9f}", "", "", "", f"{tree[0]:.3f}", f"{tree[1]:.3f}", "0", "2", "2", "2", "0",
                          "0", "", "", "", "", "", "0.5", "", "", "0", "unknown", "0.3", "confirmed", "cav1"])
    fused.sort(key=lambda r: float(r[1]))
    refined.sort(key=lambda r: float(r[1]))
    with open(os.path.join(root, "tracks.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(TRACK_COLS)
        w.writerows(fused)
    with open(os.path.join(root, "tracks_refined.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(TRACK_COLS + ["outlier_replaced", "reconstructed", "merged_from"])
        w.writerows(refined)
    with open(os.path.join(root, "detections.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow("time_s,agent_id,sequence,box,x_m,y_m,z_m,length_m,width_m,height_m,heading_deg,score,class,"
                   "points".split(","))
        for k in range(0, n_ticks, 5):
            w.writerow([f"{T0 + k * TICK:.9f}", "cav1", k, 0, f"{tree[0]:.3f}", f"{tree[1]:.3f}", 1, 1, 1, 2, 0, 0.3,
                        "unknown", 30])
            x, y = road_point(10 + 22 * k * TICK, 1.5 * LANE_W)
            w.writerow([f"{T0 + k * TICK:.9f}", "rsu", k, 1, f"{x:.3f}", f"{y:.3f}", 1, 4.7, 1.85, 1.45, 20, 0.9,
                        "car", 120])
    metrics = {"recall": 0.9, "precision": 0.95, "MOTA": 0.85, "MOTP": 0.12, "HOTA": 0.7, "IDF1": 0.8,
               "id_switches": 1, "fragmentations": 1, "GT": 480, "FP": 10, "FN": 48,
               "errors": {"position_rmse_m": 0.21}, "config": {"gate_m": 2.0}}
    with open(os.path.join(ev, "fused.json"), "w") as f:
        json.dump(metrics, f)
    metrics = dict(metrics, id_switches=0, HOTA=0.8, errors={"position_rmse_m": 0.05})
    with open(os.path.join(ev, "refined.json"), "w") as f:
        json.dump(metrics, f)
    for agent, rec in (("cav1", 0.97), ("cav2", 0.96), ("rsu", 0.5)):
        with open(os.path.join(ev, f"detection_{agent}.json"), "w") as f:
            json.dump({"agent": agent, "min_points": 20,
                       "overall": {"from_m": 0, "to_m": 60, "recall": rec, "precision": 0.7, "truth": 100,
                                   "false_positives": 30, "median_centre_error_m": 0.1},
                       "bins": [{"from_m": 0, "to_m": 20, "recall": rec, "precision": 0.7, "truth": 50,
                                 "median_centre_error_m": 0.05}]}, f)
    for agent, (rec, mota) in (("cav1", (0.61, 0.55)), ("cav2", (0.52, 0.47)), ("rsu", (0.33, 0.31))):
        with open(os.path.join(ev, f"single_{agent}.json"), "w") as f:
            json.dump(dict(metrics, recall=rec, MOTA=mota), f)
    with open(os.path.join(ev, "offline.json"), "w") as f:
        json.dump(dict(metrics, MOTA=0.862), f)
    with open(os.path.join(ev, "offline_vs_live.json"), "w") as f:
        json.dump({"max_distance_m": 1.0, "rows_a": 480, "rows_b": 482, "tracks_a": 6, "tracks_b": 6, "instants_a": 120,
                   "instants_b": 120, "instants_common": 120, "paired": 470, "fraction_a_paired": 0.979,
                   "fraction_b_paired": 0.975, "position_diff_p50_m": 0.004, "position_diff_p95_m": 0.21,
                   "position_diff_max_m": 0.9, "speed_diff_p95_mps": 0.3, "id_changes": 1}, f)
    with open(os.path.join(ev, "postprocess.json"), "w") as f:
        json.dump({"input_rows": len(fused), "output_rows": len(refined), "input_tracks": 6, "output_tracks": 5,
                   "reconstructed_rows": 10, "outliers": {"rows_flagged": 1, "map": 1, "frenet": 0},
                   "linking": {"candidates": 2, "links": [{"old_id": 3, "new_id": 13, "gap_s": 1.1, "filled_rows": 10,
                                                            "theta": 0.97}]},
                   "noise": {"map_position_sigma_m": 0.15}, "frenet_source": "input"}, f)
    with open(os.path.join(root, "summary.json"), "w") as f:
        json.dump({"ticks": 120, "rows": len(fused), "tracks_born": 6, "frames_too_late": 0,
                   "agents": {"cav1": {"streams": {"detections": {"accepted": 120, "out_of_order": 0,
                                                                  "duplicates": 0}},
                                       "clock_offset_ms": 3.0}}}, f)
    return {"max_before": max_before}


class HtmlCheck(HTMLParser):
    """Collects tags, checks nesting of non-void elements, counts SVGs and section ids."""

    VOID = {"meta", "br", "img", "input", "link", "hr", "col", "area", "base", "wbr", "source", "path", "rect",
            "circle", "line", "polyline", "polygon", "stop"}

    def __init__(self):
        super().__init__()
        self.stack, self.errors, self.svgs, self.ids, self.external = [], [], 0, set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "svg":
            self.svgs += 1
        for k in ("src", "href"):
            v = a.get(k) or ""
            if v and not v.startswith("#"):
                self.external.append(v)
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        if tag == "svg":
            self.svgs += 1

    def handle_endtag(self, tag):
        if tag in self.VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1] if self.stack else 'nothing'}")
            if tag in self.stack:
                while self.stack and self.stack.pop() != tag:
                    pass
        else:
            self.stack.pop()


def run_report(folder):
    p = subprocess.run([sys.executable, SCRIPT, folder], capture_output=True, text=True, timeout=120)
    return p


def section(html_text, anchor):
    m = re.search(rf'<section id="{anchor}">(.*?)</section>', html_text, re.S)
    return m.group(1) if m else None


class MakeReportTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="cooptraj_report_")
        self.out = os.path.join(self.tmp, "demo")
        os.makedirs(self.out)
        self.facts = build_demo(self.out)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def report(self):
        p = run_report(self.out)
        self.assertEqual(p.returncode, 0, p.stderr)
        path = os.path.join(self.out, "report.html")
        self.assertTrue(os.path.isfile(path))
        with open(path, encoding="utf-8") as f:
            return f.read(), p.stderr

    def test_full_inputs_give_every_section_with_plots_and_valid_html(self):
        text, stderr = self.report()
        self.assertNotIn("Traceback", stderr)
        self.assertTrue(text.startswith("<!DOCTYPE html>"))
        check = HtmlCheck()
        check.feed(text)
        check.close()
        self.assertEqual(check.errors, [])
        self.assertEqual(check.stack, [])
        self.assertEqual(check.external, [], "the report must not load anything")
        for anchor in ("summary", "map", "timespace", "distance", "carfollowing", "repair", "coverage", "offline",
                       "inputs"):
            self.assertIn(anchor, check.ids)
            body = section(text, anchor)
            self.assertIsNotNone(body, anchor)
            self.assertNotIn("could not be built", body, anchor)
        for anchor in ("map", "timespace", "distance", "repair", "coverage"):
            self.assertIn("<svg", section(text, anchor), anchor)
        self.assertGreaterEqual(check.svgs, 8)
        # Two lanes -> two time-space panels.
        self.assertIn("Time-space diagram: lane 1", text)
        self.assertIn("Time-space diagram: lane 2", text)

    def test_summary_shows_scenario_agents_and_metrics(self):
        text, _ = self.report()
        body = section(text, "summary")
        self.assertIn("tiny", body)
        for agent in ("cav1", "cav2", "rsu"):
            self.assertIn(f"detection {agent}", body)
        self.assertIn("fused tracks", body)
        self.assertIn("post-processed", body)
        self.assertIn("0.850", body)  # fused MOTA
        self.assertIn("0.050", body)  # refined position RMSE
        self.assertIn("tracks born", body)

    def test_map_view_counts_the_off_road_track_and_detections(self):
        text, _ = self.report()
        body = section(text, "map")
        # Track 20 (10 rows on the tree) is off the road; the 24 tree detections too, the car ones are not.
        self.assertRegex(body, r"fused track rows off the road</td><td>10 of [\d,]+</td><td>1 of 6 track IDs")
        self.assertRegex(body, r"24 of 48")

    def test_distance_section_reports_the_maximum_error_before_and_after(self):
        text, _ = self.report()
        body = section(text, "distance")
        m = re.search(r"before post-processing \(tracks.csv\)</td><td>([\d.]+) m", body)
        self.assertIsNotNone(m, body[:2000])
        self.assertAlmostEqual(float(m.group(1)), self.facts["max_before"], delta=0.002)
        m = re.search(r"after post-processing \(tracks_refined.csv\)</td><td>([\d.]+) m", body)
        self.assertIsNotNone(m)
        self.assertLess(float(m.group(1)), 0.05)  # the refined distance is truth + 0.02 m

    def test_repair_section_shows_the_merged_track(self):
        text, _ = self.report()
        body = section(text, "repair")
        self.assertIn("ID 3 + ID 13 &rarr; ID 3", body)
        self.assertIn("forward prediction", body)
        self.assertIn("backward prediction", body)
        self.assertIn("10 rows filled", body)

    def test_coverage_splits_truth_by_agent(self):
        text, _ = self.report()
        body = section(text, "coverage")
        # 120 ticks: vehicle 1 cav2 only, 2 cav1 only, 3 several, 4 cav1 only, 5 cav2 then rsu (60 + 60).
        self.assertRegex(body, r"CAV1 only</td><td>240</td>")
        self.assertRegex(body, r"CAV2 only</td><td>180</td>")
        self.assertRegex(body, r"RSU only</td><td>60</td>")
        self.assertRegex(body, r"several agents</td><td>120</td>")

    def test_coverage_compares_each_agent_alone_with_the_fused_run(self):
        text, _ = self.report()
        body = section(text, "coverage")
        self.assertRegex(body, r"CAV1 alone</td><td>[\d,]+</td><td>[\d.]+</td><td>0.610</td><td>0.950</td><td>0.550</td>")
        self.assertRegex(body, r"RSU alone</td>.*<td>0.310</td>")
        self.assertRegex(body, r"fused \(all agents\)</b></td>.*<td>0.850</td>")

    def test_offline_section_compares_the_batch_with_the_live_table(self):
        text, _ = self.report()
        body = section(text, "offline")
        self.assertIn("0.979", body)
        self.assertIn("0.975", body)
        self.assertIn("0.862", body)  # offline MOTA
        self.assertIn("median position difference 0.004 m", body)

    def test_car_following_section_links_the_exports_and_draws_the_longest_pair(self):
        highd = os.path.join(self.out, "highd")
        os.makedirs(highd)
        with open(os.path.join(highd, "01_tracks.csv"), "w", encoding="utf-8") as f:
            f.write("frame,id,x,y,width,height,xVelocity,yVelocity,xAcceleration,yAcceleration,frontSightDistance,"
                    "backSightDistance,dhw,thw,ttc,precedingXVelocity,precedingId,followingId,leftPrecedingId,"
                    "leftAlongsideId,leftFollowingId,rightPrecedingId,rightAlongsideId,rightFollowingId,laneId\n")
            for frame in range(1, 41):
                # 7 follows 9 for 40 frames; 5 follows 7 for 10 frames only.
                f.write(f"{frame},7,{100 + frame},1.0,4.5,1.9,20.0,0,0,0,0,0,{30 - frame * 0.25:.2f},1.5,0,21.0,9,5,"
                        "0,0,0,0,0,0,1\n")
                f.write(f"{frame},9,{135 + frame},1.0,4.5,1.9,21.0,0,0,0,0,0,0,0,0,0,0,7,0,0,0,0,0,0,1\n")
                if frame <= 10:
                    f.write(f"{frame},5,{80 + frame},1.0,4.5,1.9,19.0,0,0,0,0,0,15.00,0.8,0,20.0,7,0,0,0,0,0,0,0,1\n")
        text, stderr = self.report()
        self.assertNotIn("Traceback", stderr)
        body = section(text, "carfollowing")
        self.assertIn('href="highd/01_tracks.csv"', body)
        self.assertNotIn("ngsim/trajectories.csv", body)  # not written here: not linked
        self.assertIn("follower 7 \u2192 leader 9", body)
        self.assertIn("(40 frames)", body)
        self.assertGreaterEqual(body.count("<svg"), 2)

    def test_missing_inputs_leave_one_line_notes(self):
        for name in ("tracks_refined.csv", "detections.csv", "summary.json"):
            os.remove(os.path.join(self.out, name))
        shutil.rmtree(os.path.join(self.out, "eval"))
        os.remove(os.path.join(self.out, "sim", "map.osm"))
        text, stderr = self.report()
        self.assertNotIn("Traceback", stderr)
        self.assertIn("map.osm missing", section(text, "map"))
        self.assertIn("tracks_refined.csv missing", section(text, "repair"))
        self.assertIn("summary.json missing", section(text, "summary"))
        self.assertIn("offline_vs_live.json missing", section(text, "offline"))
        self.assertIn("<svg", section(text, "timespace"))  # falls back to tracks.csv
        self.assertIn("<svg", section(text, "distance"))

    def test_empty_folder_gives_a_report_of_notes(self):
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(empty)
        p = run_report(empty)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(empty, "report.html")) as f:
            text = f.read()
        self.assertNotIn("could not be built", text)
        self.assertNotIn("<svg", text)
        for anchor in ("map", "timespace", "distance", "repair", "coverage"):
            self.assertIn('class="note"', section(text, anchor))

    def test_malformed_rows_are_counted_and_skipped(self):
        with open(os.path.join(self.out, "tracks.csv"), "a") as f:
            f.write("99,not-a-time,,,,1,2\n")
            f.write("98,1780333201.0,,,,nan,2,0,4,2,1,20,0,,,,,,0,,,0,car,1,confirmed,cav1\n")
        with open(os.path.join(self.out, "sim", "manifest.yaml"), "a") as f:
            f.write("broken: [unclosed\n  - : :\n")
        with open(os.path.join(self.out, "eval", "fused.json"), "w") as f:
            f.write("{not json")
        text, stderr = self.report()
        self.assertNotIn("could not be built", text)
        self.assertRegex(section(text, "inputs"), r"tracks.csv: 2 rows skipped")
        self.assertIn("fused.json: not readable JSON", section(text, "inputs"))

    def test_missing_out_folder_fails_with_status_2(self):
        p = run_report(os.path.join(self.tmp, "absent"))
        self.assertEqual(p.returncode, 2)
        self.assertIn("not a folder", p.stderr)


if __name__ == "__main__":
    if len(sys.argv) > 1 and not sys.argv[1].startswith("-"):
        SCRIPT = os.path.abspath(sys.argv.pop(1))
    unittest.main(verbosity=2)
