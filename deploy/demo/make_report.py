#!/usr/bin/env python3
"""HTML report of CoopTraj's main job (./run demo, deploy/demo/run-demo.sh).

Usage: deploy/demo/make_report.py OUT [--report FILE]

OUT is the demo's output folder (default of run-demo.sh: out/demo). Reads, each optional:
  OUT/sim/manifest.yaml, map.osm, truth_vehicles.csv, truth_agents.csv, clutter.csv  (cooptraj-sim)
  OUT/tracks.csv, OUT/tracks_refined.csv, OUT/detections.csv, OUT/summary.json       (fusion_server)
  OUT/eval/fused.json, refined.json, detection_<agent>.json, postprocess.json        (evaluation)
and writes OUT/report.html (or --report FILE): one static file, plots as inline SVG, no external
resources. Python 3 standard library only.

A missing or unreadable input leaves its section with a one-line note; malformed rows are counted and
skipped (the counts are listed at the end of the report). Exit status: 0 when the report was written,
2 when OUT is not a folder or the report cannot be written.

Map frame: the simulator's map frame is a local east-north-up tangent plane at the manifest's
map_frame.origin (WGS84). Lanelet2 nodes are converted exactly (geodetic -> ECEF -> ENU at the origin,
node height from its 'ele' tag); Autoware-style local_x/local_y node tags are used as they are when
present. An equirectangular approximation would be 0.5 m off at 2.5 km on this map, hence the exact form.
"""

import argparse
import bisect
import collections
import csv
import datetime
import glob
import html
import json
import math
import os
import sys
import traceback
import xml.etree.ElementTree as ET

# ----------------------------------------------------------------------------------------------------
# Small helpers
# ----------------------------------------------------------------------------------------------------

PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
           "#bcbd22", "#393b79", "#ad494a", "#637939", "#7b4173", "#3182bd", "#e6550d", "#31a354"]
AGENT_COLOURS = {"cav1": "#08306b", "cav2": "#a63603", "rsu": "#54278f"}
GATE_M = 2.0  # truth <-> track association gate [m] (fusion_server eval's default centre gate)
MIN_POINTS = 20  # LiDAR returns for a truth vehicle to count as seen by an agent (detect-eval's default)
ON_ROAD_MARGIN_M = 0.5  # world model's on_road_margin_m default [m]


def esc(text):
    """HTML-escapes any value."""
    return html.escape(str(text), quote=True)


