#!/usr/bin/env python3
"""Tests of tools/report/make_report.py (the demo's HTML report) on tiny synthetic demo folders.

Builds, in a temporary folder, a 12 s drive on a two-lane straight road: manifest.yaml, truth_vehicles.csv,
truth_agents.csv, clutter.csv, a fused table with one ID switch and an off-road false positive, its
post-processed version with a merged, gap-filled track, detections.csv, the eval / summary JSON files and
an eval/report_data.json written here from its schema (dev/report_schema.md) with distinctive numbers.
Runs the report and checks that those numbers appear in its tables, that the figures are there, and
that a missing report_data.json, a malformed CSV row, a missing or broken manifest and a section whose
data has the wrong shape each cost only their own section and are listed.

This script itself needs only the standard library; the report needs matplotlib and PyYAML: it runs with
$REPORT_PYTHON, else this interpreter when it has both, else /usr/bin/python3 (Debian's packages).

Usage: test_make_report.py [path/to/make_report.py]   (default: ../../tools/report/make_report.py)
Exit status 0 when every check passed.
"""

import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
from html.parser import HTMLParser

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.abspath(os.path.join(HERE, "..", "..", "tools", "report", "make_report.py"))

T0 = 1780333200.0
TICK = 0.1
LANE_W = 3.7
HEADING = math.radians(20.0)  # the road runs 20 deg north of east
N_TICKS = 120


def report_python():
    """An interpreter that can import matplotlib and yaml."""
    if os.environ.get("REPORT_PYTHON"):
        return os.environ["REPORT_PYTHON"]
    for exe in (sys.executable, "/usr/bin/python3"):
        if exe and os.path.isfile(exe) and subprocess.run(
                [exe, "-c", "import matplotlib, yaml"], capture_output=True).returncode == 0:
            return exe
    return sys.executable  # the report then says what is missing


def road_point(s, d):
    """Map-frame point at downtrack s, crosstrack d (positive right) of the road reference line."""
    c, sn = math.cos(HEADING), math.sin(HEADING)
    return s * c + d * sn, s * sn - d * c


