"""Loading the demo output folder for the report: CSV, JSON and YAML files, malformed rows counted.

Nothing here computes a result: every number the report shows that needs computing comes from the C++
tools (eval/*.json, eval/report_data.json); this module only reads files, converts cells to numbers and
records what was read, what was missing and how many rows were skipped.
"""

import csv
import glob
import json
import math
import os


def fnum(text):
    """Float of a cell or JSON value; None for empty, non-numeric, boolean or non-finite."""
    if text is None or isinstance(text, bool):
        return None
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def get(d, *keys):
    """Nested dict lookup; None when any level is missing or not a dict."""
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def section_of(data, key):
    """(object, note) of a report_data.json section: note is None when the section has data."""
    rd = data.report_data
    if rd is None:
        return None, data.report_data_note
    sec = rd.get(key)
    if not isinstance(sec, dict):
        return None, f"eval/report_data.json has no '{key}' section"
    if "note" in sec and len(sec) == 1:
        return None, str(sec["note"])
    return sec, None


class Inputs:
    """Every file the report reads, each attribute None when its file is absent or unreadable.

    files:   {relative name: True (read) / False (missing or unreadable)}, in reading order
    counts:  {relative name: data rows read}
    skipped: {relative name: malformed rows skipped}
    notes:   one line per file that could not be used and why
    """

    def __init__(self, out):
        self.out = out
        self.files, self.counts, self.skipped, self.notes = {}, {}, {}, []
        self.manifest = self._load("sim/manifest.yaml", self._manifest)
        self.truth = self._load("sim/truth_vehicles.csv", self._truth_vehicles)
        self.truth_agents = self._load("sim/truth_agents.csv", self._truth_agents)
        self.clutter = self._load("sim/clutter.csv", self._clutter)
        self.tracks = self._load("tracks.csv", self._tracks)
        self.refined = self._load("tracks_refined.csv", self._tracks)
        self.detections = self._load("detections.csv", self._detections)
        self.summary = self._load("summary.json", self._json)
        self.report_data = self._load("eval/report_data.json", self._report_data)
        self.report_data_note = ("eval/report_data.json missing (run fusion_server report-data)"
                                 if not self.files["eval/report_data.json"] else None)
        if self.report_data_note is None and self.report_data is None:
            self.report_data_note = "eval/report_data.json not readable (see Inputs)"
        for name in ("fused", "refined", "postprocess", "offline", "offline_vs_live"):
            setattr(self, f"{name}_eval", self._load(f"eval/{name}.json", self._json))
        agents = [str(a["id"]) for a in self.agents]
        for p in sorted(glob.glob(os.path.join(out, "eval", "detection_*.json"))):
            n = os.path.basename(p)[len("detection_"):-len(".json")]
            if n not in agents:
                agents.append(n)
        self.agent_ids = agents
        self.detection_eval, self.single_eval = {}, {}
        for n in agents:
            for kind, store in (("detection", self.detection_eval), ("single", self.single_eval)):
                d = self._load(f"eval/{kind}_{n}.json", self._json)
                if d is not None:
                    store[n] = d

        # Time base: the drive's start (report_data.json, else the manifest, else the earliest row).
        self.t0 = fnum(get(self.report_data, "t0_s"))
        if self.t0 is None:
            self.t0 = fnum(get(self.manifest, "start_time_s"))
        if self.t0 is None:
            starts = [min(r["t"] for r in x) for x in (self.truth, self.tracks) if x]
            self.t0 = min(starts) if starts else 0.0
        self.tick_s = (fnum(get(self.report_data, "tick_s")) or fnum(get(self.manifest, "truth", "tick_s")) or 0.1)
        warnings = get(self.report_data, "warnings")
        self.warnings = [str(w) for w in warnings] if isinstance(warnings, list) else []

    # Bookkeeping ------------------------------------------------------------------------------------

    @property
    def agents(self):
        """The manifest's agent entries (dicts with an id)."""
        return [a for a in (get(self.manifest, "agents") or []) if isinstance(a, dict) and a.get("id")]

    def path(self, name):
        return os.path.join(self.out, *name.split("/"))

    def _load(self, name, reader):
        """reader(path, name) for a present file; None (and a note) when absent or unreadable."""
        path = self.path(name)
        if not os.path.isfile(path):
            self.files[name] = False
            return None
        try:
            value = reader(path, name)
        except (OSError, ValueError, UnicodeError, csv.Error) as e:
            self.notes.append(f"{name}: not readable ({type(e).__name__}: {e})")
            value = None
        self.files[name] = value is not None
        if isinstance(value, list) and name.endswith(".csv"):
            self.counts[name] = len(value)
        return value

    def skip(self, name, n=1):
        self.skipped[name] = self.skipped.get(name, 0) + n

    def state(self, *names):
        """'x.csv missing' / 'x.csv has no rows' / 'x.csv read' for each named input, joined."""
        out = []
        for n in names:
            if not self.files.get(n):
                out.append(f"{n} missing")
            elif self.counts.get(n) == 0:
                out.append(f"{n} has no rows")
            else:
                out.append(f"{n} read")
        return ", ".join(out)

    # Readers ----------------------------------------------------------------------------------------

    def _json(self, path, name):
        with open(path, encoding="utf-8") as f:
            try:
                return json.load(f)
            except ValueError as e:
                raise ValueError(f"not readable JSON ({e})") from None

    def _report_data(self, path, name):
        d = self._json(path, name)
        if not isinstance(d, dict):
            raise ValueError("not a JSON object")
        if d.get("schema") != 1:
            self.notes.append(f"{name}: schema {d.get('schema')!r}, this report reads schema 1")
        return d

    def _manifest(self, path, name):
        try:
            import yaml  # Debian: python3-yaml
        except ImportError:
            raise ValueError("PyYAML missing (Debian: python3-yaml)") from None
        with open(path, encoding="utf-8") as f:
            try:
                m = yaml.safe_load(f)
            except yaml.YAMLError as e:
                raise ValueError(f"not valid YAML ({str(e).splitlines()[0]})") from None
        if not isinstance(m, dict):
            raise ValueError("not a mapping")
        return m

    def read_csv(self, path, name, required, convert, allow_empty=True):
        """[convert(index, row dict)] of a CSV; rows where convert returns None are counted as skipped.
        index = 0-based data-row index (row 0 = first record after the header), kept for skipped rows
        too, so that it matches the indices report_data.json lists. allow_empty: a file without even a
        header reads as no rows (the server creates its tables before the first row)."""
        with open(path, newline="", encoding="utf-8", errors="replace") as f:
            reader = csv.DictReader(f)
            header = reader.fieldnames or []
            if not header and allow_empty:
                return []
            missing = [c for c in required if c not in header]
            if missing:
                raise ValueError(f"columns {', '.join(missing)} missing")
            out = []
            for i, row in enumerate(reader):
                item = None
                if None not in row and all(row.get(c) is not None for c in required):
                    item = convert(i, row)
                if item is None:
                    self.skip(name)
                else:
                    out.append(item)
        return out

    def _truth_vehicles(self, path, name):
        def conv(i, r):
            t = fnum(r["time"])
            if t is None or not r["id"].strip():
                return None
            lane, total = fnum(r.get("lane_id")), fnum(r.get("total_lanes"))
            return {"id": r["id"].strip(), "t": t, "s": fnum(r.get("s")),
                    "lane": int(lane) if lane is not None else None,
                    "total": int(total) if total is not None else None, "agent": (r.get("agent") or "").strip()}
        return self.read_csv(path, name, ["id", "time"], conv)

    def _truth_agents(self, path, name):
        def conv(i, r):
            t, x, y = fnum(r["time"]), fnum(r["x_m"]), fnum(r["y_m"])
            if t is None or x is None or y is None or not r["agent"].strip():
                return None
            return (r["agent"].strip(), t, x, y)
        rows = self.read_csv(path, name, ["agent", "time", "x_m", "y_m"], conv)
        self.counts[name] = len(rows)
        out = {}
        for agent, t, x, y in rows:
            out.setdefault(agent, []).append((t, x, y))
        for v in out.values():
            v.sort()
        return out

    def _clutter(self, path, name):
        def conv(i, r):
            x, y = fnum(r["x_m"]), fnum(r["y_m"])
            if x is None or y is None:
                return None
            return {"kind": (r.get("kind") or "object").strip(), "x": x, "y": y,
                    "heading": fnum(r.get("heading_deg")) or 0.0, "length": fnum(r.get("length")) or 1.0,
                    "width": fnum(r.get("width")) or 1.0}
        return self.read_csv(path, name, ["x_m", "y_m"], conv)

    def _tracks(self, path, name):
        def conv(i, r):
            t, x, y = fnum(r["Time"]), fnum(r["pos_x_sv_m"]), fnum(r["pos_y_sv_m"])
            if t is None or x is None or y is None or not r["ID"].strip():
                return None
            lane, total = fnum(r.get("lane_id_sv")), fnum(r.get("total_lanes"))
            return {"row": i, "id": r["ID"].strip(), "t": t, "x": x, "y": y, "s": fnum(r.get("pos_x_sv_f")),
                    "lane": int(lane) if lane is not None else None,
                    "total": int(total) if total is not None else None,
                    "reconstructed": (r.get("reconstructed") or "").strip() == "1"}
        return self.read_csv(path, name, ["ID", "Time", "pos_x_sv_m", "pos_y_sv_m"], conv)

    def _detections(self, path, name):
        def conv(i, r):
            x, y = fnum(r["x_m"]), fnum(r["y_m"])
            if x is None or y is None:
                return None
            return {"row": i, "agent": r["agent_id"].strip(), "x": x, "y": y}
        return self.read_csv(path, name, ["time_s", "agent_id", "x_m", "y_m"], conv)

    def highd_tracks(self):
        """highd/01_tracks.csv rows as (frame, id, xVelocity, dhw, precedingId); None when absent."""
        name = "highd/01_tracks.csv"

        def conv(i, r):
            vals = [fnum(r[c]) for c in ("frame", "id", "xVelocity", "dhw", "precedingId")]
            if any(v is None for v in vals):
                return None
            return (int(vals[0]), int(vals[1]), vals[2], vals[3], int(vals[4]))
        return self._load(name, lambda p, n: self.read_csv(
            p, n, ["frame", "id", "xVelocity", "dhw", "precedingId"], conv))

    def highd_frame_rate(self):
        """frameRate of highd/01_recordingMeta.csv [Hz]; None when absent."""
        def read(p, n):
            with open(p, newline="", encoding="utf-8") as f:
                rows = list(csv.DictReader(f))
            return rows
        rows = self._load("highd/01_recordingMeta.csv", read)
        return fnum(rows[0].get("frameRate")) if rows else None