def fnum(text):
    """Float of a cell; None for empty, non-numeric or non-finite."""
    if text is None:
        return None
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def fmt(v, digits=3, unit=""):
    """Number for a table cell; an em dash for missing."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "&mdash;"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return f"{v:,}" + unit
    if isinstance(v, float):
        return f"{v:.{digits}f}" + unit
    return esc(v) + unit


def agent_colour(agent, i=0):
    return AGENT_COLOURS.get(agent, PALETTE[(i + 9) % len(PALETTE)])


def track_colour(track_id):
    try:
        k = int(track_id)
    except (TypeError, ValueError):
        k = sum(ord(c) for c in str(track_id))
    return PALETTE[k % len(PALETTE)]


class Problems:
    """Counts what was skipped while reading, per file."""

    def __init__(self):
        self.skipped = collections.Counter()
        self.notes = []

    def skip(self, name, n=1):
        self.skipped[name] += n

    def note(self, text):
        self.notes.append(text)


PROBLEMS = Problems()


def read_csv(path, required, allow_empty=False):
    """Rows of a CSV as dicts; None when the file is absent. Rows missing a required column are skipped.
    allow_empty: a file without even a header line reads as no rows (the server creates its tables
    before the first row)."""
    if not path or not os.path.isfile(path):
        return None
    rows = []
    name = os.path.basename(path)
    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        if not header and allow_empty:
            return []
        missing = [c for c in required if c not in header]
        if missing:
            PROBLEMS.note(f"{name}: columns {', '.join(missing)} missing; file not used")
            return None
        for row in reader:
            if None in row or any(row.get(c) is None for c in required):
                PROBLEMS.skip(name)
                continue
            rows.append(row)
    return rows


def read_json(path):
    """Parsed JSON; None when absent or unreadable (noted)."""
    if not path or not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        PROBLEMS.note(f"{os.path.basename(path)}: not readable JSON ({e})")
        return None


def get(d, *keys):
    """Nested dict lookup; None when any level is missing."""
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def as_float(v):
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, (int, float)):
        return float(v) if math.isfinite(v) else None
    return fnum(v)


# ----------------------------------------------------------------------------------------------------
# A minimal YAML reader (block mappings, block sequences, flow {..}/[..] scalars): enough for the
# simulator's manifest.yaml, which this script must read without PyYAML.
# ----------------------------------------------------------------------------------------------------

def _strip_comment(line):
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i]
    return line


def _split_flow(text):
    parts, depth, quote, cur = [], 0, None, ""
    for c in text:
        if quote:
            cur += c
            if c == quote:
                quote = None
            continue
        if c in "\"'":
            quote = c
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth -= 1
        elif c == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
            continue
        cur += c
    if cur.strip():
        parts.append(cur.strip())
    return parts


def _key_split(text):
    """(key, rest) of 'key: rest' / 'key:'; None when the text is not a mapping entry."""
    quote = None
    for i, c in enumerate(text):
        if quote:
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == ":" and (i + 1 == len(text) or text[i + 1] == " "):
            key = text[:i].strip()
            if len(key) >= 2 and key[0] == key[-1] and key[0] in "\"'":
                key = key[1:-1]
            return key, text[i + 1:].strip()
    return None


def yaml_scalar(text):
    t = text.strip()
    if t == "" or t in ("~", "null", "Null", "NULL"):
        return None
    if t.startswith("{") and t.endswith("}"):
        out = {}
        for part in _split_flow(t[1:-1]):
            kv = _key_split(part)
            if kv:
                out[kv[0]] = yaml_scalar(kv[1])
        return out
    if t.startswith("[") and t.endswith("]"):
        return [yaml_scalar(p) for p in _split_flow(t[1:-1])]
    if len(t) >= 2 and t[0] == '"' and t[-1] == '"':
        try:
            return json.loads(t)
        except ValueError:
            return t[1:-1]
    if len(t) >= 2 and t[0] == "'" and t[-1] == "'":
        return t[1:-1].replace("''", "'")
    if t in ("true", "True", "TRUE", "yes"):
        return True
    if t in ("false", "False", "FALSE", "no"):
        return False
    try:
        return int(t)
    except ValueError:
        pass
    try:
        return float(t)
    except ValueError:
        return t


def parse_yaml(text):
    lines = []
    for raw in text.splitlines():
        line = _strip_comment(raw).rstrip()
        if not line.strip() or line.strip() in ("---", "..."):
            continue
        lines.append([len(line) - len(line.lstrip(" ")), line.strip()])
    pos = [0]

    def is_item(content):
        return content == "-" or content.startswith("- ")

    def block(indent):
        if pos[0] >= len(lines):
            return None
        return seq(indent) if is_item(lines[pos[0]][1]) else mapping(indent)

    def mapping(indent):
        out = {}
        while pos[0] < len(lines) and lines[pos[0]][0] == indent and not is_item(lines[pos[0]][1]):
            kv = _key_split(lines[pos[0]][1])
            pos[0] += 1
            if kv is None:
                continue
            key, rest = kv
            if rest:
                out[key] = yaml_scalar(rest)
            elif pos[0] < len(lines) and (lines[pos[0]][0] > indent or
                                          (lines[pos[0]][0] == indent and is_item(lines[pos[0]][1]))):
                out[key] = block(lines[pos[0]][0])
            else:
                out[key] = None
        return out

    def seq(indent):
        out = []
        while pos[0] < len(lines) and lines[pos[0]][0] == indent and is_item(lines[pos[0]][1]):
            rest = lines[pos[0]][1][1:].strip()
            if not rest:
                pos[0] += 1
                out.append(block(lines[pos[0]][0]) if pos[0] < len(lines) and lines[pos[0]][0] > indent else None)
            elif _key_split(rest) is not None and not rest.startswith(("{", "[", '"', "'")):
                lines[pos[0]] = [indent + len(lines[pos[0]][1]) - len(rest), rest]  # the item's keys align here
                out.append(mapping(lines[pos[0]][0]))
            else:
                pos[0] += 1
                out.append(yaml_scalar(rest))
        return out

    if not lines:
        return {}
    result = block(lines[0][0])
    return result if result is not None else {}


# ----------------------------------------------------------------------------------------------------
# Geodesy: WGS84 geodetic -> local ENU at the map origin (exact, via ECEF)
# ----------------------------------------------------------------------------------------------------

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)


def _ecef(lat_deg, lon_deg, h_m):
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    s = math.sin(la)
    n = WGS84_A / math.sqrt(1.0 - WGS84_E2 * s * s)
    return ((n + h_m) * math.cos(la) * math.cos(lo), (n + h_m) * math.cos(la) * math.sin(lo),
            (n * (1.0 - WGS84_E2) + h_m) * s)


class LocalEnu:
    """Local east-north-up tangent plane at (lat0, lon0, h0)."""

    def __init__(self, lat0_deg, lon0_deg, h0_m):
        self.h0 = h0_m
        self.o = _ecef(lat0_deg, lon0_deg, h0_m)
        la, lo = math.radians(lat0_deg), math.radians(lon0_deg)
        self.sla, self.cla, self.slo, self.clo = math.sin(la), math.cos(la), math.sin(lo), math.cos(lo)

    def to_local(self, lat_deg, lon_deg, h_m=None):
        x, y, z = _ecef(lat_deg, lon_deg, self.h0 if h_m is None else h_m)
        dx, dy, dz = x - self.o[0], y - self.o[1], z - self.o[2]
        e = -self.slo * dx + self.clo * dy
        n = -self.sla * self.clo * dx - self.sla * self.slo * dy + self.cla * dz
        return e, n


# ----------------------------------------------------------------------------------------------------
# Lanelet2 map
# ----------------------------------------------------------------------------------------------------

class RoadMap:
    """Lanelet bounds and polygons in the map frame, with a grid index for on-road queries."""

    CELL_M = 25.0

    def __init__(self, path, origin):
        self.bounds = []  # (points, dashed)
        self.polygons = []  # (points, bbox)
        self.lanelets = 0
        root = ET.parse(path).getroot()
        enu = LocalEnu(*origin) if origin else None
        nodes = {}
        first = None
        for n in root.iter("node"):
            tags = {t.get("k"): t.get("v") for t in n.iter("tag")}
            lx, ly = fnum(tags.get("local_x")), fnum(tags.get("local_y"))
            if lx is not None and ly is not None:
                nodes[n.get("id")] = (lx, ly)
                continue
            lat, lon = fnum(n.get("lat")), fnum(n.get("lon"))
            if lat is None or lon is None:
                PROBLEMS.skip("map.osm nodes")
                continue
            if enu is None:  # no manifest: the first node is the origin
                first = first or (lat, lon, fnum(tags.get("ele")) or 0.0)
                enu = LocalEnu(*first)
            nodes[n.get("id")] = enu.to_local(lat, lon, fnum(tags.get("ele")))
        ways = {}
        way_dashed = {}
        for w in root.iter("way"):
            pts = [nodes[nd.get("ref")] for nd in w.iter("nd") if nd.get("ref") in nodes]
            ways[w.get("id")] = pts
            tags = {t.get("k"): t.get("v") for t in w.iter("tag")}
            way_dashed[w.get("id")] = tags.get("subtype") == "dashed" or tags.get("type") == "virtual"
        used = set()
        for r in root.iter("relation"):
            tags = {t.get("k"): t.get("v") for t in r.iter("tag")}
            if tags.get("type") != "lanelet":
                continue
            members = {m.get("role"): m.get("ref") for m in r.iter("member") if m.get("type") == "way"}
            left, right = ways.get(members.get("left")), ways.get(members.get("right"))
            if not left or not right or len(left) < 2 or len(right) < 2:
                PROBLEMS.skip("map.osm lanelets")
                continue
            self.lanelets += 1
            for role in ("left", "right"):
                wid = members[role]
                if wid not in used:
                    used.add(wid)
                    self.bounds.append((ways[wid], way_dashed.get(wid, False)))
            # Lanelet2 bounds run in the driving direction on both sides.
            poly = list(left) + list(reversed(right))
            xs, ys = [p[0] for p in poly], [p[1] for p in poly]
            self.polygons.append((poly, (min(xs), min(ys), max(xs), max(ys))))
        self.grid = collections.defaultdict(list)
        for i, (_, (x0, y0, x1, y1)) in enumerate(self.polygons):
            for gx in range(int(math.floor((x0 - ON_ROAD_MARGIN_M) / self.CELL_M)),
                            int(math.floor((x1 + ON_ROAD_MARGIN_M) / self.CELL_M)) + 1):
                for gy in range(int(math.floor((y0 - ON_ROAD_MARGIN_M) / self.CELL_M)),
                                int(math.floor((y1 + ON_ROAD_MARGIN_M) / self.CELL_M)) + 1):
                    self.grid[(gx, gy)].append(i)
        pts = [p for b, _ in self.bounds for p in b]
        self.extent = ((min(p[0] for p in pts), min(p[1] for p in pts), max(p[0] for p in pts),
                        max(p[1] for p in pts)) if pts else None)

    @staticmethod
    def _inside(x, y, poly):
        c = False
        j = len(poly) - 1
        for i in range(len(poly)):
            xi, yi = poly[i]
            xj, yj = poly[j]
            if (yi > y) != (yj > y) and x < xi + (y - yi) * (xj - xi) / (yj - yi):
                c = not c
            j = i
        return c

    @staticmethod
    def _edge_distance(x, y, poly):
        best = float("inf")
        for i in range(len(poly)):
            ax, ay = poly[i - 1]
            bx, by = poly[i]
            dx, dy = bx - ax, by - ay
            ll = dx * dx + dy * dy
            t = 0.0 if ll == 0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / ll))
            best = min(best, math.hypot(x - ax - t * dx, y - ay - t * dy))
        return best

    def on_road(self, x, y, margin_m=ON_ROAD_MARGIN_M):
        """Inside a lanelet or within margin_m of one (the world model's on-road test)."""
        cands = self.grid.get((int(math.floor(x / self.CELL_M)), int(math.floor(y / self.CELL_M))), ())
        near = []
        for i in cands:
            poly, (x0, y0, x1, y1) = self.polygons[i]
            if x0 - margin_m <= x <= x1 + margin_m and y0 - margin_m <= y <= y1 + margin_m:
                if self._inside(x, y, poly):
                    return True
                near.append(poly)
        return any(self._edge_distance(x, y, p) <= margin_m for p in near)


# ----------------------------------------------------------------------------------------------------
# SVG plots
# ----------------------------------------------------------------------------------------------------

def nice_ticks(lo, hi, target=8):
    """Round tick values covering [lo, hi]."""
    if hi <= lo:
        hi = lo + 1.0
    raw = (hi - lo) / max(1, target)
    mag = 10 ** math.floor(math.log10(raw))
    step = mag
    for m in (1, 2, 2.5, 5, 10):
        if m * mag >= raw:
            step = m * mag
            break
    first = math.ceil(lo / step - 1e-9) * step
    ticks = []
    v = first
    while v <= hi + step * 1e-9:
        ticks.append(round(v, 10))
        v += step
    return ticks, step


def tick_label(v, step):
    if step >= 1 and abs(v - round(v)) < 1e-9:
        return f"{int(round(v))}"
    digits = max(0, -int(math.floor(math.log10(step))) + (1 if step * 10 ** math.ceil(-math.log10(step)) % 1 else 0))
    digits = min(digits, 4)
    return f"{v:.{digits}f}"


class Plot:
    """One SVG chart: data-space axes, ticks, grid, clipped marks, legend."""

    def __init__(self, width, height, xlim, ylim, xlabel, ylabel, title=None, equal=False,
                 margin=(48, 24, 52, 70)):
        self.w, self.h = width, height
        self.mt, self.mr, self.mb, self.ml = margin
        if title:
            self.mt += 6
        self.title = title
        self.xlabel, self.ylabel = xlabel, ylabel
        x0, x1 = xlim
        y0, y1 = ylim
        if x1 <= x0:
            x0, x1 = x0 - 1, x0 + 1
        if y1 <= y0:
            y0, y1 = y0 - 1, y0 + 1
        pw, ph = self.w - self.ml - self.mr, self.h - self.mt - self.mb
        if equal:  # same metres per pixel on both axes: widen the tighter range
            sx, sy = (x1 - x0) / pw, (y1 - y0) / ph
            s = max(sx, sy)
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            x0, x1 = cx - s * pw / 2, cx + s * pw / 2
            y0, y1 = cy - s * ph / 2, cy + s * ph / 2
        self.x0, self.x1, self.y0, self.y1 = x0, x1, y0, y1
        self.xlim_data = (x0, x1)
        self.pw, self.ph = pw, ph
        self.marks = []
        self.overlay = []
        self.legend = []
        self.clip_id = f"c{id(self)}"
        self.title_y = max(14, self.mt - 30)
        self.legend_y0 = self.mt - 12
        self.yticks = True

    def px(self, x):
        return self.ml + (x - self.x0) / (self.x1 - self.x0) * self.pw

    def py(self, y):
        return self.mt + (self.y1 - y) / (self.y1 - self.y0) * self.ph

    def _pts(self, pts):
        return " ".join(f"{self.px(x):.1f},{self.py(y):.1f}" for x, y in pts)

    def line(self, pts, colour, width=1.2, dash=None, opacity=1.0, title=None):
        """Polyline through pts; None entries break the line."""
        seg = []
        for p in list(pts) + [None]:
            if p is None or p[0] is None or p[1] is None:
                if len(seg) >= 2:
                    d = f' stroke-dasharray="{dash}"' if dash else ""
                    o = f' stroke-opacity="{opacity}"' if opacity < 1 else ""
                    t = f"<title>{esc(title)}</title>" if title else ""
                    self.marks.append(f'<polyline points="{self._pts(seg)}" fill="none" stroke="{colour}" '
                                      f'stroke-width="{width}"{d}{o} stroke-linejoin="round">{t}</polyline>')
                elif len(seg) == 1:
                    self.points(seg, colour, r=width, opacity=opacity)
                seg = []
            else:
                seg.append(p)

    def polygon(self, pts, fill, stroke="none", width=0.5, opacity=1.0):
        self.marks.append(f'<polygon points="{self._pts(pts)}" fill="{fill}" fill-opacity="{opacity}" '
                          f'stroke="{stroke}" stroke-width="{width}"/>')

    def points(self, pts, colour, r=2.0, marker="circle", opacity=1.0, stroke=None):
        o = f' opacity="{opacity}"' if opacity < 1 else ""
        parts = []
        for x, y in pts:
            if x is None or y is None:
                continue
            X, Y = self.px(x), self.py(y)
            if marker == "circle":
                parts.append(f'<circle cx="{X:.1f}" cy="{Y:.1f}" r="{r}"/>')
            elif marker == "square":
                parts.append(f'<rect x="{X - r:.1f}" y="{Y - r:.1f}" width="{2 * r}" height="{2 * r}"/>')
            elif marker == "triangle":
                parts.append(f'<polygon points="{X:.1f},{Y - 1.3 * r:.1f} {X - 1.15 * r:.1f},{Y + 0.7 * r:.1f} '
                             f'{X + 1.15 * r:.1f},{Y + 0.7 * r:.1f}"/>')
            elif marker == "cross":
                parts.append(f'<path d="M{X - r:.1f},{Y - r:.1f}L{X + r:.1f},{Y + r:.1f}M{X - r:.1f},{Y + r:.1f}'
                             f'L{X + r:.1f},{Y - r:.1f}"/>')
        if not parts:
            return
        if marker == "cross":
            self.marks.append(f'<g fill="none" stroke="{colour}" stroke-width="1.4"{o}>' + "".join(parts) + "</g>")
        else:
            s = f' stroke="{stroke}" stroke-width="0.8"' if stroke else ""
            self.marks.append(f'<g fill="{colour}"{s}{o}>' + "".join(parts) + "</g>")

    def ring(self, x, y, r_px, colour):
        self.marks.append(f'<circle cx="{self.px(x):.1f}" cy="{self.py(y):.1f}" r="{r_px}" fill="none" '
                          f'stroke="{colour}" stroke-width="2.5"/>')

    def text(self, x, y, s, colour="#222", size=10, anchor="start", data=True, weight="normal", halo=True):
        """Text at data (x, y), or pixel (x, y) when data=False; halo = a white outline for legibility."""
        X, Y = (self.px(x), self.py(y)) if data else (x, y)
        h = ' paint-order="stroke" stroke="#fff" stroke-width="2.5" stroke-opacity="0.8"' if halo else ""
        (self.marks if data else self.overlay).append(
            f'<text x="{X:.1f}" y="{Y:.1f}" font-size="{size}" fill="{colour}" text-anchor="{anchor}" '
            f'font-weight="{weight}"{h}>{esc(s)}</text>')

    def add_legend(self, label, colour, kind="line", dash=None, width=2.0, opacity=1.0):
        self.legend.append((label, colour, kind, dash, width, opacity))

    def hline(self, y, colour="#444", dash="4 3", width=1.0):
        if self.y0 <= y <= self.y1:
            self.marks.append(f'<line x1="{self.ml}" x2="{self.ml + self.pw}" y1="{self.py(y):.1f}" '
                              f'y2="{self.py(y):.1f}" stroke="{colour}" stroke-dasharray="{dash}" '
                              f'stroke-width="{width}"/>')

    def render(self, legend_cols=None):
        out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.w}" height="{self.h}" '
               f'viewBox="0 0 {self.w} {self.h}" font-family="Helvetica, Arial, sans-serif">',
               f'<rect width="{self.w}" height="{self.h}" fill="#fff"/>',
               f'<defs><clipPath id="{self.clip_id}"><rect x="{self.ml}" y="{self.mt}" width="{self.pw}" '
               f'height="{self.ph}"/></clipPath></defs>']
        xt, xs = nice_ticks(self.x0, self.x1, max(3, int(self.pw / 90)))
        yt, ys = nice_ticks(self.y0, self.y1, max(3, int(self.ph / 45)))
        grid = []
        for v in xt:
            X = self.px(v)
            if self.ml - 0.5 <= X <= self.ml + self.pw + 0.5:
                grid.append(f'<line x1="{X:.1f}" x2="{X:.1f}" y1="{self.mt}" y2="{self.mt + self.ph}" stroke="#eee"/>')
                grid.append(f'<line x1="{X:.1f}" x2="{X:.1f}" y1="{self.mt + self.ph}" y2="{self.mt + self.ph + 5}" '
                            f'stroke="#333"/>')
                grid.append(f'<text x="{X:.1f}" y="{self.mt + self.ph + 18}" font-size="11" text-anchor="middle" '
                            f'fill="#333">{tick_label(v, xs)}</text>')
        for v in (yt if self.yticks else []):
            Y = self.py(v)
            if self.mt - 0.5 <= Y <= self.mt + self.ph + 0.5:
                grid.append(f'<line x1="{self.ml}" x2="{self.ml + self.pw}" y1="{Y:.1f}" y2="{Y:.1f}" stroke="#eee"/>')
                grid.append(f'<line x1="{self.ml - 5}" x2="{self.ml}" y1="{Y:.1f}" y2="{Y:.1f}" stroke="#333"/>')
                grid.append(f'<text x="{self.ml - 8}" y="{Y + 4:.1f}" font-size="11" text-anchor="end" '
                            f'fill="#333">{tick_label(v, ys)}</text>')
        out += grid
        out.append(f'<g clip-path="url(#{self.clip_id})">' + "".join(self.marks) + "</g>")
        out.append(f'<rect x="{self.ml}" y="{self.mt}" width="{self.pw}" height="{self.ph}" fill="none" '
                   f'stroke="#333"/>')
        out.append(f'<text x="{self.ml + self.pw / 2:.1f}" y="{self.h - 10}" font-size="12" text-anchor="middle" '
                   f'fill="#111">{esc(self.xlabel)}</text>')
        out.append(f'<text transform="translate(16,{self.mt + self.ph / 2:.1f}) rotate(-90)" font-size="12" '
                   f'text-anchor="middle" fill="#111">{esc(self.ylabel)}</text>')
        if self.title:
            out.append(f'<text x="{self.ml}" y="{self.title_y}" font-size="13" font-weight="bold" '
                       f'fill="#111">{esc(self.title)}</text>')
        if self.legend:
            x, y = self.ml, self.legend_y0
            for label, colour, kind, dash, width, opacity in self.legend:
                wlab = 34 + 6.2 * len(label)
                if x + wlab > self.w - 4 and x > self.ml:
                    x, y = self.ml, y + 14
                if kind == "line":
                    d = f' stroke-dasharray="{dash}"' if dash else ""
                    out.append(f'<line x1="{x}" x2="{x + 22}" y1="{y - 4}" y2="{y - 4}" stroke="{colour}" '
                               f'stroke-width="{width}" stroke-opacity="{opacity}"{d}/>')
                elif kind == "cross":
                    out.append(f'<path d="M{x + 7},{y - 8}L{x + 15},{y}M{x + 7},{y}L{x + 15},{y - 8}" '
                               f'stroke="{colour}" stroke-width="1.5" fill="none"/>')
                elif kind == "square":
                    out.append(f'<rect x="{x + 6}" y="{y - 9}" width="10" height="10" fill="{colour}" '
                               f'fill-opacity="{opacity}"/>')
                elif kind == "triangle":
                    out.append(f'<polygon points="{x + 11},{y - 10} {x + 5},{y} {x + 17},{y}" fill="{colour}"/>')
                else:
                    out.append(f'<circle cx="{x + 11}" cy="{y - 4}" r="3.5" fill="{colour}" '
                               f'fill-opacity="{opacity}"/>')
                out.append(f'<text x="{x + 27}" y="{y}" font-size="11" fill="#222">{esc(label)}</text>')
                x += wlab
        out += self.overlay
        out.append("</svg>")
        return "\n".join(out)

    def legend_rows(self):
        """Lines the legend needs at this width (to size the top margin)."""
        rows, x = 1, self.ml
        for label, *_ in self.legend:
            wlab = 34 + 6.2 * len(label)
            if x + wlab > self.w - 4 and x > self.ml:
                rows, x = rows + 1, self.ml
            x += wlab
        return rows