MANIFEST = f"""# test manifest
scenario: tiny
seed: 3
duration_s: 12
start_time_s: {T0:.6f}
map_frame:
  kind: local_enu
  origin: {{latitude_deg: 34.0689, longitude_deg: -118.4452, altitude_m: 100.0}}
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

# Vehicles: id -> (s at t = 0, lane, speed); 1 = CAV1, 2 = CAV2.
VEHICLES = {1: (60.0, 1, 20.0), 2: (20.0, 1, 20.0), 3: (10.0, 2, 22.0), 4: (70.0, 2, 18.0), 5: (30.0, 2, 24.0)}


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f)


def build_demo(root):
    """A complete tiny demo output folder under root (report_data.json included)."""
    sim, ev = os.path.join(root, "sim"), os.path.join(root, "eval")
    os.makedirs(sim)
    os.makedirs(ev)
    with open(os.path.join(sim, "manifest.yaml"), "w") as f:
        f.write(MANIFEST)
    truth, agents = [], []
    for k in range(N_TICKS):
        t = T0 + k * TICK
        for vid, (s0, lane, v) in VEHICLES.items():
            s = s0 + v * k * TICK
            x, y = road_point(s, (lane - 0.5) * LANE_W)
            agent = {1: "cav1", 2: "cav2"}.get(vid, "")
            truth.append([vid, f"{t:.6f}", f"{x:.3f}", f"{y:.3f}", "0.5", "20.000", f"{v:.3f}", "0", "4.7", "1.85",
                          "1.45", 9001 + lane - 1, lane, 2, f"{s:.3f}", "0.000", "cav1:40", "car", agent])
            if agent:
                rx, ry = road_point(s - 1.4, (lane - 0.5) * LANE_W)
                agents.append([agent, f"{t:.6f}", f"{rx:.3f}", f"{ry:.3f}", "0.4", "0", "0", "20", f"{v:.3f}", "0"])
        rx, ry = road_point(150.0, -12.0)
        agents.append(["rsu", f"{t:.6f}", f"{rx:.3f}", f"{ry:.3f}", "5", "0", "0", "20", "0", "0"])
    write_csv(os.path.join(sim, "truth_vehicles.csv"),
              "id,time,x_m,y_m,z_m,heading_deg,speed,acc,length,width,height,lanelet_id,lane_id,total_lanes,s,d,"
              "visible_by,class,agent".split(","), truth)
    write_csv(os.path.join(sim, "truth_agents.csv"),
              "agent,time,x_m,y_m,z_m,roll_deg,pitch_deg,heading_deg,speed,clock_offset_s".split(","), agents)
    tree = road_point(100.0, -20.0)
    write_csv(os.path.join(sim, "clutter.csv"), "id,kind,x_m,y_m,z_m,heading_deg,length,width,height".split(","),
              [[1000000, "tree", f"{tree[0]:.3f}", f"{tree[1]:.3f}", 0, 0, 2, 2, 6],
               [1000001, "building", *(f"{v:.3f}" for v in road_point(250.0, 30.0)), 0, 20, 15, 10, 8]])

    # Fused table: vehicles 2..5; vehicle 3 switches ID 3 -> 13 at 6 s after a 1 s gap; a clutter false
    # positive (ID 20, 10 rows) on the tree. Refined: ID 13 merged into 3, the gap filled (reconstructed).
    fused, refined = [], []
    for k in range(N_TICKS):
        t = T0 + k * TICK
        for vid in (2, 3, 4, 5):
            s0, lane, v = VEHICLES[vid]
            s = s0 + v * k * TICK
            x, y = road_point(s, (lane - 0.5) * LANE_W)
            lanelet = 9001 + lane - 1
            if not (vid == 3 and 50 <= k < 60):
                tid = 13 if vid == 3 and k >= 60 else vid
                base = [tid, f"{t:.9f}", "40.0", f"{s:.3f}", "0", f"{x:.3f}", f"{y:.3f}", "20", "4.7", "1.85", "1.45",
                        f"{v:.3f}", "0", "", "", lanelet, lane, 2, "0.5", "", "", "0", "car", "0.9", "confirmed",
                        "cav1"]
                fused.append(base)
                refined.append([3 if tid == 13 else tid] + base[1:] + ["0", "0", str(tid) if vid == 3 else ""])
            else:
                refined.append([3, f"{t:.9f}", "", f"{s:.3f}", "0", f"{x:.3f}", f"{y:.3f}", "20", "4.7", "1.85", "1.45",
                                "22", "0", "", "", lanelet, lane, 2, "0.5", "", "", "0", "car", "0.9", "confirmed", "",
                                "0", "1", ""])
        if 20 <= k < 30:
            fused.append([20, f"{t:.9f}", "", "", "", f"{tree[0]:.3f}", f"{tree[1]:.3f}", "0", "2", "2", "2", "0", "0",
                          "", "", "", "", "", "0.5", "", "", "0", "unknown", "0.3", "confirmed", "cav1"])
    write_csv(os.path.join(root, "tracks.csv"), TRACK_COLS, fused)
    write_csv(os.path.join(root, "tracks_refined.csv"), TRACK_COLS + ["outlier_replaced", "reconstructed",
                                                                      "merged_from"], refined)
    off_track_rows = [i for i, r in enumerate(fused) if r[0] == 20]
    dets = []
    for k in range(0, N_TICKS, 5):
        dets.append([f"{T0 + k * TICK:.9f}", "cav1", k, 0, f"{tree[0]:.3f}", f"{tree[1]:.3f}", 1, 1, 1, 2, 0, 0.3,
                     "unknown", 30])
        x, y = road_point(10 + 22 * k * TICK, 1.5 * LANE_W)
        dets.append([f"{T0 + k * TICK:.9f}", "rsu", k, 1, f"{x:.3f}", f"{y:.3f}", 1, 4.7, 1.85, 1.45, 20, 0.9, "car",
                     120])
    write_csv(os.path.join(root, "detections.csv"), "time_s,agent_id,sequence,box,x_m,y_m,z_m,length_m,width_m,"
              "height_m,heading_deg,score,class,points".split(","), dets)

    metrics = {"recall": 0.9, "precision": 0.95, "MOTA": 0.85, "MOTP": 0.12, "HOTA": 0.7, "IDF1": 0.8,
               "id_switches": 1, "GT": 480, "FP": 10, "errors": {"position_rmse_m": 0.21}, "config": {"gate_m": 2.0}}
    write_json(os.path.join(ev, "fused.json"), metrics)
    write_json(os.path.join(ev, "refined.json"), dict(metrics, id_switches=0, HOTA=0.8,
                                                      errors={"position_rmse_m": 0.05}))
    for agent, rec in (("cav1", 0.97), ("cav2", 0.96), ("rsu", 0.5)):
        write_json(os.path.join(ev, f"detection_{agent}.json"), {
            "agent": agent, "min_points": 20,
            "overall": {"from_m": 0, "to_m": 60, "recall": rec, "precision": 0.7, "truth": 100, "false_positives": 30,
                        "median_centre_error_m": 0.1},
            "bins": [{"from_m": 0, "to_m": 20, "recall": rec, "precision": 0.7, "truth": 50,
                      "median_centre_error_m": 0.05}]})
    for agent, (rec, mota) in (("cav1", (0.61, 0.55)), ("cav2", (0.52, 0.47)), ("rsu", (0.33, 0.31))):
        write_json(os.path.join(ev, f"single_{agent}.json"), dict(metrics, recall=rec, MOTA=mota))
    write_json(os.path.join(ev, "offline.json"), dict(metrics, MOTA=0.862))
    write_json(os.path.join(ev, "offline_vs_live.json"), {
        "max_distance_m": 1.0, "rows_a": 480, "rows_b": 482, "tracks_a": 6, "tracks_b": 6, "instants_a": 120,
        "instants_b": 120, "fraction_a_paired": 0.979, "fraction_b_paired": 0.975, "position_diff_p50_m": 0.004,
        "position_diff_p95_m": 0.21, "speed_diff_p95_mps": 0.3, "id_changes": 1})
    link = {"old_id": "3", "new_id": "13", "id_after": "3", "kind": "fuzzy", "gap_s": 1.1, "filled_rows": 10,
            "theta": 0.971, "theta_downtrack": 1.0, "theta_speed": 0.98, "theta_box": 0.93, "implied_speed_mps": 22.0,
            "cost": None, "margin": None}
    write_json(os.path.join(ev, "postprocess.json"), {
        "input_rows": len(fused), "output_rows": len(refined), "input_tracks": 6, "output_tracks": 5,
        "reconstructed_rows": 10, "outliers": {"rows_flagged": 1, "map": 1, "frenet": 0},
        "linking": {"candidates": 2, "links": [link]}, "noise": {"map_position_sigma_m": 0.15},
        "frenet_source": "input"})
    write_json(os.path.join(root, "summary.json"), {
        "ticks": 120, "rows": len(fused), "tracks_born": 6,
        "agents": {"cav1": {"streams": {"detections": {"accepted": 120, "out_of_order": 0, "duplicates": 0}},
                            "clock_offset_ms": 3.0, "clock_offset_source": "gnss", "latency_ms": 40.0,
                            "receive_delay_ms": 43.0}}})
    write_json(os.path.join(ev, "report_data.json"), report_data(off_track_rows, len(fused), dets, link))


def report_data(off_track_rows, n_fused, dets, link):
    """eval/report_data.json (schema 1) for the synthetic drive."""
    lanelets, bounds = [], []
    for lane in range(2):
        left = [road_point(s, lane * LANE_W) for s in (0, 200, 400)]
        right = [road_point(s, (lane + 1) * LANE_W) for s in (0, 200, 400)]
        lanelets.append([list(p) for p in left + right[::-1]])
    for d, dashed in ((0.0, False), (LANE_W, True), (2 * LANE_W, False)):
        bounds.append({"points": [list(road_point(s, d)) for s in (0, 400)], "dashed": dashed})
    xs = [p[0] for b in bounds for p in b["points"]]
    ys = [p[1] for b in bounds for p in b["points"]]
    off_dets = [i for i, r in enumerate(dets) if r[1] == "cav1"]

    def vehicle(vid, k):
        s0, lane, v = VEHICLES[vid]
        return road_point(s0 + v * k * TICK, (lane - 0.5) * LANE_W)

    ks = range(N_TICKS)
    truth_d = [[round(k * TICK, 2), 40.0 - 1.4] for k in ks]
    before = [[round(k * TICK, 2), 38.6 + (0.123 if k == 75 else 0.01), "2", False] for k in ks]
    after = [[round(k * TICK, 2), 38.6 + (0.045 if k == 30 else 0.002), "2", False] for k in ks]
    gap = range(50, 60)
    window = range(20, 90)

    def txy(vid, kk):
        return [[round(k * TICK, 2), *vehicle(vid, k)] for k in kk]

    return {
        "schema": 1, "t0_s": T0, "tick_s": TICK,
        "warnings": ["tracks.csv: test warning from report-data"],
        "map": {"file": "sim/map.osm", "lanelets": 2, "on_road_margin_m": 0.5,
                "extent": [min(xs), min(ys), max(xs), max(ys)], "lanelet_polygons": lanelets, "bounds": bounds},
        "off_road": {
            "tracks": {"table": "tracks.csv", "rule": "lanelet_column", "rows": off_track_rows,
                       "rows_total": n_fused, "ids_off": 1, "ids_total": 6},
            "detections": {"table": "detections.csv", "rows": off_dets, "rows_total": len(dets),
                           "by_agent": {"cav1": {"off": len(off_dets), "total": len(off_dets)},
                                        "rsu": {"off": 0, "total": len(dets) - len(off_dets)}}}},
        "coverage": {
            "min_points": 20, "gate_m": 2.0,
            "rows": [{"seen_by": "CAV1 only", "vehicle_ticks": 240, "share": 0.4, "vehicles": 2,
                      "fused_recall": 0.912, "refined_recall": 0.934},
                     {"seen_by": "CAV2 only", "vehicle_ticks": 180, "share": 0.3, "vehicles": 2,
                      "fused_recall": 0.811, "refined_recall": None},
                     {"seen_by": "several agents", "vehicle_ticks": 180, "share": 0.3, "vehicles": 1,
                      "fused_recall": 0.999, "refined_recall": 0.998}],
            "total": {"vehicle_ticks": 600, "vehicles": 5, "fused_recall": 0.901, "refined_recall": 0.917},
            "per_agent_ticks": {"cav1": 420, "cav2": 300, "rsu": 120}},
        "distance": {
            "reference_agent": "cav1", "followed_agent": "cav2", "vehicle_id": "2", "truth": truth_d,
            "stages": [
                {"name": "before post-processing (tracks.csv)", "table": "tracks.csv", "series": before,
                 "errors": [[p[0], round(p[1] - 38.6, 4)] for p in before], "max_abs_error_m": 0.123,
                 "max_at_t": 7.5, "rmse_m": 0.0181, "mean_error_m": 0.0111, "ticks": 120, "track_ids": [["2", 120]],
                 "recomputed": False},
                {"name": "after post-processing (tracks_refined.csv)", "table": "tracks_refined.csv",
                 "series": after, "errors": [[p[0], round(p[1] - 38.6, 4)] for p in after],
                 "max_abs_error_m": 0.045, "max_at_t": 3.0, "rmse_m": 0.0047, "mean_error_m": 0.0024, "ticks": 120,
                 "track_ids": [["2", 120]], "recomputed": False}]},
        "repair": {
            "links": [link, {"old_id": "4", "new_id": "44", "id_after": None, "kind": "reentry", "gap_s": 9.5,
                             "filled_rows": 0, "theta": None, "cost": 1.01, "margin": None}],
            "example": {
                "old_id": "3", "new_id": "13", "id_after": "3", "gap_s": 1.1, "theta": 0.971, "kind": "fuzzy",
                "end": {"t": 4.9, "x": vehicle(3, 49)[0], "y": vehicle(3, 49)[1], "heading_deg": 20.0},
                "start": {"t": 6.0, "x": vehicle(3, 60)[0], "y": vehicle(3, 60)[1], "heading_deg": 20.0},
                "true_id": "3", "truth": txy(3, window), "old_piece": txy(3, range(20, 50)),
                "new_piece": txy(3, range(60, 90)), "forward": txy(3, gap), "backward": txy(3, gap),
                "filled": txy(3, gap), "after": txy(3, [k for k in window if k not in gap]),
                "errors": {"old": [[k * TICK, 0.1] for k in range(20, 50)], "new": [[k * TICK, 0.12] for k in
                                                                                   range(60, 90)],
                           "after": [[k * TICK, 0.05] for k in window if k not in gap],
                           "filled": [[k * TICK, 0.3] for k in gap]},
                "filled_max_error_m": 0.317, "filled_rmse_m": 0.254,
                "prediction_disagreement_max_m": 0.722}}}


class HtmlCheck(HTMLParser):
    """Collects tags, checks nesting of non-void elements, counts SVGs and section ids."""

    VOID = {"meta", "br", "img", "input", "link", "hr", "col", "area", "base", "wbr", "source"}

    def __init__(self):
        super().__init__()
        self.stack, self.errors, self.svgs, self.ids, self.external = [], [], 0, set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a and not self.stack.count("svg"):
            self.ids.add(a["id"])
        if tag == "svg":
            self.svgs += 1
        for k in ("src", "href", "xlink:href"):
            v = a.get(k) or ""
            if v and not v.startswith(("#", "data:")) and not v.startswith(("highd/", "ngsim/")):
                self.external.append(v)
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        pass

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


def section(html_text, anchor):
    m = re.search(rf'<section id="{anchor}">(.*?)</section>', html_text, re.S)
    return m.group(1) if m else None


ANCHORS = ("summary", "map", "timespace", "distance", "carfollowing", "repair", "coverage", "offline", "inputs")
NEEDS_REPORT_DATA = ("map", "distance", "repair", "coverage")
MISSING_NOTE = "eval/report_data.json missing (run fusion_server report-data)"


class MakeReportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.python = report_python()
        cls.full = None  # the report of the unmodified folder, built once

    def full_report(self):
        if MakeReportTest.full is None:
            MakeReportTest.full = self.report()
        return MakeReportTest.full

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="cooptraj_report_")
        self.out = os.path.join(self.tmp, "demo")
        os.makedirs(self.out)
        build_demo(self.out)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def run_report(self, folder, *extra):
        return subprocess.run([self.python, SCRIPT, folder, *extra], capture_output=True, text=True, timeout=120)

    def report(self):
        p = self.run_report(self.out)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertRegex(p.stdout, r"make_report: wrote .*report\.html \([\d.]+ MB\)")
        with open(os.path.join(self.out, "report.html"), encoding="utf-8") as f:
            return f.read(), p.stderr

    def rewrite_report_data(self, change):
        path = os.path.join(self.out, "eval", "report_data.json")
        with open(path) as f:
            d = json.load(f)
        change(d)
        write_json(path, d)

    def test_full_inputs_give_every_section_with_figures_and_valid_html(self):
        text, stderr = self.full_report()
        self.assertNotIn("Traceback", stderr)
        self.assertTrue(text.startswith("<!DOCTYPE html>"))
        self.assertNotIn("<?xml", text)
        check = HtmlCheck()
        check.feed(text)
        check.close()
        self.assertEqual(check.errors, [])
        self.assertEqual(check.stack, [])
        self.assertEqual(check.external, [], "the report must not load anything")
        for anchor in ANCHORS:
            self.assertIn(anchor, check.ids)
            body = section(text, anchor)
            self.assertIsNotNone(body, anchor)
            self.assertNotIn("could not be built", body, anchor)
        figures = {"map": 2, "timespace": 2, "distance": 2, "repair": 3, "coverage": 1}
        for anchor, n in figures.items():
            self.assertEqual(section(text, anchor).count("<svg"), n, anchor)
        self.assertIn("Time-space diagram: lane 1", text)
        self.assertIn("Time-space diagram: lane 2", text)
        self.assertIn('<p class="warn">tracks.csv: test warning from report-data</p>', text)

    def test_summary_shows_scenario_agents_and_metrics(self):
        body = section(self.full_report()[0], "summary")
        self.assertIn("tiny", body)
        self.assertIn("local_enu at 34.068900&deg;", body)
        for agent in ("cav1", "cav2", "rsu"):
            self.assertIn(f"detection {agent}", body)
        self.assertIn("0.850", body)  # fused MOTA
        self.assertIn("0.050", body)  # refined position RMSE
        self.assertIn("tracks born", body)
        self.assertIn("1 (fuzzy stage: candidates 2", body)
        self.assertNotIn("Turn movements per approach", body, "the fixture's truth passes no junction")
        self.assertNotIn("Road network", body, "nor is it a road network")

    def test_turn_movements_per_approach_are_shown_when_the_truth_passes_junctions(self):
        turns = {"truth_passages": 3, "truth_unobservable": 1, "track_passages": 2, "counted": 2, "overcounted": 0,
                 "accuracy": 2 / 3, "cells": [{"approach_lanelet": 44990, "turn": "left", "truth": 2, "tracks": 1},
                                              {"approach_lanelet": 45476, "turn": "straight", "truth": 1,
                                               "tracks": 1}]}
        for name in ("fused", "refined"):
            path = os.path.join(self.out, "eval", f"{name}.json")
            with open(path) as f:
                doc = json.load(f)
            doc["turn_movements"] = turns
            write_json(path, doc)
        sim_manifest = os.path.join(self.out, "sim", "manifest.yaml")
        with open(sim_manifest, "a") as f:
            f.write("  junction_passages: 3\n  signal_heads: 6\n")
        body = section(self.report()[0], "summary")
        self.assertIn("3 junction passages, 6 traffic-light heads", body)
        self.assertIn("Turn movements per approach", body)
        self.assertIn("<td>44990</td><td>left</td><td>2</td><td>1</td><td>1</td>", body)
        self.assertIn("2 of 3 observable passages counted in their approach and turn (66.7 %)", body)

    def test_people_get_rows_of_their_own_where_the_truth_has_them(self):
        persons = {"GT": 300, "TP": 270, "FP": 3, "FN": 30, "id_switches": 2, "MOTA": 0.893, "HOTA": 0.7,
                   "recall": 0.9, "precision": 0.989, "errors": {"position_rmse_m": 0.123}}
        for name in ("fused", "refined"):
            path = os.path.join(self.out, "eval", f"{name}.json")
            with open(path) as f:
                doc = json.load(f)
            doc["class_groups"] = {"vehicles": {}, "persons": persons}
            doc["config"]["classes"] = "vehicles"
            write_json(path, doc)
        with open(os.path.join(self.out, "sim", "manifest.yaml"), "a") as f:
            f.write("  junction_passages: 3\n  signal_heads: 6\n  pedestrians: 24\n  sidewalk_m: 1209\n")
        body = section(self.report()[0], "summary")
        self.assertIn("<td>people, fused</td><td>0.900</td><td>0.989</td><td>0.893</td>", body)
        self.assertIn("people, post-processed", body)
        self.assertIn("24 pedestrians on 1,209 m of sidewalk", body)
        self.assertIn("counted: vehicles", body)

    def test_map_counts_come_from_report_data(self):
        body = section(self.full_report()[0], "map")
        self.assertRegex(body, r"fused track rows off the road \(<code>tracks.csv</code>\)</td><td>10 of 480</td>"
                               r"<td>1 of 6 track IDs")
        self.assertIn("24 of 48", body)
        self.assertIn("cav1 24/24, rsu 0/24", body)
        self.assertIn("building 1, tree 1", body)
        self.assertIn("Zoom around the RSU", body)

    def test_distance_section_shows_the_stage_statistics(self):
        body = section(self.full_report()[0], "distance")
        self.assertRegex(body, r"before post-processing \(tracks.csv\)</td><td>0.123 m</td><td>7.5 s</td>"
                               r"<td>0.018 m</td><td>0.011 m</td><td>120</td><td>2 \(120\)</td><td>no</td>")
        self.assertRegex(body, r"after post-processing \(tracks_refined.csv\)</td><td>0.045 m</td><td>3.0 s</td>")
        self.assertIn("max |error| 0.12 m", body)  # the legend of (b)
        self.assertIn("max 0.12 m", body)  # the marked maximum

    def test_repair_section_shows_the_links_and_the_example(self):
        body = section(self.full_report()[0], "repair")
        self.assertIn("<td>3</td><td>13</td><td>3</td><td>fuzzy</td><td>1.10 s</td><td>10</td><td>0.971</td>", body)
        self.assertIn("<td>4</td><td>44</td><td>&mdash;</td><td>re-entry</td><td>9.50 s</td>", body)
        self.assertIn("ID 3 + ID 13 &rarr; ID 3, gap 1.10 s, 10 rows filled", body)
        self.assertIn("max 0.317 m, RMSE 0.254 m", body)
        self.assertIn("at most 0.722 m apart inside the gap", body)
        for label in ("forward prediction", "backward prediction", "(c) Distance to the true vehicle (3)"):
            self.assertIn(label, body)

    def test_coverage_tables_come_from_report_data_and_the_eval_files(self):
        body = section(self.full_report()[0], "coverage")
        self.assertIn("CAV1 only</td><td>240</td><td>0.400</td><td>2</td><td>0.912</td><td>0.934</td>", body)
        self.assertIn("CAV2 only</td><td>180</td><td>0.300</td><td>2</td><td>0.811</td><td>&mdash;</td>", body)
        self.assertIn("<b>600</b>", body)
        self.assertIn("CAV1 alone</td><td>420</td><td>0.700</td><td>0.610</td><td>0.950</td><td>0.550</td>", body)
        self.assertIn("RSU alone</td><td>120</td><td>0.200</td><td>0.330</td>", body)
        self.assertRegex(body, r"fused \(all agents\)</b></td><td>600</td><td>1.000</td><td>0.900</td>")

    def test_offline_section_compares_the_batch_with_the_live_table(self):
        body = section(self.full_report()[0], "offline")
        for s in ("0.979", "0.975", "0.862", "median position difference 0.004 m"):
            self.assertIn(s, body)

    def test_car_following_section_links_the_exports_and_draws_the_longest_pair(self):
        highd = os.path.join(self.out, "highd")
        os.makedirs(highd)
        with open(os.path.join(highd, "01_tracks.csv"), "w", encoding="utf-8") as f:
            f.write("frame,id,x,y,width,height,xVelocity,yVelocity,xAcceleration,yAcceleration,frontSightDistance,"
                    "backSightDistance,dhw,thw,ttc,precedingXVelocity,precedingId,followingId,leftPrecedingId,"
                    "leftAlongsideId,leftFollowingId,rightPrecedingId,rightAlongsideId,rightFollowingId,laneId\n")
            for frame in range(1, 41):  # 7 follows 9 for 40 frames; 5 follows 7 for 10 frames only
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
        self.assertEqual(body.count("<svg"), 2)

    def test_missing_report_data_costs_only_the_sections_that_need_it(self):
        os.remove(os.path.join(self.out, "eval", "report_data.json"))
        text, stderr = self.report()
        self.assertNotIn("Traceback", stderr)
        self.assertNotIn("could not be built", text)
        for anchor in NEEDS_REPORT_DATA:
            self.assertIn(MISSING_NOTE, section(text, anchor), anchor)
        self.assertIn("<svg", section(text, "timespace"))
        self.assertIn("0.850", section(text, "summary"))
        self.assertIn("CAV1 alone", section(text, "coverage"))  # the eval files still give that table
        self.assertRegex(section(text, "inputs"), r"eval/report_data.json</code></td><td><span class=\"miss\">missing")

    def test_a_section_whose_data_has_the_wrong_shape_is_replaced_by_a_note(self):
        self.rewrite_report_data(lambda d: d["distance"].update(stages=5))
        text, _ = self.report()
        self.assertIn("This section could not be built: TypeError", section(text, "distance"))
        for anchor in ANCHORS:
            if anchor != "distance":
                self.assertNotIn("could not be built", section(text, anchor), anchor)

    def test_a_section_note_in_report_data_is_shown_as_it_is(self):
        self.rewrite_report_data(lambda d: d.update(distance={"note": "the manifest names no second CAV"}))
        body = section(self.report()[0], "distance")
        self.assertIn("the manifest names no second CAV", body)
        self.assertNotIn("<svg", body)

    def test_malformed_rows_are_counted_and_skipped(self):
        with open(os.path.join(self.out, "tracks.csv"), "a") as f:
            f.write("99,not-a-time,,,,1,2\n")
            f.write("98,1780333201.0,,,,nan,2,0,4,2,1,20,0,,,,,,0,,,0,car,1,confirmed,cav1\n")
        with open(os.path.join(self.out, "eval", "fused.json"), "w") as f:
            f.write("{not json")
        text, _ = self.report()
        self.assertNotIn("could not be built", text)
        inputs = section(text, "inputs")
        self.assertIn("tracks.csv: 2 rows skipped", inputs)
        self.assertIn("eval/fused.json: not readable", inputs)
        self.assertIn("<svg", section(text, "map"))
        self.assertRegex(section(text, "summary"), r"fused tracks</td><td><span class=\"miss\">eval file missing")

    def test_missing_manifest_costs_only_the_summary_tables(self):
        os.remove(os.path.join(self.out, "sim", "manifest.yaml"))
        text, _ = self.report()
        self.assertNotIn("could not be built", text)
        self.assertIn("sim/manifest.yaml missing", section(text, "summary"))
        self.assertIn("0.850", section(text, "summary"))
        self.assertRegex(section(text, "inputs"), r"sim/manifest.yaml</code></td><td><span class=\"miss\">missing")
        for anchor in ("map", "timespace", "distance", "repair", "coverage"):
            self.assertIn("<svg", section(text, anchor), anchor)

    def test_broken_manifest_is_listed_as_not_readable(self):
        with open(os.path.join(self.out, "sim", "manifest.yaml"), "a") as f:
            f.write("broken: [unclosed\n")
        text, _ = self.report()
        self.assertNotIn("could not be built", text)
        self.assertIn("sim/manifest.yaml: not readable", section(text, "inputs"))
        self.assertIn("sim/manifest.yaml missing or unreadable", section(text, "summary"))

    def test_empty_folder_gives_a_report_of_notes(self):
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(empty)
        p = self.run_report(empty)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(empty, "report.html")) as f:
            text = f.read()
        self.assertNotIn("could not be built", text)
        self.assertNotIn("<svg", text)
        for anchor in ("map", "timespace", "distance", "repair", "coverage"):
            self.assertIn('class="note"', section(text, anchor))

    def test_bad_folder_or_report_path_fail_with_status_2(self):
        p = self.run_report(os.path.join(self.tmp, "absent"))
        self.assertEqual(p.returncode, 2)
        self.assertIn("not a folder", p.stderr)
        p = self.run_report(self.out, "--report", os.path.join(self.tmp, "no", "such", "dir", "r.html"))
        self.assertEqual(p.returncode, 2)
        self.assertIn("cannot write", p.stderr)


if __name__ == "__main__":
    if len(sys.argv) > 1 and not sys.argv[1].startswith("-"):
        SCRIPT = os.path.abspath(sys.argv.pop(1))
    unittest.main(verbosity=2)