def make_plot(width, height, xlim, ylim, xlabel, ylabel, legend, title=None, equal=False, left=70):
    """A Plot whose top margin fits its legend (legend: list of add_legend argument tuples)."""
    probe = Plot(width, height, xlim, ylim, xlabel, ylabel)
    for item in legend:
        probe.add_legend(*item)
    rows = probe.legend_rows() if legend else 0
    title_h = 22 if title else 0
    top = 10 + title_h + 14 * rows + 6
    p = Plot(width, height + 14 * max(0, rows - 1), xlim, ylim, xlabel, ylabel, title, equal,
             margin=(top - (6 if title else 0), 24, 52, left))
    p.title_y = 20
    p.legend_y0 = 10 + title_h + 12
    for item in legend:
        p.add_legend(*item)
    return p


def break_gaps(pts, max_gap):
    """Inserts None (a line break) where consecutive x values are more than max_gap apart."""
    out, last = [], None
    for p in pts:
        if p is not None and last is not None and p[0] - last > max_gap:
            out.append(None)
        out.append(p)
        last = p[0] if p is not None else None
    return out


def pad(lo, hi, frac=0.04, minimum=1.0):
    span = max(hi - lo, minimum)
    return lo - span * frac, hi + span * frac


# ----------------------------------------------------------------------------------------------------
# Inputs
# ----------------------------------------------------------------------------------------------------

class Data:
    """Everything the report reads, each attribute None when its file is absent."""

    def __init__(self, out):
        self.out = out
        self.sim = os.path.join(out, "sim")
        self.eval = os.path.join(out, "eval")
        self.files = {}
        self.counts = {}
        man_path = os.path.join(self.sim, "manifest.yaml")
        self.manifest = None
        if os.path.isfile(man_path):
            try:
                with open(man_path, encoding="utf-8") as f:
                    self.manifest = parse_yaml(f.read())
                if not isinstance(self.manifest, dict):
                    raise ValueError("not a mapping")
            except (OSError, ValueError) as e:
                PROBLEMS.note(f"manifest.yaml: not readable ({e})")
                self.manifest = None
        self._seen("sim/manifest.yaml", self.manifest is not None)
        self.origin = None
        o = get(self.manifest, "map_frame", "origin")
        if isinstance(o, dict) and as_float(o.get("latitude_deg")) is not None:
            self.origin = (as_float(o.get("latitude_deg")), as_float(o.get("longitude_deg")) or 0.0,
                           as_float(o.get("altitude_m")) or 0.0)
        self.tick_s = as_float(get(self.manifest, "truth", "tick_s")) or 0.1
        self.agents = [a for a in (get(self.manifest, "agents") or []) if isinstance(a, dict) and a.get("id")]

        # Ground truth.
        self.truth = self._truth_vehicles(os.path.join(self.sim, "truth_vehicles.csv"))
        self.truth_agents = self._truth_agents(os.path.join(self.sim, "truth_agents.csv"))
        self.clutter = self._clutter(os.path.join(self.sim, "clutter.csv"))
        map_path = os.path.join(self.sim, get(self.manifest, "map") or "map.osm")
        self.road = None
        if os.path.isfile(map_path):
            try:
                self.road = RoadMap(map_path, self.origin)
                if not self.road.polygons:
                    PROBLEMS.note("map.osm: no lanelets")
                    self.road = None
            except (ET.ParseError, OSError, ValueError) as e:
                PROBLEMS.note(f"map.osm: not readable ({e})")
                self.road = None
        self._seen("sim/map.osm", self.road is not None)

        # Platform output.
        self.tracks = self._tracks(os.path.join(out, "tracks.csv"))
        self.refined = self._tracks(os.path.join(out, "tracks_refined.csv"))
        self.detections = self._detections(os.path.join(out, "detections.csv"))
        self.summary = read_json(os.path.join(out, "summary.json"))
        self._seen("summary.json", self.summary is not None)
        self.fused_eval = read_json(os.path.join(self.eval, "fused.json"))
        self._seen("eval/fused.json", self.fused_eval is not None)
        self.refined_eval = read_json(os.path.join(self.eval, "refined.json"))
        self._seen("eval/refined.json", self.refined_eval is not None)
        self.postprocess = read_json(os.path.join(self.eval, "postprocess.json"))
        self._seen("eval/postprocess.json", self.postprocess is not None)
        names = [a["id"] for a in self.agents]
        for p in sorted(glob.glob(os.path.join(self.eval, "detection_*.json"))):
            n = os.path.basename(p)[len("detection_"):-len(".json")]
            if n not in names:
                names.append(n)
        self.detection_eval = {}
        for n in names:
            d = read_json(os.path.join(self.eval, f"detection_{n}.json"))
            self._seen(f"eval/detection_{n}.json", d is not None)
            if d is not None:
                self.detection_eval[n] = d
        self.agent_ids = names or sorted({a for r in (self.truth or []) for a in r["vis"]})
        # Offline batch of the DDS recording, and each agent alone through the batch mode.
        self.offline_compare = read_json(os.path.join(self.eval, "offline_vs_live.json"))
        self._seen("eval/offline_vs_live.json", self.offline_compare is not None)
        self.offline_eval = read_json(os.path.join(self.eval, "offline.json"))
        self._seen("eval/offline.json", self.offline_eval is not None)
        self.single_eval = {}
        for n in self.agent_ids:
            d = read_json(os.path.join(self.eval, f"single_{n}.json"))
            self._seen(f"eval/single_{n}.json", d is not None)
            if d is not None:
                self.single_eval[n] = d

        # Time base: the drive's start.
        self.t0 = as_float(get(self.manifest, "start_time_s"))
        if self.t0 is None:
            starts = [min(r["t"] for r in x) for x in (self.truth, self.tracks) if x]
            self.t0 = min(starts) if starts else 0.0
        # Tables stamped on another clock than the truth (e.g. a live-clock run) cannot be matched to it.
        self.warnings = []
        if self.truth:
            lo, hi = min(r["t"] for r in self.truth), max(r["t"] for r in self.truth)
            for name, rows in (("tracks.csv", self.tracks), ("tracks_refined.csv", self.refined),
                               ("detections.csv", self.detections)):
                if rows:
                    inside = sum(1 for r in rows if lo - 0.5 <= r["t"] <= hi + 0.5)
                    if inside < 0.5 * len(rows):
                        self.warnings.append(
                            f"{name}: {len(rows) - inside:,} of {len(rows):,} rows are stamped outside the truth's "
                            f"time span ({lo:.1f} to {hi:.1f} s since the epoch; first row at {rows[0]['t']:.1f} s): "
                            "a different clock (live instead of data clock?), so comparisons with the truth are "
                            "empty or wrong.")

    def _seen(self, name, ok, rows=None):
        self.files[name] = ok
        if rows is not None:
            self.counts[name] = rows

    def state(self, *names):
        """'x.csv missing' / 'x.csv has no rows' for each named input, joined."""
        out = []
        for n in names:
            if not self.files.get(n):
                out.append(f"{n} missing")
            elif self.counts.get(n) == 0:
                out.append(f"{n} has no rows")
            else:
                out.append(f"{n} read")
        return ", ".join(out)

    def tick(self, t):
        return int(round((t - self.t0) / self.tick_s))

    def _truth_vehicles(self, path):
        rows = read_csv(path, ["id", "time", "x_m", "y_m"])
        self._seen("sim/truth_vehicles.csv", rows is not None)
        if rows is None:
            return None
        out = []
        for r in rows:
            t, x, y = fnum(r["time"]), fnum(r["x_m"]), fnum(r["y_m"])
            if t is None or x is None or y is None:
                PROBLEMS.skip("truth_vehicles.csv")
                continue
            vis = {}
            for part in (r.get("visible_by") or "").split(";"):
                a, _, n = part.partition(":")
                if a and fnum(n) is not None:
                    vis[a.strip()] = int(fnum(n))
            lane, total = fnum(r.get("lane_id")), fnum(r.get("total_lanes"))
            out.append({"id": r["id"].strip(), "t": t, "x": x, "y": y, "s": fnum(r.get("s")),
                        "lane": int(lane) if lane is not None else None,
                        "total": int(total) if total is not None else None,
                        "lanelet": (r.get("lanelet_id") or "").strip(), "vis": vis,
                        "agent": (r.get("agent") or "").strip(), "heading": fnum(r.get("heading_deg")),
                        "speed": fnum(r.get("speed"))})
        return out

    def _truth_agents(self, path):
        rows = read_csv(path, ["agent", "time", "x_m", "y_m"])
        self._seen("sim/truth_agents.csv", rows is not None)
        if rows is None:
            return None
        out = collections.defaultdict(list)
        for r in rows:
            t, x, y = fnum(r["time"]), fnum(r["x_m"]), fnum(r["y_m"])
            if t is None or x is None or y is None:
                PROBLEMS.skip("truth_agents.csv")
                continue
            out[r["agent"].strip()].append((t, x, y))
        for v in out.values():
            v.sort()
        return dict(out)

    def _clutter(self, path):
        rows = read_csv(path, ["x_m", "y_m"])
        self._seen("sim/clutter.csv", rows is not None)
        if rows is None:
            return None
        out = []
        for r in rows:
            x, y = fnum(r["x_m"]), fnum(r["y_m"])
            if x is None or y is None:
                PROBLEMS.skip("clutter.csv")
                continue
            out.append({"kind": (r.get("kind") or "object").strip(), "x": x, "y": y,
                        "heading": fnum(r.get("heading_deg")) or 0.0, "length": fnum(r.get("length")) or 1.0,
                        "width": fnum(r.get("width")) or 1.0})
        return out

    def _tracks(self, path):
        name = os.path.relpath(path, self.out)
        rows = read_csv(path, ["ID", "Time", "pos_x_sv_m", "pos_y_sv_m"], allow_empty=True)
        self._seen(name, rows is not None, len(rows) if rows is not None else None)
        if rows is None:
            return None
        out = []
        for r in rows:
            t, x, y = fnum(r["Time"]), fnum(r["pos_x_sv_m"]), fnum(r["pos_y_sv_m"])
            if t is None or x is None or y is None or not r["ID"].strip():
                PROBLEMS.skip(os.path.basename(path))
                continue
            lane, total = fnum(r.get("lane_id_sv")), fnum(r.get("total_lanes"))
            lanelet = (r.get("lanelet_id_sv") or "").strip()
            out.append({"id": r["ID"].strip(), "t": t, "x": x, "y": y, "s": fnum(r.get("pos_x_sv_f")),
                        "d": fnum(r.get("pos_y_sv_f")), "dist": fnum(r.get("distance_sv")),
                        "lane": int(lane) if lane is not None else None,
                        "total": int(total) if total is not None else None,
                        "lanelet": lanelet, "off_road": (r.get("off_road") or "").strip() in ("1", "true"),
                        "heading": fnum(r.get("heading_sv_m")), "speed": fnum(r.get("speed_sv")),
                        "observed_by": [a for a in (r.get("observed_by") or "").split("|") if a],
                        "outlier": (r.get("outlier_replaced") or "").strip() == "1",
                        "reconstructed": (r.get("reconstructed") or "").strip() == "1",
                        "merged_from": (r.get("merged_from") or "").strip()})
        out.sort(key=lambda r: (r["t"], r["id"]))
        return out

    def _detections(self, path):
        rows = read_csv(path, ["time_s", "agent_id", "x_m", "y_m"], allow_empty=True)
        self._seen("detections.csv", rows is not None, len(rows) if rows is not None else None)
        if rows is None:
            return None
        out = []
        for r in rows:
            t, x, y = fnum(r["time_s"]), fnum(r["x_m"]), fnum(r["y_m"])
            if t is None or x is None or y is None:
                PROBLEMS.skip("detections.csv")
                continue
            out.append({"t": t, "agent": r["agent_id"].strip(), "x": x, "y": y, "cls": (r.get("class") or "")})
        return out

    # Derived lookups --------------------------------------------------------------------------------

    def reference_agent(self):
        cavs = [a["id"] for a in self.agents if a.get("kind") == "cav"]
        return "cav1" if "cav1" in cavs or not cavs else cavs[0]

    def followed_agent(self):
        ref = self.reference_agent()
        cavs = [a for a in self.agents if a.get("kind") == "cav" and a["id"] != ref]
        if cavs:
            return cavs[0]
        return {"id": "cav2"} if ref != "cav2" else None

    def truth_by_tick(self):
        if not hasattr(self, "_tbt"):
            self._tbt = collections.defaultdict(list)
            for r in self.truth or []:
                self._tbt[self.tick(r["t"])].append(r)
        return self._tbt


def by_tick(data, rows):
    out = collections.defaultdict(list)
    for r in rows or []:
        out[data.tick(r["t"])].append(r)
    return out


def agent_pose_at(data, agent, t):
    """Linear interpolation of an agent's truth position at time t; None outside its samples."""
    series = (data.truth_agents or {}).get(agent)
    if not series:
        return None
    cache = data.__dict__.setdefault("_agent_times", {})
    times = cache.get(agent)
    if times is None:
        times = cache[agent] = [s[0] for s in series]
    i = bisect.bisect_left(times, t)
    if i < len(series) and abs(series[i][0] - t) < 1e-6:
        return series[i][1], series[i][2]
    if i == 0 or i >= len(series):
        return None
    (ta, xa, ya), (tb, xb, yb) = series[i - 1], series[i]
    if tb - ta > 1.0:
        return None
    w = (t - ta) / (tb - ta)
    return xa + w * (xb - xa), ya + w * (yb - ya)


def match_tick(truth_rows, track_rows, gate=GATE_M):
    """Greedy nearest-first one-to-one matching of truth to track rows: {truth index: track row}."""
    pairs = []
    for i, g in enumerate(truth_rows):
        for r in track_rows:
            d = math.hypot(g["x"] - r["x"], g["y"] - r["y"])
            if d <= gate:
                pairs.append((d, i, id(r), r))
    pairs.sort(key=lambda p: p[0])
    used_g, used_r, out = set(), set(), {}
    for d, i, rid, r in pairs:
        if i in used_g or rid in used_r:
            continue
        used_g.add(i)
        used_r.add(rid)
        out[i] = r
    return out


def seen_by(vis):
    return sorted(a for a, n in vis.items() if n >= MIN_POINTS)


def lane_key(lane, total):
    """Panel of the time-space diagram: 'lane N' on multi-lane roads, 'single-lane road' (the ramp)."""
    if lane is None:
        return None
    if total == 1:
        return "single-lane road (on-ramp)"
    return f"lane {lane}"


def lane_order(key):
    if key.startswith("lane "):
        try:
            return (0, int(key[5:]))
        except ValueError:
            return (1, 0)
    return (2, 0)


# ----------------------------------------------------------------------------------------------------
# Sections
# ----------------------------------------------------------------------------------------------------

def note(text):
    return f'<p class="note">{text}</p>'


def table(header, rows, cls="data"):
    h = "".join(f"<th>{c}</th>" for c in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="{cls}"><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>'


def figure(svg, caption):
    return f'<figure>{svg}<figcaption>{caption}</figcaption></figure>'


def section_summary(data):
    parts = []
    m = data.manifest
    if m is None:
        parts.append(note("sim/manifest.yaml missing: scenario, duration and agents unknown."))
    else:
        start = as_float(m.get("start_time_s"))
        start_txt = (datetime.datetime.fromtimestamp(start, datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
                     if start is not None else "&mdash;")
        o = data.origin
        stats = m.get("stats") if isinstance(m.get("stats"), dict) else {}
        rows = [("Scenario", esc(m.get("scenario", "?"))), ("Seed", fmt(m.get("seed"))),
                ("Duration", fmt(as_float(m.get("duration_s")), 1, " s")), ("Start", start_txt),
                ("Map frame", esc(get(m, "map_frame", "kind") or "?") +
                 (f" at {o[0]:.6f}&deg;, {o[1]:.6f}&deg;, {o[2]:.1f} m" if o else "")),
                ("Truth", f"{fmt(stats.get('vehicles'))} vehicles, {fmt(stats.get('truth_rows'))} rows, "
                          f"{fmt(stats.get('lane_changes'))} lane changes, {fmt(stats.get('merges'))} merges, "
                          f"tick {data.tick_s:.2f} s")]
        parts.append(table(["", ""], rows, cls="kv"))
        arows = []
        for a in data.agents:
            arows.append([esc(a["id"]), esc(a.get("kind", "")), fmt(a.get("vehicle_id")),
                          fmt(as_float(a.get("clock_offset_s")) * 1e3 if as_float(a.get("clock_offset_s")) is not None
                              else None, 1, " ms"),
                          esc(get(a, "lidar", "model") or ""),
                          esc(f"{get(a, 'gnss', 'format') or ''} {get(a, 'gnss', 'rate_hz') or ''} Hz"),
                          fmt(as_float(get(a, "body", "length_m")), 2, " m")])
        if arows:
            parts.append("<h3>Agents</h3>" + table(["agent", "kind", "vehicle_id", "clock offset", "LiDAR",
                                                     "GNSS", "length"], arows))

    # Metrics per stage.
    rows = []
    for agent, d in data.detection_eval.items():
        o = d.get("overall") or {}
        rng = f"{fmt(as_float(o.get('from_m')), 0)}&ndash;{fmt(as_float(o.get('to_m')), 0)} m"
        rows.append([f"detection {esc(agent)} ({rng})", fmt(as_float(o.get("recall"))),
                     fmt(as_float(o.get("precision"))), "&mdash;", "&mdash;", "&mdash;", "&mdash;",
                     fmt(as_float(o.get("median_centre_error_m"))) + " <small>(median centre)</small>",
                     fmt(o.get("truth")), fmt(o.get("false_positives"))])
    for name, d in (("fused tracks", data.fused_eval), ("post-processed", data.refined_eval)):
        if d is None:
            rows.append([name, '<span class="miss">eval file missing</span>'] + [""] * 8)
            continue
        rows.append([name, fmt(as_float(d.get("recall"))), fmt(as_float(d.get("precision"))),
                     fmt(as_float(d.get("MOTA"))), fmt(d.get("id_switches")), fmt(as_float(d.get("HOTA"))),
                     fmt(as_float(d.get("IDF1"))), fmt(as_float(get(d, "errors", "position_rmse_m"))),
                     fmt(d.get("GT")), fmt(d.get("FP"))])
    parts.append("<h3>Metrics per stage</h3>")
    if not data.detection_eval and data.fused_eval is None and data.refined_eval is None:
        rows = []
    if rows:
        parts.append(table(["stage", "recall", "precision", "MOTA", "ID switches", "HOTA", "IDF1",
                            "position error [m]", "truth objects", "false positives"], rows))
        min_pts = next((d.get("min_points") for d in data.detection_eval.values() if "min_points" in d), MIN_POINTS)
        parts.append(note(f"Detection: <code>edge_agent detect-eval</code>, vehicles with &ge; {esc(min_pts)} LiDAR "
                          "returns must be found, bird's-eye centre gate; position error = median centre error. "
                          "Tracks: <code>fusion_server eval</code> (CLEAR MOT, HOTA, IDF1; centre gate "
                          f"{fmt(as_float(get(data.fused_eval or data.refined_eval or {}, 'config', 'gate_m')), 1)}"
                          " m); "
                          "position error = RMSE over matches. Recall/precision/MOTA/HOTA/IDF1 are fractions."))
        det_bins = _detection_bins(data)
        if det_bins:
            parts.append(det_bins)
    else:
        parts.append(note("No evaluation files in OUT/eval (detection_*.json, fused.json, refined.json)."))

    # Server counters.
    parts.append("<h3>Fusion server counters</h3>")
    s = data.summary
    if s is None:
        parts.append(note("summary.json missing."))
    else:
        top = [(k, v) for k, v in s.items() if not isinstance(v, (dict, list))]
        order = ["ticks", "rows", "tracks_born", "tracks_confirmed"]
        top.sort(key=lambda kv: (order.index(kv[0]) if kv[0] in order else len(order), kv[0]))
        cells = [[esc(k.replace("_", " ")), fmt(v, 3)] for k, v in top]
        half = (len(cells) + 1) // 2
        pairs = [cells[i] + (cells[i + half] if i + half < len(cells) else ["", ""]) for i in range(half)]
        parts.append(table(["counter", "value", "counter", "value"], pairs, cls="data counters"))
        ag = s.get("agents") if isinstance(s.get("agents"), dict) else {}
        arows = []
        for name, a in sorted(ag.items()):
            if not isinstance(a, dict):
                continue
            st = a.get("streams") if isinstance(a.get("streams"), dict) else {}
            det = st.get("detections") or {}
            ego = st.get("ego_state") or {}
            arows.append([esc(name), fmt(det.get("accepted")), fmt(ego.get("accepted")),
                          fmt(sum(int(v.get("out_of_order") or 0) for v in st.values() if isinstance(v, dict))),
                          fmt(sum(int(v.get("duplicates") or 0) for v in st.values() if isinstance(v, dict))),
                          fmt(as_float(a.get("clock_offset_ms")), 2, " ms"),
                          fmt(as_float(a.get("last_transport_delay_ms")), 2, " ms"), fmt(a.get("stale_transitions")),
                          fmt(a.get("clock_flagged")), fmt(a.get("frame_convention_flagged"))])
        if arows:
            parts.append(table(["agent", "detection frames", "ego states", "out of order", "duplicates",
                                "clock offset (est.)", "last transport delay", "stale transitions", "clock flagged",
                                "frame convention flagged"], arows))

    # Post-processing report.
    parts.append("<h3>Post-processing</h3>")
    p = data.postprocess
    if p is None:
        parts.append(note("eval/postprocess.json missing."))
    else:
        links = get(p, "linking", "links") or []
        rows = [("rows in / out", f"{fmt(p.get('input_rows'))} / {fmt(p.get('output_rows'))}"),
                ("tracks in / out", f"{fmt(p.get('input_tracks'))} / {fmt(p.get('output_tracks'))}"),
                ("outliers replaced (chi-square)", f"{fmt(get(p, 'outliers', 'rows_flagged'))} rows "
                 f"(map {fmt(get(p, 'outliers', 'map'))}, Frenet {fmt(get(p, 'outliers', 'frenet'))})"),
                ("ID-switch links", f"{len(links)} (fuzzy stage: candidates {fmt(get(p, 'linking', 'candidates'))}, "
                 f"rejected: lane {fmt(get(p, 'linking', 'rejected_lane'))}, implied speed "
                 f"{fmt(get(p, 'linking', 'rejected_implied_speed'))}, "
                 f"score {fmt(get(p, 'linking', 'rejected_score'))}; re-entry stage: "
                 f"{fmt(get(p, 'linking', 'reentry_links'))} links, "
                 f"{fmt(get(p, 'linking', 'unfilled_gaps'))} gaps left unfilled)"),
                ("reconstructed rows", fmt(p.get("reconstructed_rows"))),
                ("noise (estimated)", f"position {fmt(as_float(get(p, 'noise', 'map_position_sigma_m')))} m, "
                 f"speed {fmt(as_float(get(p, 'noise', 'map_speed_sigma_mps')))} m/s, heading "
                 f"{fmt(as_float(get(p, 'noise', 'map_heading_sigma_deg')), 2)}&deg;"),
                ("Frenet source", esc(p.get("frenet_source", "?")) +
                 (f", road-frame misses {fmt(p.get('road_frame_misses'))}" if "road_frame_misses" in p else ""))]
        parts.append(table(["", ""], rows, cls="kv"))
        misses, n_in = p.get("road_frame_misses"), p.get("input_rows")
        if isinstance(misses, int) and isinstance(n_in, int) and n_in and misses > 0.05 * n_in:
            parts.append(note(f"Warning: {misses:,} of {n_in:,} rows found no road frame when the Frenet columns "
                              "were recomputed from the map: check that postprocess used the server's map frame "
                              "kind (local ENU here)."))
    return "".join(parts)


def _detection_bins(data):
    """Per agent, recall and precision by range bin."""
    agents = [a for a, d in data.detection_eval.items() if isinstance(d.get("bins"), list) and d["bins"]]
    if not agents:
        return ""
    bins = []
    for a in agents:
        for b in data.detection_eval[a]["bins"]:
            k = (as_float(b.get("from_m")), as_float(b.get("to_m")))
            if k not in bins:
                bins.append(k)
    header = ["agent"] + [f"{fmt(lo, 0)}&ndash;{fmt(hi, 0)} m" for lo, hi in bins]
    rows = []
    for a in agents:
        by = {(as_float(b.get("from_m")), as_float(b.get("to_m"))): b for b in data.detection_eval[a]["bins"]}
        row = [esc(a)]
        for k in bins:
            b = by.get(k)
            row.append("&mdash;" if b is None else
                       f"{fmt(as_float(b.get('recall')))} / {fmt(as_float(b.get('precision')))} "
                       f"<small>({fmt(b.get('truth'))}, {fmt(as_float(b.get('median_centre_error_m')), 2)} m)</small>")
        rows.append(row)
    return ("<h3>Detection by range: recall / precision <small>(truth vehicles, median centre error)</small></h3>" +
            table(header, rows))


def _off_road_rows(data, rows):
    """Rows of a track table the map filter would call off the road."""
    if not rows:
        return []
    flagged = [r for r in rows if r["off_road"]]
    have_lanelets = any(r["lanelet"] not in ("", "0") for r in rows)
    if have_lanelets:
        return flagged + [r for r in rows if not r["off_road"] and r["lanelet"] in ("", "0")]
    if data.road is not None:  # a table written without a map: test against the lanelets ourselves
        return [r for r in rows if r["off_road"] or not data.road.on_road(r["x"], r["y"])]
    return flagged


def _clutter_marks(plot, clutter):
    colours = {"tree": "#2e7d32", "building": "#8d6e63", "sign_post": "#616161", "sign_face": "#9e9e9e",
               "barrier": "#ef6c00", "bin": "#5d4037"}
    kinds = collections.OrderedDict()
    for c in clutter:
        col = colours.get(c["kind"], "#777")
        kinds[c["kind"]] = col
        h = math.radians(c["heading"])
        ch, sh = math.cos(h), math.sin(h)
        hl, hw = max(c["length"], 0.6) / 2, max(c["width"], 0.6) / 2
        corners = [(c["x"] + ch * u - sh * v, c["y"] + sh * u + ch * v) for u, v in
                   ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]
        plot.polygon(corners, col, stroke=col, width=0.8, opacity=0.55)
    pts = [(c["x"], c["y"]) for c in clutter if c["kind"] != "building"]
    plot.points(pts, "#555", r=1.6, opacity=0.8)
    return kinds


def section_map(data):
    if data.road is None:
        return note("sim/map.osm missing or unreadable: no map view.")
    parts = []
    tracks = data.tracks
    off_tracks = _off_road_rows(data, tracks)
    off_ids = {id(r) for r in off_tracks}
    off_dets = []
    if data.detections:
        off_dets = [d for d in data.detections if not data.road.on_road(d["x"], d["y"])]

    def draw(plot, full):
        for poly, _ in data.road.polygons:
            plot.polygon(poly, "#e4e4e4")
        for pts, dashed in data.road.bounds:
            plot.line(pts, "#9a9a9a" if dashed else "#555", width=0.5 if full else 0.9,
                      dash=None if full or not dashed else "6 6")
        if data.clutter:
            _clutter_marks(plot, data.clutter)
        if tracks:
            by_id = collections.defaultdict(list)
            for r in tracks:
                if id(r) not in off_ids:
                    by_id[r["id"]].append(r)
            for tid, rs in by_id.items():
                pts, last = [], None
                for r in rs:
                    if last is not None and r["t"] - last > 0.5:
                        pts.append(None)
                    pts.append((r["x"], r["y"]))
                    last = r["t"]
                plot.line(pts, track_colour(tid), width=1.0 if full else 1.6, title=f"track {tid}")
        for i, (agent, series) in enumerate(sorted((data.truth_agents or {}).items())):
            xs = [(x, y) for _, x, y in series]
            if len({(round(x, 1), round(y, 1)) for x, y in xs}) <= 2:  # stationary (RSU)
                plot.points(xs[:1], agent_colour(agent, i), r=6, marker="triangle", stroke="#fff")
                plot.text(xs[0][0], xs[0][1], f"  {agent.upper()}", agent_colour(agent, i), 11, weight="bold")
            else:
                plot.line(xs, agent_colour(agent, i), width=2.5, dash="9 5", opacity=0.9)
        plot.points([(d["x"], d["y"]) for d in off_dets], "#e53935", r=1.2 if full else 2.0, opacity=0.6)
        plot.points([(r["x"], r["y"]) for r in off_tracks], "#b71c1c", r=3 if full else 4, marker="cross")

    legend = [("lanelet bounds", "#555", "line", None, 1.2), ("road surface", "#d8d8d8", "square")]
    for i, agent in enumerate(sorted(data.truth_agents or {})):
        series = data.truth_agents[agent]
        moving = len({(round(x, 1), round(y, 1)) for _, x, y in series}) > 2
        legend.append((f"{agent.upper()} path (truth)" if moving else agent.upper(), agent_colour(agent, i),
                       "line" if moving else "triangle", "9 5", 2.5, 0.9))
    if tracks:
        legend.append(("fused tracks (colour = track ID)", PALETTE[0], "line", None, 1.5))
    if off_tracks:
        legend.append(("track rows off the road (removed)", "#b71c1c", "cross"))
    if off_dets:
        legend.append(("received detections off the road", "#e53935", "circle"))
    if data.clutter:
        legend.append(("off-road objects (clutter.csv)", "#2e7d32", "square", None, 2, 0.55))

    x0, y0, x1, y1 = data.road.extent
    plot = make_plot(1000, 620, pad(x0, x1, 0.02), pad(y0, y1, 0.02), "x (east) [m]", "y (north) [m]", legend,
                     title="Map view (map frame)", equal=True)
    draw(plot, True)
    parts.append(figure(plot.render(), "Whole map. Fused trajectories from <code>tracks.csv</code>; the CAVs' "
                                      "true paths from <code>truth_agents.csv</code>."))

    # Zoom on the busiest stretch: where off-road false positives and the RSU are, else the CAVs' start.
    centre = None
    rsu = [s for a, s in (data.truth_agents or {}).items()
           if len({(round(x, 1), round(y, 1)) for _, x, y in s}) <= 2]
    if rsu:
        centre = (rsu[0][0][1], rsu[0][0][2])
    elif off_tracks:
        centre = (off_tracks[0]["x"], off_tracks[0]["y"])
    elif tracks:
        centre = (tracks[0]["x"], tracks[0]["y"])
    if centre:
        zoom = make_plot(1000, 520, (centre[0] - 160, centre[0] + 160), (centre[1] - 80, centre[1] + 80),
                         "x (east) [m]", "y (north) [m]", legend, title="Zoom around "
                         + ("the RSU (the on-ramp merge)" if rsu else "the first fused track"), equal=True)
        draw(zoom, False)
        parts.append(figure(zoom.render(), "Same layers at a readable scale: dashed lines are lane separators."))

    rows = []
    n_tracks_ids = len({r["id"] for r in tracks}) if tracks else 0
    if tracks is None:
        rows.append(["fused track rows", '<span class="miss">tracks.csv missing</span>', ""])
    elif not tracks:
        rows.append(["fused track rows", '<span class="miss">tracks.csv has no rows</span>', ""])
    else:
        rows.append(["fused track rows off the road", f"{len(off_tracks):,} of {len(tracks):,}",
                     f"{len({r['id'] for r in off_tracks})} of {n_tracks_ids} track IDs"])
    if data.detections is None:
        rows.append(["received detections off the road", '<span class="miss">detections.csv missing</span>', ""])
    else:
        per = collections.Counter(d["agent"] for d in off_dets)
        tot = collections.Counter(d["agent"] for d in data.detections)
        rows.append(["received detections off the road (map filter removes them)",
                     f"{len(off_dets):,} of {len(data.detections):,}",
                     ", ".join(f"{esc(a)} {per[a]:,}/{tot[a]:,}" for a in sorted(tot))])
    if data.clutter is not None:
        kinds = collections.Counter(c["kind"] for c in data.clutter)
        rows.append(["off-road objects in the scene", f"{len(data.clutter)}",
                     ", ".join(f"{esc(k)} {n}" for k, n in sorted(kinds.items()))])
    parts.append(table(["", "count", "detail"], rows))
    parts.append(note(f"Off the road = outside every lanelet of map.osm by more than {ON_ROAD_MARGIN_M} m (the world "
                      "model's on-road margin) for detections; for track rows, an empty or 0 "
                      "<code>lanelet_id_sv</code> "
                      "(or an <code>off_road</code> flag) in <code>tracks.csv</code>."))
    return "".join(parts)


def section_time_space(data):
    def lane_rows(rows):
        return [r for r in rows or [] if r["s"] is not None and lane_key(r["lane"], r["total"])]

    if not data.refined and not data.tracks:
        return note(f"{data.state('tracks.csv', 'tracks_refined.csv')}: no time-space diagram.")
    # The refined table is the product; fall back to the fused one when the refined Frenet/lane columns
    # are much sparser (e.g. recomputed from the map in another map frame).
    fallback = ""
    table_rows, name = (data.refined, "tracks_refined.csv") if data.refined else (data.tracks, "tracks.csv")
    with_lane = lane_rows(table_rows)
    if data.refined and data.tracks:
        share_ref = len(with_lane) / len(data.refined)
        with_lane_fused = lane_rows(data.tracks)
        share_fused = len(with_lane_fused) / len(data.tracks)
        if share_ref < 0.9 * share_fused:
            fallback = (f"tracks_refined.csv has Frenet and lane values on only {100 * share_ref:.0f} % of its rows "
                        f"(tracks.csv: {100 * share_fused:.0f} %), so the fused table is drawn. ")
            table_rows, name, with_lane = data.tracks, "tracks.csv", with_lane_fused
    if not with_lane:
        return note(f"{name} has no Frenet (pos_x_sv_f) and lane columns (a run without a map): no time-space "
                    "diagram.")
    parts = []
    missing = len(table_rows) - len(with_lane)
    keys = sorted({lane_key(r["lane"], r["total"]) for r in with_lane}, key=lane_order)
    truth = [g for g in (data.truth or []) if g["s"] is not None and lane_key(g["lane"], g["total"])]
    tmax = max(r["t"] for r in table_rows) - data.t0
    if data.truth:
        tmax = max(tmax, max(g["t"] for g in data.truth) - data.t0)
    agent_vehicle = {}
    for g in data.truth or []:
        if g["agent"]:
            agent_vehicle[g["id"]] = g["agent"]
    for key in keys:
        legend = [("truth (all vehicles)", "#bbb", "line", None, 1.2)]
        agents_here = sorted({agent_vehicle[g["id"]] for g in truth if g["id"] in agent_vehicle
                              and lane_key(g["lane"], g["total"]) == key})
        for a in agents_here:
            legend.append((f"{a.upper()} (truth)", agent_colour(a), "line", "5 3", 2.0))
        legend.append(("fused tracks (colour = ID, label = ID)", PALETTE[0], "line", None, 1.6))
        legend.append(("gap filled by post-processing", "#000", "line", "2 2", 2.0))
        ss = [r["s"] for r in with_lane if lane_key(r["lane"], r["total"]) == key]
        ylim = pad(min(ss), max(ss), 0.04, minimum=100.0)
        tall = ylim[1] - ylim[0] > 400
        plot = make_plot(1000, 400 if tall else 260, (0, math.ceil(tmax)), ylim, "time since start [s]",
                         "downtrack s [m]", legend, title=f"Time-space diagram: {key}")
        # Truth in the background.
        series = collections.defaultdict(list)
        for g in truth:
            series[g["id"]].append(g)
        for vid, gs in series.items():
            pts, last = [], None
            for g in gs:
                inside = lane_key(g["lane"], g["total"]) == key
                if not inside:
                    if pts and pts[-1] is not None:
                        pts.append(None)
                    last = None
                    continue
                if last is not None and (g["t"] - last["t"] > 0.35 or abs(g["s"] - last["s"]) > 40):
                    pts.append(None)
                pts.append((g["t"] - data.t0, g["s"]))
                last = g
            if vid in agent_vehicle:
                plot.line(pts, agent_colour(agent_vehicle[vid]), width=2.0, dash="5 3", opacity=0.9)
            else:
                plot.line(pts, "#bbb", width=1.0, opacity=0.8)
        # Tracks.
        by_id = collections.defaultdict(list)
        for r in with_lane:
            by_id[r["id"]].append(r)
        for tid, rs in by_id.items():
            pts, gap, label_pts, last, last_p = [], [], [], None, None
            for r in rs:
                if lane_key(r["lane"], r["total"]) != key:
                    last = None
                    pts.append(None)
                    continue
                if last is not None and (r["t"] - last["t"] > 0.35 or abs(r["s"] - last["s"]) > 40):
                    last = None
                    pts.append(None)
                p = (r["t"] - data.t0, r["s"])
                if last is None:
                    label_pts.append(p)
                elif r["reconstructed"] or last["reconstructed"]:
                    gap += [last_p, p, None]  # a segment touching a filled row
                pts.append(p)
                last, last_p = r, p
            col = track_colour(tid)
            plot.line(pts, col, width=1.6, title=f"track {tid}")
            plot.line(gap, "#000", width=2.0, dash="2 2")
            for lp in label_pts[:3]:
                plot.text(lp[0], lp[1], tid, col, 9, anchor="end")
        parts.append(figure(plot.render(), f"{esc(key)}: downtrack s of every row of <code>{name}</code> in this "
                                           "lane against time; a lane change ends a line in one panel and continues "
                                           "it in another."))
    extra = f" {missing:,} rows without Frenet/lane values are not drawn." if missing else ""
    parts.insert(0, note(f"{esc(fallback)}Source: <code>{name}</code> ({len(with_lane):,} rows, "
                         f"{len({r['id'] for r in with_lane})} track IDs); truth from truth_vehicles.csv.{extra} "
                         "Lane 1 = leftmost lane in the driving direction; each panel's s axis covers its own tracks."))
    return "".join(parts)


def _cav_track_series(data, rows, vehicle_rows, ref_agent):
    """Per tick, the track row nearest to the followed CAV's true centre (within 4 m)."""
    rows_by_tick = by_tick(data, rows)
    out = []
    for g in vehicle_rows:
        k = data.tick(g["t"])
        cands = rows_by_tick.get(k, [])
        best, bd = None, 4.0
        for r in cands:
            d = math.hypot(r["x"] - g["x"], r["y"] - g["y"])
            if d < bd:
                best, bd = r, d
        if best is None:
            continue
        dist = best["dist"]
        computed = False
        if dist is None:
            p = agent_pose_at(data, ref_agent, best["t"])
            if p is None:
                continue
            dist = math.hypot(best["x"] - p[0], best["y"] - p[1])
            computed = True
        out.append((k, dist, best, computed))
    return out


def section_distance(data):
    follow = data.followed_agent()
    ref = data.reference_agent()
    if not data.truth or not data.truth_agents or ref not in data.truth_agents:
        return note("truth_vehicles.csv or truth_agents.csv (with the reference CAV) missing: no inter-vehicle "
                    "distance.")
    if follow is None:
        return note("the manifest names no second CAV: no inter-vehicle distance.")
    fid = follow["id"]
    vid = follow.get("vehicle_id")
    vrows = [g for g in data.truth if vid is not None and g["id"] == str(vid)]
    if not vrows:
        vrows = [g for g in data.truth if g["agent"] == fid]
    if not vrows:
        return note(f"{esc(fid)} is not in truth_vehicles.csv: no inter-vehicle distance.")
    vrows.sort(key=lambda g: g["t"])
    truth_d = {}
    for g in vrows:
        p = agent_pose_at(data, ref, g["t"])
        if p is not None:
            truth_d[data.tick(g["t"])] = math.hypot(g["x"] - p[0], g["y"] - p[1])
    if not data.tracks and not data.refined:
        return note(f"{data.state('tracks.csv', 'tracks_refined.csv')}: only the true distance is known.")
    stages = []
    for name, rows, colour in (("before post-processing (tracks.csv)", data.tracks, "#1f77b4"),
                               ("after post-processing (tracks_refined.csv)", data.refined, "#2ca02c")):
        if rows:
            s = _cav_track_series(data, rows, vrows, ref)
            if s:
                stages.append((name, s, colour))
    if not stages:
        return note(f"no track within 4 m of {esc(fid.upper())}'s true position: the followed CAV was not tracked.")
    parts = []
    legend = [("ground truth (reference)", "#d62728", "line", None, 2.0)] + \
             [(n, c, "line", None, 1.6) for n, _, c in stages]
    ticks_all = sorted(truth_d)
    t_lo = min(min(k for k, *_ in s) for _, s, _ in stages) * data.tick_s
    t_hi = max(max(k for k, *_ in s) for _, s, _ in stages) * data.tick_s
    dvals = [truth_d[k] for k in ticks_all if t_lo - 1 <= k * data.tick_s <= t_hi + 1]
    dvals += [d for _, s, _ in stages for _, d, _, _ in s]
    p1 = make_plot(1000, 330, (math.floor(t_lo), math.ceil(t_hi)), pad(min(dvals), max(dvals), 0.08),
                   "time since start [s]", "distance [m]", legend,
                   title=f"(a) Distance {ref.upper()} reference point \u2192 {fid.upper()} centre")

    def series_pts(pairs):
        pts, last = [], None
        for k, v in pairs:
            if last is not None and k - last > 2:
                pts.append(None)
            pts.append((k * data.tick_s, v))
            last = k
        return pts

    stats = []
    err_series = []
    for name, s, colour in stages:
        p1.line(series_pts([(k, d) for k, d, _, _ in s]), colour, width=1.3)
        errs = [(k, d - truth_d[k]) for k, d, _, _ in s if k in truth_d]
        err_series.append((name, errs, colour))
        if errs:
            kmax, emax = max(errs, key=lambda e: abs(e[1]))
            rmse = math.sqrt(sum(e * e for _, e in errs) / len(errs))
            ids = collections.Counter(r["id"] for _, _, r, _ in s)
            stats.append([esc(name), fmt(abs(emax), 3, " m"), f"{kmax * data.tick_s:.1f} s", fmt(rmse, 3, " m"),
                          fmt(sum(e for _, e in errs) / len(errs), 3, " m"), f"{len(errs):,}",
                          ", ".join(f"{esc(t)} ({n})" for t, n in ids.most_common(6)),
                          "yes" if any(c for *_, c in s) else "no"])
    p1.line(series_pts([(k, truth_d[k]) for k in ticks_all]), "#d62728", width=1.6)
    parts.append(figure(p1.render(), "The paper's inter-vehicle distance figure (a): the followed CAV as seen by "
                                     "the platform (its nearest track each tick) against the truth."))
    evals = [e for _, es, _ in err_series for _, e in es]
    if evals:
        lim = max(0.2, max(abs(e) for e in evals))
        legend2 = [(f"{n}: max |error| {max(abs(e) for _, e in es):.2f} m" if es else n, c, "line", None, 1.6)
                   for n, es, c in err_series] + [("largest error of each stage", "#f9a825", "circle")]
        p2 = make_plot(1000, 300, (math.floor(t_lo), math.ceil(t_hi)), (-lim * 1.1, lim * 1.1),
                       "time since start [s]", "distance error [m]", legend2,
                       title="(b) Distance error (measured \u2212 truth)")
        p2.hline(0.0, "#666", "3 3")
        for i, (name, errs, colour) in enumerate(err_series):
            p2.line(series_pts(errs), colour, width=1.3)
        for i, (name, errs, colour) in enumerate(err_series):
            if errs:
                kmax, emax = max(errs, key=lambda e: abs(e[1]))
                p2.ring(kmax * data.tick_s, emax, 9, "#f9a825")
                X, Y = p2.px(kmax * data.tick_s) + 12, p2.py(emax) + (4 if i == 0 else (-10 if emax < 0 else 18))
                p2.text(X, Y, f"max {abs(emax):.2f} m", colour, 11, data=False, weight="bold")
        parts.append(figure(p2.render(), "(b): error of (a); the rings mark each stage's largest error."))
    parts.append(table(["stage", "max |error|", "at", "RMSE", "mean error", "ticks", "track IDs (ticks)",
                        "distance recomputed"], stats))
    parts.append(note(f"{fid.upper()} = truth vehicle {esc(vid)} (manifest vehicle_id). Truth distance: "
                      f"{ref.upper()}'s reference point (truth_agents.csv, rear axle on the ground) to {fid.upper()}'s "
                      "box centre (truth_vehicles.csv), the definition of <code>distance_sv</code>. Measured: "
                      "<code>distance_sv</code> of the track nearest to the true centre (4 m gate); where it is empty "
                      f"it is recomputed from the track position and {ref.upper()}'s true pose "
                      "('distance recomputed')."))
    return "".join(parts)


def section_car_following(data):
    """The exports, and the car-following pair that stays together longest (highD tracks: precedingId)."""
    highd_dir = os.path.join(data.out, "highd")
    ngsim_path = os.path.join(data.out, "ngsim", "trajectories.csv")
    tracks = read_csv(os.path.join(highd_dir, "01_tracks.csv"), ["frame", "id", "xVelocity", "dhw", "precedingId"])
    links = []
    for rel in ("ngsim/trajectories.csv", "highd/01_recordingMeta.csv", "highd/01_tracksMeta.csv",
                "highd/01_tracks.csv"):
        if os.path.isfile(os.path.join(data.out, rel)):
            links.append(f'<a href="{esc(rel)}">{esc(rel)}</a>')
    parts = [note("Exports of the refined table (<code>fusion_server export</code>): " +
                  (", ".join(links) if links else '<span class="miss">none written</span>') +
                  ". NGSIM in feet, highD in metres; lanes, neighbours and gaps from the map.")]
    if not tracks:
        parts.append(note("highd/01_tracks.csv missing: no car-following pair."))
        return "".join(parts)
    by_key = collections.defaultdict(list)
    speed = {}
    for r in tracks:
        f, vid, lead = int(r["frame"]), int(r["id"]), int(r["precedingId"])
        speed[(f, vid)] = float(r["xVelocity"])
        if lead:
            by_key[(vid, lead)].append((f, float(r["dhw"])))
    if not by_key:
        parts.append(note("no vehicle had a preceding vehicle in highd/01_tracks.csv."))
        return "".join(parts)
    (follower, leader), series = max(by_key.items(), key=lambda kv: len(kv[1]))
    series.sort()
    dt = data.tick_s
    t = [f * dt for f, _ in series]
    legend = [(f"gap (dhw), follower {follower} → leader {leader}", "#1f77b4", "line", None, 1.8)]
    p1 = make_plot(1000, 260, (math.floor(min(t)), math.ceil(max(t))),
                   pad(0.0, max(d for _, d in series), 0.08), "time since start [s]", "gap [m]", legend,
                   title=f"(a) Spacing of the longest car-following pair ({len(series)} frames)")
    p1.line(break_gaps([(f * dt, d) for f, d in series], 2.5 * dt), "#1f77b4", width=1.4)
    vs = [speed[(f, v)] for f, _ in series for v in (follower, leader) if (f, v) in speed]
    legend2 = [(f"follower {follower}", "#2ca02c", "line", None, 1.8), (f"leader {leader}", "#d62728", "line", None, 1.8)]
    p2 = make_plot(1000, 260, (math.floor(min(t)), math.ceil(max(t))), pad(min(vs), max(vs), 0.1),
                   "time since start [s]", "speed along the lane [m/s]", legend2, title="(b) Speeds of the pair")
    for vid, colour in ((follower, "#2ca02c"), (leader, "#d62728")):
        p2.line(break_gaps([(f * dt, speed[(f, vid)]) for f, _ in series if (f, vid) in speed], 2.5 * dt), colour,
                width=1.4)
    parts.append(figure(p1.render(), "The figure car-following studies start from: the net gap (front of the "
                                     "follower to the rear of the leader, highD's dhw) while the pair stays together."))
    parts.append(figure(p2.render(), "(b): speeds of follower and leader over the same frames."))
    if os.path.isfile(ngsim_path):
        with open(ngsim_path, encoding="utf-8") as f:
            head = [next(f, "") for _ in range(3)]
        parts.append(f'<pre class="small">{esc("".join(head))}</pre>')
    return "".join(parts)


def _links(data):
    """ID-switch links (old_id, new_id, info dict) from postprocess.json, else from merged_from."""
    links = []
    for l in get(data.postprocess, "linking", "links") or []:
        if isinstance(l, dict) and l.get("old_id") is not None and l.get("new_id") is not None:
            links.append((str(l["old_id"]), str(l["new_id"]), l))
    if links or not data.refined:
        return links
    pieces = collections.defaultdict(set)
    for r in data.refined:
        if r["merged_from"]:
            pieces[r["id"]].add(r["merged_from"])
    for tid, srcs in pieces.items():
        srcs = sorted(srcs, key=lambda s: min(r["t"] for r in data.refined if r["id"] == tid and r["merged_from"] == s))
        for a, b in zip(srcs, srcs[1:]):
            links.append((a, b, {}))
    return links


def section_repair(data):
    if not data.refined:
        return note(f"{data.state('tracks_refined.csv')}: no ID-switch repair example.")
    links = _links(data)
    if not links:
        return note("the post-processing merged no tracks (no link in postprocess.json, merged_from empty "
                    "everywhere): no ID-switch repair to show.")
    parts = []
    raw = collections.defaultdict(list)
    for r in data.tracks or []:
        raw[r["id"]].append(r)
    ref_by_id = collections.defaultdict(list)
    for r in data.refined:
        ref_by_id[r["id"]].append(r)

    def merged_track(old, new):
        for tid, rs in ref_by_id.items():
            srcs = {r["merged_from"] for r in rs}
            if old in srcs and new in srcs:
                return tid, rs
        return None, []

    # Link table.
    rows = []
    for old, new, info in links:
        tid, rs = merged_track(old, new)
        reentry = info.get("kind") == "reentry"
        rows.append([esc(old), esc(new), esc(tid) if tid else "&mdash;", "re-entry" if reentry else "fuzzy",
                     fmt(as_float(info.get("gap_s")), 2, " s"), fmt(info.get("filled_rows")),
                     fmt(as_float(info.get("theta")), 3), fmt(as_float(info.get("theta_downtrack")), 2),
                     fmt(as_float(info.get("theta_speed")), 2), fmt(as_float(info.get("theta_box")), 2),
                     fmt(as_float(info.get("implied_speed_mps")), 1, " m/s"), fmt(as_float(info.get("cost")), 2),
                     fmt(as_float(info.get("margin")), 1) if reentry and info.get("margin") is not None
                     else ("&infin;" if reentry else "&mdash;")])
    parts.append(table(["old ID", "new ID", "ID after", "stage", "gap", "filled rows", "&Theta;", "&Theta; downtrack",
                        "&Theta; speed", "&Theta; box", "implied speed", "re-entry cost", "margin"], rows))
    parts.append(note("fuzzy: the paper's score, gaps up to tau; re-entry: a vehicle back after a longer gap, linked "
                      "when its kinematic bridge is likely (cost) and no other candidate comes close (margin); "
                      "gaps longer than reconstruction.max_gap_s keep the ID but are not filled."))

    # The example: the longest filled gap with both raw pieces present.
    def gap_len(link):
        return as_float(link[2].get("gap_s")) or 0.0
    candidates = sorted((l for l in links if (l[2].get("filled_rows") or 0) > 0 or not l[2]), key=gap_len,
                        reverse=True)
    chosen = None
    for old, new, info in candidates:
        tid, rs = merged_track(old, new)
        if tid and rs:
            chosen = (old, new, info, tid, sorted(rs, key=lambda r: r["t"]))
            break
    if chosen is None:
        parts.append(note("no merged trajectory in tracks_refined.csv carries both linked IDs in merged_from."))
        return "".join(parts)
    old, new, info, tid, merged = chosen
    old_ref = [r for r in merged if r["merged_from"] == old]
    new_ref = [r for r in merged if r["merged_from"] == new]
    if not old_ref or not new_ref:
        parts.append(note("the merged trajectory lacks one of its pieces."))
        return "".join(parts)
    end, start = old_ref[-1], new_ref[0]
    fill = [r for r in merged if r["reconstructed"] and end["t"] < r["t"] < start["t"]]
    T = start["t"] - end["t"]
    if T <= 0:
        parts.append(note(f"pieces {esc(old)} and {esc(new)} overlap in time: no gap to show."))
        return "".join(parts)

    # As post-processing does it: each piece's end speed is its map-frame
    # displacement over its last / first ten samples (at least 0.3 s), and both
    # predictions follow the arc that turns the old heading into the new.
    def end_speed(rows, at_start):
        m = min(10, len(rows))
        r, far = (rows[0], rows[m - 1]) if at_start else (rows[-1], rows[-m])
        span = abs(far["t"] - r["t"])
        if m < 2 or span < 0.3:
            return r["speed"] or 0.0
        return math.hypot(r["x"] - far["x"], r["y"] - far["y"]) / span

    h_end, h_start = math.radians(end["heading"] or 0.0), math.radians(start["heading"] or 0.0)
    turn = math.remainder(h_start - h_end, 2 * math.pi) / T
    v_end, v_start = end_speed(old_ref, False), end_speed(new_ref, True)
    # reconstruction.speed gap_mean (the default): both at the mean speed the gap
    # implies, the downtrack change (else the arc between the ends) over the gap.
    gap_speed = get(data.postprocess or {}, "reconstruction", "speed") or "gap_mean"
    if gap_speed == "gap_mean":
        if end.get("s") is not None and start.get("s") is not None:
            v_end = v_start = abs(start["s"] - end["s"]) / T
        else:
            half = abs(math.remainder(h_start - h_end, 2 * math.pi)) / 2
            chord = math.hypot(start["x"] - end["x"], start["y"] - end["y"])
            v_end = v_start = (chord if half < 1e-6 else chord * half / math.sin(half)) / T

    def predict(p, h, v, dt):
        if abs(turn * dt) < 1e-6:
            return p["x"] + v * math.cos(h) * dt, p["y"] + v * math.sin(h) * dt
        h1 = h + turn * dt
        return p["x"] + v * (math.sin(h1) - math.sin(h)) / turn, p["y"] + v * (math.cos(h) - math.cos(h1)) / turn

    times = [r["t"] for r in fill] or [end["t"] + T * k / 10 for k in range(1, 10)]
    fwd = [predict(end, h_end, v_end, t - end["t"]) for t in times]
    bwd = [predict(start, h_start, v_start, t - start["t"]) for t in times]
    fused = [((1 - (t - end["t"]) / T) * f[0] + (t - end["t"]) / T * b[0],
              (1 - (t - end["t"]) / T) * f[1] + (t - end["t"]) / T * b[1]) for t, f, b in zip(times, fwd, bwd)]
    consistency = max((math.hypot(f[0] - r["x"], f[1] - r["y"]) for f, r in zip(fused, fill)), default=None)

    # Road-aligned frame at the old piece's end: u along its heading, v to the left.
    h0 = math.radians(end["heading"] or 0.0)
    c0, s0 = math.cos(h0), math.sin(h0)

    def uv(x, y):
        dx, dy = x - end["x"], y - end["y"]
        return dx * c0 + dy * s0, -dx * s0 + dy * c0

    # The true vehicle: the truth id nearest to the pieces (majority over their ticks).
    truth_tb = data.truth_by_tick() if data.truth else {}
    votes = collections.Counter()
    for r in old_ref + new_ref:
        best, bd = None, GATE_M
        for g in truth_tb.get(data.tick(r["t"]), []):
            d = math.hypot(g["x"] - r["x"], g["y"] - r["y"])
            if d < bd:
                best, bd = g["id"], d
        if best:
            votes[best] += 1
    true_id = votes.most_common(1)[0][0] if votes else None
    window = 3.0  # seconds of each piece shown beside the gap
    t_lo, t_hi = end["t"] - window, start["t"] + window
    truth_rows = [g for g in (data.truth or []) if g["id"] == true_id and t_lo <= g["t"] <= t_hi] if true_id else []
    truth_at = {data.tick(g["t"]): g for g in truth_rows}
    fill_err = [math.hypot(r["x"] - truth_at[data.tick(r["t"])]["x"], r["y"] - truth_at[data.tick(r["t"])]["y"])
                for r in fill if data.tick(r["t"]) in truth_at]

    raw_old = [r for r in raw.get(old, []) if r["t"] >= t_lo]
    raw_new = [r for r in raw.get(new, []) if r["t"] <= t_hi]
    ref_win = [r for r in merged if t_lo <= r["t"] <= t_hi]
    layers = [("truth", [uv(g["x"], g["y"]) for g in truth_rows], "#9e9e9e", None, 5.0),
              (f"old piece: ID {old} (before)", [uv(r["x"], r["y"]) for r in raw_old], "#1f77b4", None, 1.8),
              (f"new piece: ID {new} (before)", [uv(r["x"], r["y"]) for r in raw_new], "#d62728", None, 1.8),
              ("forward prediction", [uv(*p) for p in fwd], "#000000", "4 3", 1.8),
              ("backward prediction", [uv(*p) for p in bwd], "#00bcd4", "4 3", 1.8),
              (f"fused = reconstructed rows (ID {tid} after)", [uv(r["x"], r["y"]) for r in fill], "#2ca02c",
               "1 3", 3.0),
              (f"ID {tid} after post-processing", [uv(r["x"], r["y"]) for r in ref_win if not r["reconstructed"]],
               "#2ca02c", None, 1.0)]
    allp = [p for _, ps, *_ in layers for p in ps]
    us, vs = [p[0] for p in allp], [p[1] for p in allp]
    vlim = max(1.0, max(abs(v) for v in vs) * 1.15)
    legend = [(n, c, "line", d, w, 0.6 if n == "truth" else 1.0) for n, _, c, d, w in layers]
    p1 = make_plot(1000, 320, pad(min(us), max(us), 0.02), (-vlim, vlim),
                   f"along the heading of ID {old}'s last sample [m]", "lateral [m] (left +)", legend,
                   title="(a) Reconstruction in the road-aligned map frame (lateral axis exaggerated)")
    for n, ps, c, d, w in layers:
        if n == "truth":
            p1.line(ps, c, width=w, opacity=0.45)
        elif d == "1 3":
            p1.points(ps, c, r=2.2)
        else:
            p1.line(ps, c, width=w, dash=d)
    parts.append(figure(p1.render(), f"ID switch: track {esc(old)} ends at {end['t'] - data.t0:.1f} s and track "
                                     f"{esc(new)} starts {T:.1f} s later. Forward (from {esc(old)}'s last sample) and "
                                     f"backward (from {esc(new)}'s first sample) constant speed predictions, along "
                                     "the arc that turns one end's heading into the other's, at the mean speed "
                                     "the gap implies (reconstruction.speed gap_mean; the paper: each piece's end "
                                     "speed), "
                                     "are fused with &omega;<sub>forward</sub> = 1 &minus; &Delta;t/T, "
                                     "&omega;<sub>backward</sub> = &Delta;t/T (the paper's eq. p_fused)."))
    legend2 = [("truth", "#9e9e9e", "line", None, 5.0, 0.6),
               (f"before: ID {old}", "#1f77b4", "circle"), (f"before: ID {new}", "#d62728", "circle"),
               (f"after: ID {tid}", "#2ca02c", "line", None, 1.6),
               ("after: reconstructed rows", "#2ca02c", "circle")]
    tt = [r["t"] - data.t0 for r in raw_old + raw_new + ref_win]
    uu = [uv(r["x"], r["y"])[0] for r in raw_old + raw_new + ref_win]
    p2 = make_plot(1000, 300, pad(min(tt), max(tt), 0.02), pad(min(uu), max(uu), 0.04), "time since start [s]",
                   f"along-track position [m]", legend2, title="(b) Position over time, before and after")
    p2.line([(g["t"] - data.t0, uv(g["x"], g["y"])[0]) for g in truth_rows], "#9e9e9e", width=5.0, opacity=0.45)
    p2.points([(r["t"] - data.t0, uv(r["x"], r["y"])[0]) for r in raw_old], "#1f77b4", r=1.8)
    p2.points([(r["t"] - data.t0, uv(r["x"], r["y"])[0]) for r in raw_new], "#d62728", r=1.8)
    p2.line(break_gaps([(r["t"] - data.t0, uv(r["x"], r["y"])[0]) for r in ref_win], 0.35), "#2ca02c", width=1.4)
    p2.points([(r["t"] - data.t0, uv(r["x"], r["y"])[0]) for r in fill], "#2ca02c", r=2.6)
    parts.append(figure(p2.render(), "Before: two IDs with a gap; after: one trajectory with the gap filled."))
    if truth_at:
        def errs(rows):
            return [(r["t"] - data.t0, math.hypot(r["x"] - truth_at[data.tick(r["t"])]["x"],
                                                  r["y"] - truth_at[data.tick(r["t"])]["y"]))
                    for r in rows if data.tick(r["t"]) in truth_at]
        e_old, e_new = errs(raw_old), errs(raw_new)
        e_after = errs([r for r in ref_win if not r["reconstructed"]])
        e_fill = errs(fill)
        e_all = [e for _, e in e_old + e_new + e_after + e_fill]
        if e_all:
            legend3 = [(f"before: ID {old}", "#1f77b4", "line", None, 1.4), (f"before: ID {new}", "#d62728", "line",
                                                                           None, 1.4),
                       (f"after: ID {tid}", "#2ca02c", "line", None, 1.6),
                       ("after: reconstructed rows", "#2ca02c", "circle")]
            p3 = make_plot(1000, 260, p2.xlim_data, (0, max(0.2, max(e_all) * 1.1)), "time since start [s]",
                           "position error [m]", legend3,
                           title=f"(c) Distance to the true vehicle ({true_id}), before and after")
            p3.line(break_gaps(e_old, 0.35), "#1f77b4", width=1.3)
            p3.line(break_gaps(e_new, 0.35), "#d62728", width=1.3)
            p3.line(break_gaps(e_after, 0.35), "#2ca02c", width=1.6)
            p3.points(e_fill, "#2ca02c", r=2.6)
            parts.append(figure(p3.render(), "Centre distance between each row and the truth vehicle at the same "
                                             "tick: the noise the Kalman smoother removed and the error of the "
                                             "filled gap."))
    facts = [("link", f"ID {esc(old)} + ID {esc(new)} &rarr; ID {esc(tid)}, gap {T:.2f} s, {len(fill)} rows filled"),
             ("fuzzy score &Theta;", fmt(as_float(info.get("theta")), 3)),
             ("true vehicle", esc(true_id) if true_id else "not identified"),
             ("reconstructed rows vs truth", (f"max {max(fill_err):.3f} m, RMSE "
                                              f"{math.sqrt(sum(e * e for e in fill_err) / len(fill_err)):.3f} m"
                                              if fill_err else "&mdash;")),
             ("forward / backward end mismatch",
              f"{math.hypot(fwd[-1][0] - start['x'], fwd[-1][1] - start['y']):.3f} m / "
              f"{math.hypot(bwd[0][0] - end['x'], bwd[0][1] - end['y']):.3f} m" if fwd else "&mdash;"),
             ("recomputed fusion vs reconstructed rows",
              f"max {consistency:.3f} m (this report's forward/backward fusion from the refined pieces' end samples)"
              if consistency is not None else "&mdash;")]
    parts.append(table(["", ""], facts, cls="kv"))
    return "".join(parts)


def section_coverage(data):
    if not data.truth:
        return note("truth_vehicles.csv missing: no coverage analysis.")
    if not any(g["vis"] for g in data.truth):
        return note("truth_vehicles.csv has no visible_by values: no coverage analysis.")
    agents = [a for a in data.agent_ids if any(a in g["vis"] for g in data.truth)] or \
        sorted({a for g in data.truth for a in g["vis"]})
    cats = [f"{a.upper()} only" for a in agents] + ["several agents"]
    samples = collections.Counter()
    vehicles = collections.defaultdict(set)
    per_agent = collections.Counter()
    union = 0
    matched = {"fused": collections.Counter(), "refined": collections.Counter()}
    tracks_bt = {"fused": by_tick(data, data.tracks), "refined": by_tick(data, data.refined)}
    available = {"fused": data.tracks is not None, "refined": data.refined is not None}
    for k, gs in data.truth_by_tick().items():
        seen = [(g, seen_by(g["vis"])) for g in gs]
        seen = [(g, s) for g, s in seen if s]
        if not seen:
            continue
        results = {}
        for stage in matched:
            if available[stage]:
                results[stage] = match_tick([g for g, _ in seen], tracks_bt[stage].get(k, []))
        for i, (g, s) in enumerate(seen):
            cat = f"{s[0].upper()} only" if len(s) == 1 else "several agents"
            if cat not in cats:
                cats.insert(-1, cat)
            samples[cat] += 1
            vehicles[cat].add(g["id"])
            union += 1
            for a in s:
                per_agent[a] += 1
            for stage, res in results.items():
                if i in res:
                    matched[stage][cat] += 1
                    matched[stage]["all"] += 1
    parts = []
    rows = []
    for cat in cats:
        n = samples[cat]
        rows.append([esc(cat), f"{n:,}", fmt(n / union if union else None, 3), f"{len(vehicles[cat])}",
                     fmt(matched["fused"][cat] / n if n and available["fused"] else None, 3),
                     fmt(matched["refined"][cat] / n if n and available["refined"] else None, 3)])
    rows.append(["<b>seen by any agent</b>", f"<b>{union:,}</b>", "1.000",
                 f"{len(set().union(*vehicles.values()))}",
                 fmt(matched["fused"]["all"] / union if union and available["fused"] else None, 3),
                 fmt(matched["refined"]["all"] / union if union and available["refined"] else None, 3)])
    parts.append(table(["truth vehicle seen by", "vehicle-ticks", "share", "vehicles",
                        "fused recall", "post-processed recall"], rows))
    parts.append(note(f"Seen = at least {MIN_POINTS} LiDAR returns on the vehicle (truth_vehicles.csv "
                      "<code>visible_by</code>) in a 0.1 s truth tick. Recall here = share of those vehicle-ticks with "
                      f"a track row within {GATE_M:.0f} m at the same tick (one-to-one, nearest first); it counts "
                      "every range, unlike the per-agent detection recall below, which is limited to its range bins. "
                      "Vehicles = distinct vehicles in that row at least once (a vehicle can appear in several rows)."))

    # Single agent vs fused: each agent's own recordings through the whole chain alone (fusion_server
    # batch --agent), scored by fusion_server eval against the same ground truth as the fused run.
    srows = []
    bars = []
    for a in agents:
        m = data.single_eval.get(a) or {}
        rec = as_float(m.get("recall"))
        srows.append([esc(a.upper() + " alone"), f"{per_agent[a]:,}", fmt(per_agent[a] / union if union else None, 3),
                      fmt(rec, 3), fmt(as_float(m.get("precision")), 3), fmt(as_float(m.get("MOTA")), 3)])
        bars.append((f"{a.upper()} alone", rec, agent_colour(a)))
    fe = data.fused_eval or {}
    srows.append(["<b>fused (all agents)</b>", f"{union:,}", "1.000", fmt(as_float(fe.get("recall")), 3),
                  fmt(as_float(fe.get("precision")), 3), fmt(as_float(fe.get("MOTA")), 3)])
    bars.append(("fused", as_float(fe.get("recall")), "#2ca02c"))
    bars.append(("post-processed", as_float(get(data.refined_eval, "recall")), "#1b5e20"))
    parts.append(table(["source", "vehicle-ticks it sees", "share of all seen", "recall", "precision", "MOTA"], srows))
    parts.append(note("Recall, precision and MOTA from <code>fusion_server eval</code> over every vehicle-tick seen by "
                      "any agent (eval/fused.json, eval/single_&lt;agent&gt;.json). A single agent's row is that agent's "
                      "raw sensor recordings run alone through detection, tracking and the world model by "
                      "<code>fusion_server batch --agent</code>: what it delivers without cooperation."))
    vals = [(n, v, c) for n, v, c in bars if v is not None]
    if vals:
        p = make_plot(1000, 60 + 34 * len(vals), (0, 1.0), (0, len(vals)), "recall over all vehicle-ticks seen by "
                      "any agent", "", [], title="Cooperative perception: single agent vs fused", left=160)
        p.yticks = False
        for i, (n, v, c) in enumerate(vals):
            y = len(vals) - i - 0.5
            p.polygon([(0, y - 0.32), (v, y - 0.32), (v, y + 0.32), (0, y + 0.32)], c, opacity=0.85)
            if v > 0.85:
                p.text(v, y - 0.12, f"{v:.3f}  ", "#fff", 11, anchor="end", weight="bold", halo=False)
            else:
                p.text(v, y - 0.12, f"  {v:.3f}", "#111", 11)
            p.text(p.ml - 8, p.py(y) + 4, n, "#111", 11, anchor="end", data=False)
        parts.append(figure(p.render(), "Recall over the union of what the agents see (same denominator for "
                                        "every bar)."))
    return "".join(parts)


def section_offline(data):
    c = data.offline_compare
    if not c:
        return note("eval/offline_vs_live.json missing: the recording was not processed offline.")
    o = data.offline_eval or {}
    f = data.fused_eval or {}
    rows = [["rows", f"{c['rows_a']:,}", f"{c['rows_b']:,}"], ["tracks", f"{c['tracks_a']:,}", f"{c['tracks_b']:,}"],
            ["output instants", f"{c['instants_a']:,}", f"{c['instants_b']:,}"],
            ["rows paired with the other table", fmt(c["fraction_a_paired"], 3), fmt(c["fraction_b_paired"], 3)],
            ["MOTA", fmt(as_float(f.get("MOTA")), 3), fmt(as_float(o.get("MOTA")), 3)],
            ["ID switches", str(f.get("id_switches", "-")), str(o.get("id_switches", "-"))],
            ["position RMSE [m]", fmt(as_float(get(f, "errors", "position_rmse_m")), 3),
             fmt(as_float(get(o, "errors", "position_rmse_m")), 3)]]
    parts = [table(["", "live (DDS)", "offline (batch of the recording)"], rows)]
    parts.append(note(f"Rows of the two tables paired per output instant within {c['max_distance_m']:.1f} m "
                      f"(<code>fusion_server compare</code>): median position difference "
                      f"{c['position_diff_p50_m']:.3f} m, 95th percentile {c['position_diff_p95_m']:.3f} m, speed "
                      f"difference p95 {c['speed_diff_p95_mps']:.2f} m/s; {c['id_changes']} changes of the id pairing. "
                      "The offline run reads the same DetectionArray and EgoState samples from the recording and ticks "
                      "on the same data clock; the live table differs where frames reached the server after their tick "
                      "or in another order."))
    return "".join(parts)


def section_inputs(data):
    rows = [[f"<code>{esc(n)}</code>", ("read" + (f" ({data.counts[n]:,} rows)" if n in data.counts else ""))
             if ok else '<span class="miss">missing</span>'] for n, ok in sorted(data.files.items())]
    out = table(["input", "status"], rows)
    skipped = [f"{esc(n)}: {c:,} rows skipped" for n, c in sorted(PROBLEMS.skipped.items())]
    if skipped or PROBLEMS.notes:
        out += "<ul>" + "".join(f"<li>{s}</li>" for s in skipped + [esc(n) for n in PROBLEMS.notes]) + "</ul>"
    else:
        out += note("No malformed rows.")
    out += note("Map frame: lat/lon of map.osm converted exactly to the local ENU tangent plane at the manifest's "
                "map_frame.origin (WGS84 &rarr; ECEF &rarr; ENU); track and truth positions are used as written.")
    return out


CSS = """
body{font-family:Helvetica,Arial,sans-serif;max-width:1040px;margin:0 auto;padding:16px;color:#1a1a1a;
line-height:1.4;background:#fafafa}
h1{font-size:24px;margin:8px 0 2px}h2{font-size:19px;border-bottom:2px solid #ccc;padding-bottom:3px;margin-top:34px}
h3{font-size:15px;margin:18px 0 6px}
table{border-collapse:collapse;margin:6px 0 10px;font-size:13px;background:#fff}
th,td{border:1px solid #d0d0d0;padding:3px 7px;text-align:right;vertical-align:top}
th{background:#eef1f5;text-align:center}td:first-child{text-align:left}
table.counters td:nth-child(odd){text-align:left}table.kv td:first-child{font-weight:bold;background:#f3f5f8}table.kv td{text-align:left}table.kv thead{display:none}
pre.small{font-size:11px;overflow-x:auto;background:#f6f6f6;padding:6px;border:1px solid #ddd}figure{margin:10px 0 18px;background:#fff;border:1px solid #ddd;padding:4px}figure svg{display:block;max-width:100%;
height:auto}figcaption{font-size:12.5px;color:#444;padding:4px 6px}
.note{font-size:12.5px;color:#555;margin:4px 0 10px}.miss{color:#b71c1c}.toc{font-size:14px}
.sub{color:#555;font-size:13px}.warn{background:#fff3cd;border:1px solid #e0b400;padding:6px 10px;font-size:13px}code{font-size:12px;background:#eef;padding:0 3px}
"""

SECTIONS = [("summary", "Summary", section_summary), ("map", "Map view", section_map),
            ("timespace", "Time-space diagram per lane", section_time_space),
            ("distance", "Inter-vehicle distance of the followed CAV", section_distance),
            ("carfollowing", "Car following (NGSIM and highD exports)", section_car_following),
            ("repair", "ID-switch repair", section_repair), ("coverage", "Coverage by agent", section_coverage),
            ("offline", "Offline batch of the recording vs live", section_offline),
            ("inputs", "Inputs", section_inputs)]


def build_report(out_dir):
    data = Data(out_dir)
    body = []
    for anchor, title, fn in SECTIONS:
        try:
            content = fn(data)
        except Exception as e:  # a bad input must never cost the whole report
            traceback.print_exc(file=sys.stderr)
            content = note(f'<span class="miss">This section could not be built: {esc(type(e).__name__)}: '
                           f'{esc(e)}</span>')
        body.append(f'<section id="{anchor}"><h2>{esc(title)}</h2>{content}</section>')
    scen = get(data.manifest, "scenario") or "unknown scenario"
    dur = as_float(get(data.manifest, "duration_s"))
    sub = (f"{esc(scen)}, {dur:.0f} s, agents: {esc(', '.join(data.agent_ids) or 'unknown')} &middot; "
           f"{esc(os.path.abspath(out_dir))} &middot; generated "
           f"{datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}") if dur else \
        f"{esc(scen)} &middot; {esc(os.path.abspath(out_dir))}"
    toc = " &middot; ".join(f'<a href="#{a}">{esc(t)}</a>' for a, t, _ in SECTIONS)
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>CoopTraj demo report: {esc(scen)}</title><style>{CSS}</style></head><body>"
            f"<h1>CoopTraj demo report</h1><p class=\"sub\">{sub}</p><p class=\"toc\">{toc}</p>"
            + "".join(f'<p class="warn">{esc(w)}</p>' for w in data.warnings)
            + "\n".join(body) + "</body></html>\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="the demo's output folder (run-demo.sh --out, default out/demo)")
    ap.add_argument("--report", help="HTML file to write (default OUT/report.html)")
    args = ap.parse_args(argv)
    if not os.path.isdir(args.out):
        print(f"make_report: {args.out} is not a folder", file=sys.stderr)
        return 2
    html_text = build_report(args.out)
    path = args.report or os.path.join(args.out, "report.html")
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(html_text)
    except OSError as e:
        print(f"make_report: cannot write {path}: {e}", file=sys.stderr)
        return 2
    print(f"make_report: wrote {path} ({len(html_text) / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
