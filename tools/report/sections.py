"""The report's HTML sections: each a function of the loaded Inputs that returns HTML text.

Every number that needs computing comes from the C++ tools (eval/*.json, eval/report_data.json, the
tables); the sections group rows for drawing, select and format. A missing input costs its own section
(or the part of it that needs the input) a one-line note.
"""

import collections
import datetime
import html
import math
import os

import plots
from inputs import fnum, get, section_of


def esc(text):
    """HTML-escapes any value."""
    return html.escape(str(text), quote=True)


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


def fnumf(v, digits=3, unit=""):
    """fmt of a JSON value that should be a number (ints stay ints)."""
    if isinstance(v, int) and not isinstance(v, bool):
        return fmt(v, digits, unit)
    return fmt(fnum(v), digits, unit)


def note(text):
    return f'<p class="note">{text}</p>'


def miss(text):
    return note(f'<span class="miss">{esc(text)}</span>')


def table(header, rows, cls="data"):
    h = "".join(f"<th>{c}</th>" for c in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="{cls}"><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>'


def figure(svg, caption):
    return f"<figure>{svg}<figcaption>{caption}</figcaption></figure>"


def rel_t(data, t):
    return t - data.t0


# ----------------------------------------------------------------------------------------------------
# Summary
# ----------------------------------------------------------------------------------------------------

def section_summary(data):
    parts = []
    m = data.manifest
    if m is None:
        parts.append(note("sim/manifest.yaml missing or unreadable: scenario, duration and agents unknown."))
    else:
        start = fnum(m.get("start_time_s"))
        start_txt = (datetime.datetime.fromtimestamp(start, datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
                     if start is not None else "&mdash;")
        o = get(m, "map_frame", "origin")
        origin = ""
        if isinstance(o, dict) and fnum(o.get("latitude_deg")) is not None:
            origin = (f" at {fnum(o.get('latitude_deg')):.6f}&deg;, {fnum(o.get('longitude_deg')) or 0.0:.6f}&deg;, "
                      f"{fnum(o.get('altitude_m')) or 0.0:.1f} m")
        stats = m.get("stats") if isinstance(m.get("stats"), dict) else {}
        rows = [("Scenario", esc(m.get("scenario", "?"))), ("Seed", fmt(m.get("seed"))),
                ("Duration", fmt(fnum(m.get("duration_s")), 1, " s")), ("Start", start_txt),
                ("Map frame", esc(get(m, "map_frame", "kind") or "?") + origin),
                ("Truth", f"{fmt(stats.get('vehicles'))} vehicles, {fmt(stats.get('truth_rows'))} rows, "
                          f"{fmt(stats.get('lane_changes'))} lane changes, {fmt(stats.get('merges'))} merges, "
                          f"tick {data.tick_s:.2f} s")]
        if "junction_passages" in stats:  # a road network (the urban scenario)
            rows.append(("Road network", f"{fmt(stats.get('junction_passages'))} junction passages, "
                                         f"{fmt(stats.get('signal_heads'))} traffic-light heads on fixed-time plans "
                                         f"(<code>sim/signals.csv</code>)"))
            if stats.get("pedestrians"):
                rows.append(("People", f"{fmt(stats.get('pedestrians'))} pedestrians on "
                                       f"{fmt(stats.get('sidewalk_m'))} m of sidewalk; cyclists ride in the traffic"))
        parts.append(table(["", ""], rows, cls="kv"))
        arows = []
        for a in data.agents:
            off = fnum(a.get("clock_offset_s"))
            gnss = f"{get(a, 'gnss', 'format') or ''} {get(a, 'gnss', 'rate_hz') or ''} Hz" if a.get("gnss") else ""
            arows.append([esc(a["id"]), esc(a.get("kind", "")), fmt(a.get("vehicle_id")),
                          fmt(off * 1e3 if off is not None else None, 1, " ms"), esc(get(a, "lidar", "model") or ""),
                          esc(gnss), fmt(fnum(get(a, "body", "length_m")), 2, " m")])
        if arows:
            parts.append("<h3>Agents</h3>" + table(["agent", "kind", "vehicle_id", "clock offset", "LiDAR", "GNSS",
                                                     "length"], arows))
    parts.append("<h3>Metrics per stage</h3>" + _metrics(data))
    turns = _turn_movements(data)
    if turns:
        parts.append("<h3>Turn movements per approach</h3>" + turns)
    parts.append("<h3>Fusion server counters</h3>" + _counters(data))
    parts.append("<h3>Post-processing</h3>" + _postprocess(data))
    return "".join(parts)


def _metrics(data):
    rows = []
    for agent, d in data.detection_eval.items():
        o = d.get("overall") or {}
        rng = f"{fnumf(o.get('from_m'), 0)}&ndash;{fnumf(o.get('to_m'), 0)} m"
        rows.append([f"detection {esc(agent)} ({rng})", fnumf(o.get("recall")), fnumf(o.get("precision")),
                     "&mdash;", "&mdash;", "&mdash;", "&mdash;",
                     fnumf(o.get("median_centre_error_m")) + " <small>(median centre)</small>",
                     fnumf(o.get("truth")), fnumf(o.get("false_positives"))])
    for name, d in (("fused tracks", data.fused_eval), ("post-processed", data.refined_eval)):
        if d is None:
            rows.append([name, '<span class="miss">eval file missing</span>'] + [""] * 8)
            continue
        rows.append([name, fnumf(d.get("recall")), fnumf(d.get("precision")), fnumf(d.get("MOTA")),
                     fnumf(d.get("id_switches")), fnumf(d.get("HOTA")), fnumf(d.get("IDF1")),
                     fnumf(get(d, "errors", "position_rmse_m")), fnumf(d.get("GT")), fnumf(d.get("FP"))])
    for name, d in (("people, fused", data.fused_eval), ("people, post-processed", data.refined_eval)):
        g = get(d or {}, "class_groups", "persons")
        if g and fnum(g.get("GT")):  # pedestrians and cyclists, where the truth has them
            rows.append([name, fnumf(g.get("recall")), fnumf(g.get("precision")), fnumf(g.get("MOTA")),
                         fnumf(g.get("id_switches")), fnumf(g.get("HOTA")), "&mdash;",
                         fnumf(get(g, "errors", "position_rmse_m")), fnumf(g.get("GT")), fnumf(g.get("FP"))])
    if not data.detection_eval and data.fused_eval is None and data.refined_eval is None:
        return note("No evaluation files in OUT/eval (detection_*.json, fused.json, refined.json).")
    parts = [table(["stage", "recall", "precision", "MOTA", "ID switches", "HOTA", "IDF1", "position error [m]",
                    "truth objects", "false positives"], rows)]
    min_pts = next((d.get("min_points") for d in data.detection_eval.values() if "min_points" in d), None)
    gate = fnum(get(data.fused_eval or data.refined_eval or {}, "config", "gate_m"))
    parts.append(note(f"Detection: <code>edge_agent detect-eval</code>, vehicles with &ge; {fmt(min_pts)} LiDAR "
                      "returns must be found, bird's-eye centre gate; position error = median centre error. "
                      f"Tracks: <code>fusion_server eval</code> (CLEAR MOT, HOTA, IDF1; centre gate {fmt(gate, 1)} m; "
                      f"counted: {esc(get(data.fused_eval or data.refined_eval or {}, 'config', 'classes') or 'all')}"
                      ", people apart where the truth has them); "
                      "position error = RMSE over matches. Recall/precision/MOTA/HOTA/IDF1 are fractions."))
    parts.append(_detection_bins(data))
    return "".join(parts)


def _turn_movements(data):
    """The count per approach lanelet and turn (eval --map), truth against the fused and the refined tracks;
    "" when the evaluation has no junction passage of the truth (the freeway)."""
    stages = [(name, get(d or {}, "turn_movements")) for name, d in
              (("fused tracks", data.fused_eval), ("post-processed", data.refined_eval))]
    stages = [(name, t) for name, t in stages if t]
    if not stages or not any((t.get("truth_passages") or 0) > 0 for _, t in stages):
        return ""
    cells = {}
    for i, (_, t) in enumerate(stages):
        for c in t.get("cells") or []:
            row = cells.setdefault((c.get("approach_lanelet"), c.get("turn")), [c.get("truth"), None, None])
            row[1 + i] = c.get("tracks")
    rows = [[esc(str(a)), esc(str(turn)), fmt(v[0])] + [fmt(x) if x is not None else "0" for x in v[1:1 + len(stages)]]
            for (a, turn), v in sorted(cells.items(), key=lambda kv: (str(kv[0][0]), str(kv[0][1])))]
    summary = "; ".join(f"{esc(name)}: {fmt(t.get('counted'))} of {fmt(t.get('truth_passages'))} observable passages "
                        f"counted in their approach and turn ({100 * (t.get('accuracy') or 0):.1f} %), "
                        f"{fmt(t.get('overcounted'))} too many" for name, t in stages)
    return table(["approach lanelet", "turn", "truth"] + [name for name, _ in stages], rows) + note(
        f"{summary}. <code>fusion_server eval --map</code>: each trajectory walked along the map's lanelets, a run "
        "through junction lanelets between the lanelet before it and a different one after it is a passage; "
        f"{fmt(stages[0][1].get('truth_unobservable'))} truth passages of vehicles seen with too few returns are left out.")


def _detection_bins(data):
    """Per agent, recall and precision by range bin (detection_<agent>.json bins)."""
    agents = [a for a, d in data.detection_eval.items() if isinstance(d.get("bins"), list) and d["bins"]]
    if not agents:
        return ""
    def key(b):
        return (fnum(b.get("from_m")), fnum(b.get("to_m")))
    bins = []
    for a in agents:
        for b in data.detection_eval[a]["bins"]:
            if isinstance(b, dict) and key(b) not in bins:
                bins.append(key(b))
    header = ["agent"] + [f"{fmt(lo, 0)}&ndash;{fmt(hi, 0)} m" for lo, hi in bins]
    rows = []
    for a in agents:
        by = {key(b): b for b in data.detection_eval[a]["bins"] if isinstance(b, dict)}
        row = [esc(a)]
        for k in bins:
            b = by.get(k)
            row.append("&mdash;" if b is None else
                       f"{fnumf(b.get('recall'))} / {fnumf(b.get('precision'))} "
                       f"<small>({fnumf(b.get('truth'))}, {fnumf(b.get('median_centre_error_m'), 2)} m)</small>")
        rows.append(row)
    return ("<h3>Detection by range: recall / precision <small>(truth vehicles, median centre error)</small></h3>" +
            table(header, rows))


def _counters(data):
    s = data.summary
    if not isinstance(s, dict):
        return note("summary.json missing.")
    parts = []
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
        streams = [v for v in st.values() if isinstance(v, dict)]
        arows.append([esc(name), fnumf(get(st, "detections", "accepted")), fnumf(get(st, "ego_state", "accepted")),
                      fmt(sum(int(fnum(v.get("out_of_order")) or 0) for v in streams)),
                      fmt(sum(int(fnum(v.get("duplicates")) or 0) for v in streams)),
                      fmt(fnum(a.get("clock_offset_ms")), 2, " ms") +
                      (f" ({esc(a['clock_offset_source'])})" if isinstance(a.get("clock_offset_source"), str) else ""),
                      fmt(fnum(a.get("latency_ms")), 2, " ms"),
                      fmt(fnum(a.get("receive_delay_ms")), 2, " ms"),
                      fnumf(a.get("stale_transitions")), fmt(a.get("clock_flagged")),
                      fmt(a.get("frame_convention_flagged"))])
    if arows:
        parts.append(table(["agent", "detection frames", "ego states", "out of order", "duplicates",
                            "clock offset vs GNSS", "latency", "receive − capture", "stale transitions", "clock flagged",
                            "frame convention flagged"], arows))
    return "".join(parts)


def _postprocess(data):
    p = data.postprocess_eval
    if not isinstance(p, dict):
        return note("eval/postprocess.json missing.")
    lk = p.get("linking") if isinstance(p.get("linking"), dict) else {}
    links = lk.get("links") if isinstance(lk.get("links"), list) else []
    rows = [("rows in / out", f"{fnumf(p.get('input_rows'))} / {fnumf(p.get('output_rows'))}"),
            ("tracks in / out", f"{fnumf(p.get('input_tracks'))} / {fnumf(p.get('output_tracks'))}"),
            ("outliers replaced (chi-square)", f"{fnumf(get(p, 'outliers', 'rows_flagged'))} rows "
             f"(map {fnumf(get(p, 'outliers', 'map'))}, Frenet {fnumf(get(p, 'outliers', 'frenet'))})"),
            ("ID-switch links", f"{len(links)} (fuzzy stage: candidates {fnumf(lk.get('candidates'))}, rejected: lane "
             f"{fnumf(lk.get('rejected_lane'))}, implied speed {fnumf(lk.get('rejected_implied_speed'))}, score "
             f"{fnumf(lk.get('rejected_score'))}; re-entry stage: {fnumf(lk.get('reentry_links'))} links, "
             f"{fnumf(lk.get('unfilled_gaps'))} gaps left unfilled)"),
            ("reconstructed rows", fnumf(p.get("reconstructed_rows"))),
            ("noise (estimated)", f"position {fnumf(get(p, 'noise', 'map_position_sigma_m'))} m, "
             f"speed {fnumf(get(p, 'noise', 'map_speed_sigma_mps'))} m/s, heading "
             f"{fnumf(get(p, 'noise', 'map_heading_sigma_deg'), 2)}&deg;"),
            ("Frenet source", esc(p.get("frenet_source", "?")) +
             (f", road-frame misses {fnumf(p.get('road_frame_misses'))}" if "road_frame_misses" in p else ""))]
    out = table(["", ""], rows, cls="kv")
    misses, n_in = p.get("road_frame_misses"), p.get("input_rows")
    if isinstance(misses, int) and isinstance(n_in, int) and n_in and misses > 0.05 * n_in:
        out += note(f"Warning: {misses:,} of {n_in:,} rows found no road frame when the Frenet columns were "
                    "recomputed from the map: check that postprocess used the server's map frame kind (local ENU "
                    "here).")
    return out


# ----------------------------------------------------------------------------------------------------
# Map view
# ----------------------------------------------------------------------------------------------------

CLUTTER_COLOURS = {"tree": "#2e7d32", "building": "#8d6e63", "sign_post": "#616161", "sign_face": "#9e9e9e",
                   "barrier": "#ef6c00", "bin": "#5d4037"}


def _stationary(data, agent, series):
    """An RSU (manifest kind), else an agent whose truth never moves more than a metre."""
    kind = next((a.get("kind") for a in data.agents if str(a["id"]) == agent), None)
    if kind is not None:
        return kind == "rsu"
    xs, ys = [p[1] for p in series], [p[2] for p in series]
    return max(xs) - min(xs) < 1.0 and max(ys) - min(ys) < 1.0


def _clutter_boxes(clutter):
    """Corner lists of the clutter boxes (a display of clutter.csv's pose and size), per kind."""
    out = collections.OrderedDict()
    for c in clutter:
        h = math.radians(c["heading"])
        ch, sh = math.cos(h), math.sin(h)
        hl, hw = max(c["length"], 0.6) / 2, max(c["width"], 0.6) / 2
        out.setdefault(c["kind"], []).append([(c["x"] + ch * u - sh * v, c["y"] + sh * u + ch * v)
                                              for u, v in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))])
    return out


def _draw_map(ax, data, mp, tracks_on, off_tracks, off_dets, full):
    plots.polygons(ax, mp.get("lanelet_polygons") or [], "#e2e2e2", zorder=1, label="road surface")
    solid = [b["points"] for b in mp.get("bounds") or [] if isinstance(b, dict) and not b.get("dashed")]
    dashed = [b["points"] for b in mp.get("bounds") or [] if isinstance(b, dict) and b.get("dashed")]
    plots.lines(ax, solid, "#555", width=0.5 if full else 0.9, zorder=2, label="lanelet bounds")
    plots.lines(ax, dashed, "#9a9a9a", width=0.5 if full else 0.8, style="solid" if full else (0, (5, 5)), zorder=2)
    if data.clutter:
        for kind, boxes in _clutter_boxes(data.clutter).items():
            col = CLUTTER_COLOURS.get(kind, "#777")
            plots.polygons(ax, boxes, col, edge=col, width=0.6, alpha=0.55, zorder=3)
        plots.points(ax, [], "#2e7d32", size=6, marker="s", alpha=0.55, label="off-road objects (clutter.csv)")
    if tracks_on is not None:
        by_id = collections.defaultdict(list)
        for r in tracks_on:
            by_id[r["id"]].append((r["t"], r["x"], r["y"]))
        segs, cols = [], []
        for tid, rs in by_id.items():
            rs.sort()
            for s in plots.split(rs, 0.5):
                segs.append([(x, y) for _, x, y in s])
                cols.append(plots.track_colour(tid))
        plots.lines(ax, segs, None, width=0.9 if full else 1.5, colours=cols, zorder=4)
        if segs:
            ax.plot([], [], color=plots.PALETTE[0], lw=1.5, label="fused tracks (colour = track ID)")
    for i, (agent, series) in enumerate(sorted((data.truth_agents or {}).items())):
        col = plots.agent_colour(agent, i)
        if _stationary(data, agent, series):
            ax.plot([series[0][1]], [series[0][2]], ls="none", marker="^", ms=10, color=col, mec="white",
                    zorder=7, label=agent.upper())
            ax.annotate(f" {agent.upper()}", (series[0][1], series[0][2]), xytext=(7, 0), textcoords="offset points",
                        color=col, fontsize=10, fontweight="bold", va="center", zorder=7,
                        annotation_clip=True)
        else:
            plots.lines(ax, [[(x, y) for _, x, y in series]], col, width=2.2, style=(0, (6, 3)), alpha=0.9,
                        zorder=5, label=f"{agent.upper()} path (truth)")
    if off_dets:
        plots.points(ax, [(d["x"], d["y"]) for d in off_dets], "#e53935", size=2.0 if full else 3.0, alpha=0.6,
                     zorder=6, label="received detections off the road")
    if off_tracks:
        plots.points(ax, [(r["x"], r["y"]) for r in off_tracks], "#b71c1c", size=5 if full else 7, marker="x",
                     zorder=8, label="track rows off the road (removed)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")


def section_map(data):
    mp, why = section_of(data, "map")
    if mp is None:
        return note(esc(why) + ": no map view.")
    off, why_off = section_of(data, "off_road")
    off_track_rows = set(get(off, "tracks", "rows") or [])
    off_det_rows = set(get(off, "detections", "rows") or [])
    tracks = data.tracks
    tracks_on = [r for r in tracks if r["row"] not in off_track_rows] if tracks is not None else None
    off_tracks = [r for r in tracks or [] if r["row"] in off_track_rows]
    off_dets = [d for d in data.detections or [] if d["row"] in off_det_rows]
    parts = []
    extent = mp.get("extent")
    if not (isinstance(extent, list) and len(extent) == 4):
        return note("eval/report_data.json: map.extent missing: no map view.")
    x0, y0, x1, y1 = (float(v) for v in extent)

    fig, ax = plots.new_figure(1000, 640)
    _draw_map(ax, data, mp, tracks_on, off_tracks, off_dets, True)
    ax.set_xlim(*plots.pad(x0, x1, 0.02))
    ax.set_ylim(*plots.pad(y0, y1, 0.02))
    plots.title_legend(ax, "Map view (map frame)", ncol=4)
    parts.append(figure(plots.to_svg(fig), "Whole map: lanelets of <code>" + esc(mp.get("file", "sim/map.osm")) +
                        "</code>. Fused trajectories from <code>tracks.csv</code> (rows off the road removed); the "
                        "CAVs' true paths from <code>truth_agents.csv</code>."))

    # Zoom on the busiest stretch: the RSU (on the freeway at the on-ramp merge, on a road network at a
    # junction), else the first off-road row or track.
    centre, what = None, ""
    rsu = [s for a, s in sorted((data.truth_agents or {}).items()) if _stationary(data, a, s)]
    if rsu:
        on_network = bool(((data.manifest or {}).get("road") or {}).get("network"))
        centre, what = (rsu[0][0][1], rsu[0][0][2]), "the RSU (at a junction)" if on_network else "the RSU (the on-ramp merge)"
    elif off_tracks:
        centre, what = (off_tracks[0]["x"], off_tracks[0]["y"]), "the first track row off the road"
    elif tracks:
        centre, what = (tracks[0]["x"], tracks[0]["y"]), "the first fused track"
    if centre:
        fig, ax = plots.new_figure(1000, 520)
        _draw_map(ax, data, mp, tracks_on, off_tracks, off_dets, False)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(centre[0] - 160, centre[0] + 160)
        ax.set_ylim(centre[1] - 80, centre[1] + 80)
        plots.title_legend(ax, "Zoom around " + what, ncol=4)
        parts.append(figure(plots.to_svg(fig), "Same layers at a readable scale: dashed lines are lane separators."))
    parts.append(_off_road_table(data, off, why_off))
    return "".join(parts)


def _off_road_table(data, off, why):
    rows = []
    if off is None:
        rows.append(["rows off the road", f'<span class="miss">{esc(why)}</span>', ""])
    else:
        t = off.get("tracks") if isinstance(off.get("tracks"), dict) else None
        if t is None:
            rows.append(["fused track rows off the road", '<span class="miss">not in report_data.json</span>', ""])
        elif "note" in t:
            rows.append(["fused track rows off the road", f'<span class="miss">{esc(t["note"])}</span>', ""])
        else:
            rows.append([f"fused track rows off the road (<code>{esc(t.get('table', 'tracks.csv'))}</code>)",
                         f"{fmt(len(t.get('rows') or []))} of {fnumf(t.get('rows_total'))}",
                         f"{fnumf(t.get('ids_off'))} of {fnumf(t.get('ids_total'))} track IDs"])
            if fnum(t.get("people_rows_beside_road")):
                rows.append(["pedestrian and cyclist rows beside the road (kept, drawn with the tracks)",
                             fnumf(t.get("people_rows_beside_road")), ""])
        d = off.get("detections") if isinstance(off.get("detections"), dict) else None
        if d is None:
            rows.append(["received detections off the road", '<span class="miss">not in report_data.json</span>', ""])
        elif "note" in d:
            rows.append(["received detections off the road", f'<span class="miss">{esc(d["note"])}</span>', ""])
        else:
            by = d.get("by_agent") if isinstance(d.get("by_agent"), dict) else {}
            rows.append(["received detections off the road (their tracks dropped, but people beside the road)",
                         f"{fmt(len(d.get('rows') or []))} of {fnumf(d.get('rows_total'))}",
                         ", ".join(f"{esc(a)} {fnumf(get(v, 'off'))}/{fnumf(get(v, 'total'))}"
                                   for a, v in sorted(by.items()))])
    if data.clutter is not None:
        kinds = collections.Counter(c["kind"] for c in data.clutter)
        rows.append(["off-road objects in the scene (<code>clutter.csv</code>)", f"{len(data.clutter)}",
                     ", ".join(f"{esc(k)} {n}" for k, n in sorted(kinds.items()))])
    out = table(["", "count", "detail"], rows)
    mp = get(data.report_data, "map") or {}
    margin = fmt(fnum(mp.get("on_road_margin_m")), 1)
    rule = get(off, "tracks", "rule")
    track_rule = ("an empty or 0 <code>lanelet_id_sv</code> (or an <code>off_road</code> flag) in the table"
                  if rule == "lanelet_column" else f"outside every lanelet by more than {margin} m")
    out += note(f"Off the road (<code>fusion_server report-data</code>): for detections, outside every lanelet of "
                f"the map by more than {margin} m (the world model's on-road margin); for track rows, {track_rule}.")
    return out


# ----------------------------------------------------------------------------------------------------
# Time-space diagram
# ----------------------------------------------------------------------------------------------------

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


def _lane_runs(rows, key, t0):
    """Per ID, runs of (t - t0, s, row) inside the panel `key`, cut at lane changes, gaps and jumps."""
    runs = []
    by_id = collections.defaultdict(list)
    for r in rows:
        by_id[r["id"]].append(r)
    for vid, rs in by_id.items():
        rs.sort(key=lambda r: r["t"])
        cur, last = [], None
        for r in rs:
            inside = r["s"] is not None and lane_key(r["lane"], r["total"]) == key
            if not inside or (last is not None and (r["t"] - last["t"] > 0.35 or abs(r["s"] - last["s"]) > 40)):
                if cur:
                    runs.append((vid, cur))
                cur, last = [], None
                if not inside:
                    continue
            cur.append((r["t"] - t0, r["s"], r))
            last = r
        if cur:
            runs.append((vid, cur))
    return runs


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
    keys = sorted({lane_key(r["lane"], r["total"]) for r in with_lane}, key=lane_order)
    truth = lane_rows(data.truth)
    tmax = max(r["t"] for r in table_rows) - data.t0
    if data.truth:
        tmax = max(tmax, max(g["t"] for g in data.truth) - data.t0)
    agent_of = {g["id"]: g["agent"] for g in data.truth or [] if g["agent"]}
    parts = []
    for key in keys:
        ss = [r["s"] for r in with_lane if lane_key(r["lane"], r["total"]) == key]
        ylim = plots.pad(min(ss), max(ss), 0.04, minimum=100.0)
        tall = ylim[1] - ylim[0] > 400
        fig, ax = plots.new_figure(1000, 400 if tall else 270)
        # Truth in the background: grey, the CAVs dashed in their colours.
        grey, cav = [], collections.defaultdict(list)
        for vid, run in _lane_runs(truth, key, data.t0):
            pts = [(t, s) for t, s, _ in run]
            (cav[agent_of[vid]] if vid in agent_of else grey).append(pts)
        plots.lines(ax, grey, "#b5b5b5", width=0.9, alpha=0.85, zorder=1, label="truth (all vehicles)")
        for a in sorted(cav):
            plots.lines(ax, cav[a], plots.agent_colour(a), width=2.0, style=(0, (5, 3)), alpha=0.9, zorder=2,
                        label=f"{a.upper()} (truth)")
        # Tracks coloured by ID, each segment touching a reconstructed row dashed black on top.
        segs, cols, gaps = [], [], []
        for tid, run in _lane_runs(with_lane, key, data.t0):
            segs.append([(t, s) for t, s, _ in run])
            cols.append(plots.track_colour(tid))
            for (ta, sa, ra), (tb, sb, rb) in zip(run, run[1:]):
                if ra["reconstructed"] or rb["reconstructed"]:
                    gaps.append([(ta, sa), (tb, sb)])
        plots.lines(ax, segs, None, width=1.4, colours=cols, zorder=3)
        ax.plot([], [], color=plots.PALETTE[0], lw=1.4, label="fused tracks (colour = ID, label = ID)")
        plots.lines(ax, gaps, "#000", width=2.0, style=(0, (2, 2)), zorder=4, label="gap filled by post-processing")
        labelled = collections.Counter()
        for tid, run in _lane_runs(with_lane, key, data.t0):
            if labelled[tid] < 3 and len(run) >= 5:
                labelled[tid] += 1
                ax.annotate(tid, (run[0][0], run[0][1]), xytext=(-2, 0), textcoords="offset points", ha="right",
                            va="center", fontsize=7, color=plots.track_colour(tid), zorder=5, annotation_clip=True)
        ax.set_xlim(0, math.ceil(tmax))
        ax.set_ylim(*ylim)
        ax.set_xlabel("time since start [s]")
        ax.set_ylabel("downtrack s [m]")
        plots.title_legend(ax, f"Time-space diagram: {key}", ncol=5)
        parts.append(figure(plots.to_svg(fig), f"{esc(key)}: downtrack s of every row of <code>{name}</code> in this "
                                               "lane against time; a lane change ends a line in one panel and "
                                               "continues it in another."))
    missing = len(table_rows) - len(with_lane)
    extra = f" {missing:,} rows without Frenet/lane values are not drawn." if missing else ""
    truth_src = "truth from truth_vehicles.csv" if truth else "no truth (truth_vehicles.csv missing or without s/lane)"
    parts.insert(0, note(f"{esc(fallback)}Source: <code>{name}</code> ({len(with_lane):,} rows, "
                         f"{len({r['id'] for r in with_lane})} track IDs); {truth_src}.{extra} "
                         "Lane 1 = leftmost lane in the driving direction; each panel's s axis covers its own tracks."))
    return "".join(parts)


# ----------------------------------------------------------------------------------------------------
# Inter-vehicle distance
# ----------------------------------------------------------------------------------------------------

STAGE_COLOURS = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"]


def _tx(series, tick_s, cols=(0, 1)):
    """(t, value) pairs of JSON rows, cut where time jumps by more than two ticks."""
    pts = [(fnum(p[cols[0]]), fnum(p[cols[1]])) for p in series if isinstance(p, list) and len(p) > max(cols)]
    pts = [p for p in pts if p[0] is not None and p[1] is not None]
    return plots.split(pts, 2.5 * tick_s)


def section_distance(data):
    dist, why = section_of(data, "distance")
    if dist is None:
        return note(esc(why) + ": no inter-vehicle distance.")
    ref = str(dist.get("reference_agent", "?"))
    fol = str(dist.get("followed_agent", "?"))
    stages = [s for s in dist.get("stages") or [] if isinstance(s, dict)]
    truth = dist.get("truth") or []
    tick = data.tick_s
    parts = []
    fig, ax = plots.new_figure(1000, 330)
    plots.lines(ax, _tx(truth, tick), "#d62728", width=1.8, zorder=3, label="ground truth (reference)")
    t_all, d_all = [], []
    for i, s in enumerate(stages):
        segs = _tx(s.get("series") or [], tick)
        plots.lines(ax, segs, STAGE_COLOURS[i % 4], width=1.2, zorder=4, label=str(s.get("name", "?")))
        t_all += [p[0] for seg in segs for p in seg]
        d_all += [p[1] for seg in segs for p in seg]
    if not t_all:
        plt_note = note(f"no track of {esc(fol.upper())} in any stage: only the true distance is known.")
        t_all = [p[0] for seg in _tx(truth, tick) for p in seg]
    else:
        plt_note = ""
    d_all += [p[1] for seg in _tx(truth, tick) for p in seg if t_all and min(t_all) - 1 <= p[0] <= max(t_all) + 1]
    if t_all:
        xlim = (math.floor(min(t_all)), math.ceil(max(t_all)))
        ax.set_xlim(*xlim)
        ax.set_ylim(*plots.pad(min(d_all), max(d_all), 0.08))
        ax.set_xlabel("time since start [s]")
        ax.set_ylabel("distance [m]")
        plots.title_legend(ax, f"(a) Distance {ref.upper()} reference point \u2192 {fol.upper()} centre", ncol=3)
        parts.append(figure(plots.to_svg(fig), "The paper's inter-vehicle distance figure (a): the followed CAV as "
                                               "seen by the platform (its track each tick) against the truth."))
    else:
        plots.close(fig)
    parts.append(plt_note)

    errs = [(s, _tx(s.get("errors") or [], tick)) for s in stages]
    if any(segs for _, segs in errs):
        fig, ax = plots.new_figure(1000, 300)
        ax.axhline(0.0, color="#666", lw=0.9, ls=(0, (3, 3)), zorder=1)
        lim = 0.2
        for i, (s, segs) in enumerate(errs):
            mx = fnum(s.get("max_abs_error_m"))
            label = f"{s.get('name', '?')}: max |error| {mx:.2f} m" if mx is not None else str(s.get("name", "?"))
            plots.lines(ax, segs, STAGE_COLOURS[i % 4], width=1.2, zorder=3, label=label)
            lim = max([lim] + [abs(p[1]) for seg in segs for p in seg])
        for i, (s, segs) in enumerate(errs):
            at = fnum(s.get("max_at_t"))
            hit = [p for seg in segs for p in seg if at is not None and abs(p[0] - at) < tick / 2]
            if hit:
                t, e = max(hit, key=lambda p: abs(p[1]))
                ax.plot([t], [e], ls="none", marker="o", ms=13, mfc="none", mec="#f9a825", mew=2.5, zorder=5,
                        label="largest error of each stage" if i == 0 else None)
                ax.annotate(f"max {abs(e):.2f} m", (t, e), xytext=(12, 0), textcoords="offset points", va="center",
                            color=STAGE_COLOURS[i % 4], fontsize=9.5, fontweight="bold", zorder=6,
                            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
        if t_all:
            ax.set_xlim(*xlim)
        ax.set_ylim(-lim * 1.15, lim * 1.15)
        ax.set_xlabel("time since start [s]")
        ax.set_ylabel("distance error [m]")
        plots.title_legend(ax, "(b) Distance error (measured \u2212 truth)", ncol=3)
        parts.append(figure(plots.to_svg(fig), "(b): error of (a); the rings mark each stage's largest error."))
    rows = []
    for s in stages:
        ids = s.get("track_ids") or []
        rows.append([esc(s.get("name", "?")), fnumf(s.get("max_abs_error_m"), 3, " m"),
                     fnumf(s.get("max_at_t"), 1, " s"), fnumf(s.get("rmse_m"), 3, " m"),
                     fnumf(s.get("mean_error_m"), 3, " m"), fnumf(s.get("ticks")),
                     ", ".join(f"{esc(p[0])} ({fnumf(p[1])})" for p in ids[:6] if isinstance(p, list) and len(p) >= 2),
                     fmt(bool(s.get("recomputed")))])
    if rows:
        parts.append(table(["stage", "max |error|", "at", "RMSE", "mean error", "ticks", "track IDs (ticks)",
                            "distance recomputed"], rows))
    parts.append(note(f"{esc(fol.upper())} = truth vehicle {esc(dist.get('vehicle_id', '?'))} (manifest vehicle_id). "
                      f"Truth distance: {esc(ref.upper())}'s reference point (truth_agents.csv, rear axle on the "
                      f"ground) to {esc(fol.upper())}'s box centre (truth_vehicles.csv), the definition of "
                      "<code>distance_sv</code>. Measured: <code>distance_sv</code> of the track matched to the CAV "
                      f"(<code>fusion_server report-data</code>); where it is empty it is recomputed from the track "
                      f"position and {esc(ref.upper())}'s true pose ('distance recomputed')."))
    return "".join(parts)


# ----------------------------------------------------------------------------------------------------
# Car following
# ----------------------------------------------------------------------------------------------------

def section_car_following(data):
    """The exports, and the car-following pair that stays together longest (highD tracks: precedingId)."""
    links = []
    for rel in ("ngsim/trajectories.csv", "highd/01_recordingMeta.csv", "highd/01_tracksMeta.csv",
                "highd/01_tracks.csv"):
        if os.path.isfile(data.path(rel)):
            links.append(f'<a href="{esc(rel)}">{esc(rel)}</a>')
    parts = [note("Exports of the refined table (<code>fusion_server export</code>): " +
                  (", ".join(links) if links else '<span class="miss">none written</span>') +
                  ". NGSIM in feet, highD in metres; lanes, neighbours and gaps from the map.")]
    tracks = data.highd_tracks()
    if not tracks:
        parts.append(note("highd/01_tracks.csv missing or empty: no car-following pair."))
        return "".join(parts)
    rate = data.highd_frame_rate()
    dt = 1.0 / rate if rate else data.tick_s
    by_pair = collections.defaultdict(list)
    speed = {}
    for frame, vid, v, dhw, lead in tracks:
        speed[(frame, vid)] = v
        if lead:
            by_pair[(vid, lead)].append((frame, dhw))
    if not by_pair:
        parts.append(note("no vehicle had a preceding vehicle in highd/01_tracks.csv."))
        return "".join(parts)
    (follower, leader), series = max(by_pair.items(), key=lambda kv: len(kv[1]))
    series.sort()
    t = [f * dt for f, _ in series]
    xlim = (math.floor(min(t)), math.ceil(max(t)))
    fig, ax = plots.new_figure(1000, 260)
    plots.lines(ax, plots.split([(f * dt, d) for f, d in series], 2.5 * dt), "#1f77b4", width=1.4,
                label=f"gap (dhw), follower {follower} \u2192 leader {leader}")
    ax.set_xlim(*xlim)
    ax.set_ylim(*plots.pad(0.0, max(d for _, d in series), 0.08))
    ax.set_xlabel("time since start [s]")
    ax.set_ylabel("gap [m]")
    plots.title_legend(ax, f"(a) Spacing of the longest car-following pair ({len(series)} frames)")
    parts.append(figure(plots.to_svg(fig), "The figure car-following studies start from: the net gap (front of the "
                                           "follower to the rear of the leader, highD's dhw) while the pair stays "
                                           "together."))
    fig, ax = plots.new_figure(1000, 260)
    vs = []
    for vid, colour, who in ((follower, "#2ca02c", "follower"), (leader, "#d62728", "leader")):
        pts = [(f * dt, speed[(f, vid)]) for f, _ in series if (f, vid) in speed]
        vs += [v for _, v in pts]
        plots.lines(ax, plots.split(pts, 2.5 * dt), colour, width=1.4, label=f"{who} {vid}")
    ax.set_xlim(*xlim)
    ax.set_ylim(*plots.pad(min(vs), max(vs), 0.1))
    ax.set_xlabel("time since start [s]")
    ax.set_ylabel("speed along the lane [m/s]")
    plots.title_legend(ax, "(b) Speeds of the pair")
    parts.append(figure(plots.to_svg(fig), "(b): speeds of follower and leader over the same frames."))
    if os.path.isfile(data.path("ngsim/trajectories.csv")):
        with open(data.path("ngsim/trajectories.csv"), encoding="utf-8", errors="replace") as f:
            head = [next(f, "") for _ in range(3)]
        parts.append(f'<pre class="small">{esc("".join(head))}</pre>')
    return "".join(parts)


# ----------------------------------------------------------------------------------------------------
# ID-switch repair
# ----------------------------------------------------------------------------------------------------

def _txy(rows):
    return [(fnum(p[0]), fnum(p[1]), fnum(p[2])) for p in rows or [] if isinstance(p, list) and len(p) >= 3
            and None not in (fnum(p[0]), fnum(p[1]), fnum(p[2]))]


def section_repair(data):
    rep, why = section_of(data, "repair")
    if rep is None:
        return note(esc(why) + ": no ID-switch repair.")
    links = [l for l in rep.get("links") or [] if isinstance(l, dict)]
    if not links:
        return note("the post-processing merged no tracks (no link in report_data.json's repair.links): no ID-switch "
                    "repair to show.")
    rows = []
    for l in links:
        reentry = l.get("kind") == "reentry"
        margin = l.get("margin")
        rows.append([esc(l.get("old_id")), esc(l.get("new_id")),
                     esc(l["id_after"]) if l.get("id_after") is not None else "&mdash;",
                     "re-entry" if reentry else "fuzzy", fnumf(l.get("gap_s"), 2, " s"), fnumf(l.get("filled_rows")),
                     fnumf(l.get("theta"), 3), fnumf(l.get("theta_downtrack"), 2), fnumf(l.get("theta_speed"), 2),
                     fnumf(l.get("theta_box"), 2), fnumf(l.get("implied_speed_mps"), 1, " m/s"),
                     fnumf(l.get("cost"), 2),
                     fnumf(margin, 1) if reentry and margin is not None else ("&infin;" if reentry else "&mdash;")])
    parts = [table(["old ID", "new ID", "ID after", "stage", "gap", "filled rows", "&Theta;", "&Theta; downtrack",
                    "&Theta; speed", "&Theta; box", "implied speed", "re-entry cost", "margin"], rows),
             note("fuzzy: the paper's score, gaps up to tau; re-entry: a vehicle back after a longer gap, linked when "
                  "its kinematic bridge is likely (cost) and no other candidate comes close (margin); gaps longer than "
                  "reconstruction.max_gap_s keep the ID but are not filled.")]
    ex = rep.get("example")
    if not isinstance(ex, dict):
        parts.append(note("report_data.json has no repair example."))
        return "".join(parts)
    if "note" in ex and len(ex) == 1:
        parts.append(note(esc(ex["note"])))
        return "".join(parts)
    parts.append(_repair_example(data, ex))
    return "".join(parts)


def _repair_example(data, ex):
    old, new = str(ex.get("old_id")), str(ex.get("new_id"))
    after_id = str(ex.get("id_after") if ex.get("id_after") is not None else old)
    end, start = ex.get("end") or {}, ex.get("start") or {}
    ex_, ey_ = fnum(end.get("x")), fnum(end.get("y"))
    if ex_ is None or ey_ is None:
        return note("report_data.json repair.example.end has no position: no example plots.")
    # Road-aligned display frame at the old piece's end: u along its heading, v to the left.
    h0 = math.radians(fnum(end.get("heading_deg")) or 0.0)
    c0, s0 = math.cos(h0), math.sin(h0)

    def uv(x, y):
        dx, dy = x - ex_, y - ey_
        return dx * c0 + dy * s0, -dx * s0 + dy * c0

    lay = {k: _txy(ex.get(k)) for k in ("truth", "old_piece", "new_piece", "forward", "backward", "filled", "after")}
    true_id = ex.get("true_id")
    gap = fnum(ex.get("gap_s"))
    t_end = fnum(end.get("t"))
    parts = []

    # (a) the reconstruction in the road-aligned frame.
    fig, ax = plots.new_figure(1000, 330)
    spec = [("truth", "truth", "#9e9e9e", "solid", 5.0, 0.45),
            ("old_piece", f"old piece: ID {old} (before)", "#1f77b4", "solid", 1.8, 1.0),
            ("new_piece", f"new piece: ID {new} (before)", "#d62728", "solid", 1.8, 1.0),
            ("forward", "forward prediction", "#000000", (0, (4, 3)), 1.8, 1.0),
            ("backward", "backward prediction", "#00bcd4", (0, (4, 3)), 1.8, 1.0),
            ("after", f"ID {after_id} after post-processing", "#2ca02c", "solid", 1.0, 1.0)]
    allp = []
    for key, label, col, style, w, alpha in spec:
        tuv = [(t,) + uv(x, y) for t, x, y in lay[key]]
        allp += [p[1:] for p in tuv]
        plots.lines(ax, [[p[1:] for p in seg] for seg in plots.split(tuv, 0.35)], col, width=w, style=style,
                    alpha=alpha, label=label, zorder=3 if key != "truth" else 1)
    fill_uv = [uv(x, y) for _, x, y in lay["filled"]]
    allp += fill_uv
    plots.points(ax, fill_uv, "#2ca02c", size=4.5, label=f"fused = reconstructed rows (ID {after_id} after)", zorder=4)
    if allp:
        us, vs = [p[0] for p in allp], [p[1] for p in allp]
        vlim = max(1.0, max(abs(v) for v in vs) * 1.15)
        ax.set_xlim(*plots.pad(min(us), max(us), 0.02))
        ax.set_ylim(-vlim, vlim)
    ax.set_xlabel(f"along the heading of ID {old}'s last sample [m]")
    ax.set_ylabel("lateral [m] (left +)")
    plots.title_legend(ax, "(a) Reconstruction in the road-aligned map frame (lateral axis exaggerated)", ncol=4)
    t_end_txt = f"{t_end:.1f} s" if t_end is not None else "?"
    t_start = fnum(start.get("t"))
    start_txt = f"at {t_start:.1f} s" if t_start is not None else "later"
    gap_txt = f" ({gap:.1f} s later)" if gap is not None else ""
    parts.append(figure(plots.to_svg(fig),
                        f"ID switch: track {esc(old)} ends at {t_end_txt} and track {esc(new)} starts {start_txt}"
                        f"{gap_txt}. "
                        f"Forward (from {esc(old)}'s last sample) and backward (from {esc(new)}'s first sample) "
                        "constant speed predictions, along the arc that turns one end's heading into the other's, at "
                        "the mean speed the gap implies (reconstruction.speed gap_mean; the paper: each piece's end "
                        "speed), are fused with &omega;<sub>forward</sub> = 1 &minus; &Delta;t/T, "
                        "&omega;<sub>backward</sub> = &Delta;t/T (the paper's eq. p_fused). Axes: u along "
                        f"{esc(old)}'s heading at its last sample, v to the left (a display rotation)."))

    # (b) along-track position over time.
    def tu(rows):
        return [(t, uv(x, y)[0]) for t, x, y in rows]
    fig, ax = plots.new_figure(1000, 300)
    plots.lines(ax, plots.split(tu(lay["truth"]), 0.35), "#9e9e9e", width=5.0, alpha=0.45, label="truth", zorder=1)
    plots.points(ax, tu(lay["old_piece"]), "#1f77b4", size=3.2, label=f"before: ID {old}")
    plots.points(ax, tu(lay["new_piece"]), "#d62728", size=3.2, label=f"before: ID {new}")
    merged = sorted(tu(lay["after"]) + tu(lay["filled"]))
    plots.lines(ax, plots.split(merged, 0.35), "#2ca02c", width=1.4, label=f"after: ID {after_id}", zorder=2)
    plots.points(ax, tu(lay["filled"]), "#2ca02c", size=4.5, label="after: reconstructed rows", zorder=4)
    pts = tu(lay["old_piece"]) + tu(lay["new_piece"]) + merged
    if pts:
        ax.set_xlim(*plots.pad(min(p[0] for p in pts), max(p[0] for p in pts), 0.02))
        ax.set_ylim(*plots.pad(min(p[1] for p in pts), max(p[1] for p in pts), 0.04))
    ax.set_xlabel("time since start [s]")
    ax.set_ylabel("along-track position u [m]")
    plots.title_legend(ax, "(b) Position over time, before and after", ncol=5)
    parts.append(figure(plots.to_svg(fig), "Before: two IDs with a gap; after: one trajectory with the gap filled."))

    # (c) distance to the truth vehicle.
    errs = ex.get("errors") if isinstance(ex.get("errors"), dict) else {}
    e = {k: [(fnum(p[0]), fnum(p[1])) for p in errs.get(k) or [] if isinstance(p, list) and len(p) >= 2
             and fnum(p[0]) is not None and fnum(p[1]) is not None] for k in ("old", "new", "after", "filled")}
    if any(e.values()):
        fig, ax = plots.new_figure(1000, 260)
        plots.lines(ax, plots.split(e["old"], 0.35), "#1f77b4", width=1.3, label=f"before: ID {old}")
        plots.lines(ax, plots.split(e["new"], 0.35), "#d62728", width=1.3, label=f"before: ID {new}")
        plots.lines(ax, plots.split(e["after"], 0.35), "#2ca02c", width=1.6, label=f"after: ID {after_id}")
        plots.points(ax, e["filled"], "#2ca02c", size=4.5, label="after: reconstructed rows", zorder=4)
        allv = [v for vs in e.values() for _, v in vs]
        if pts:  # the time axis of (b)
            ax.set_xlim(*plots.pad(min(p[0] for p in pts), max(p[0] for p in pts), 0.02))
        ax.set_ylim(0, max(0.2, max(allv) * 1.1))
        ax.set_xlabel("time since start [s]")
        ax.set_ylabel("position error [m]")
        plots.title_legend(ax, f"(c) Distance to the true vehicle ({true_id}), before and after", ncol=4)
        parts.append(figure(plots.to_svg(fig), "Centre distance between each row and the truth vehicle at the same "
                                               "tick: the noise the Kalman smoother removed and the error of the "
                                               "filled gap."))
    elif true_id is None:
        parts.append(note("no truth vehicle matched the pieces: no error plot."))
    fe, fr = fnum(ex.get("filled_max_error_m")), fnum(ex.get("filled_rmse_m"))
    dis = fnum(ex.get("prediction_disagreement_max_m"))
    facts = [("link", f"ID {esc(old)} + ID {esc(new)} &rarr; ID {esc(after_id)}, gap {fmt(gap, 2, ' s')}, "
                      f"{len(lay['filled'])} rows filled ({esc(ex.get('kind', '?'))})"),
             ("fuzzy score &Theta;", fnumf(ex.get("theta"), 3)),
             ("true vehicle", esc(true_id) if true_id is not None else "not identified"),
             ("reconstructed rows vs truth", f"max {fe:.3f} m, RMSE {fr:.3f} m" if fe is not None and fr is not None
              else "&mdash;"),
             ("forward vs backward prediction", f"at most {fmt(dis, 3, ' m')} apart inside the gap")]
    parts.append(table(["", ""], facts, cls="kv"))
    return "".join(parts)


# ----------------------------------------------------------------------------------------------------
# Coverage by agent
# ----------------------------------------------------------------------------------------------------

def section_coverage(data):
    cov, why = section_of(data, "coverage")
    parts = []
    per_agent = {}
    total_ticks = None
    if cov is None:
        parts.append(note(esc(why) + ": no coverage by agent."))
    else:
        per_agent = cov.get("per_agent_ticks") if isinstance(cov.get("per_agent_ticks"), dict) else {}
        total = cov.get("total") if isinstance(cov.get("total"), dict) else {}
        total_ticks = fnum(total.get("vehicle_ticks"))
        rows = [[esc(r.get("seen_by", "?")), fnumf(r.get("vehicle_ticks")), fnumf(r.get("share"), 3),
                 fnumf(r.get("vehicles")), fnumf(r.get("fused_recall"), 3), fnumf(r.get("refined_recall"), 3)]
                for r in cov.get("rows") or [] if isinstance(r, dict)]
        rows.append(["<b>seen by any agent</b>", f"<b>{fnumf(total.get('vehicle_ticks'))}</b>", "1.000",
                     fnumf(total.get("vehicles")), fnumf(total.get("fused_recall"), 3),
                     fnumf(total.get("refined_recall"), 3)])
        parts.append(table(["truth vehicle seen by", "vehicle-ticks", "share", "vehicles", "fused recall",
                            "post-processed recall"], rows))
        parts.append(note(f"Seen = at least {fnumf(cov.get('min_points'))} LiDAR returns on the vehicle "
                          "(truth_vehicles.csv <code>visible_by</code>) in a truth tick. Recall here = share of those "
                          f"vehicle-ticks that <code>fusion_server eval</code>'s matching (CLEAR MOT, centre gate "
                          f"{fnumf(cov.get('gate_m'), 1)} m) pairs with a track row at that tick, so the last row is "
                          "eval's recall; it counts every range, "
                          "unlike the per-agent detection recall above, which is limited to its range bins. Vehicles = "
                          "distinct vehicles in that row at least once (a vehicle can appear in several rows)."))

    # Single agent vs fused: each agent's own recordings through the whole chain alone (fusion_server
    # batch --agent), scored by fusion_server eval against the same ground truth as the fused run.
    agents = [a for a in data.agent_ids if a in data.single_eval or a in per_agent]
    agents += [a for a in sorted(per_agent) if a not in agents]
    if not agents and data.fused_eval is None:
        parts.append(note("no eval/single_&lt;agent&gt;.json and no eval/fused.json: no single-agent comparison."))
        return "".join(parts)
    srows, bars = [], []
    for a in agents:
        m = data.single_eval.get(a) or {}
        n = fnum(per_agent.get(a))
        share = n / total_ticks if n is not None and total_ticks else None
        recall = fnumf(m.get("recall"), 3) if m else f'<span class="miss">single_{esc(a)}.json missing</span>'
        srows.append([esc(a.upper() + " alone"), fnumf(per_agent.get(a)), fmt(share, 3), recall,
                      fnumf(m.get("precision"), 3), fnumf(m.get("MOTA"), 3)])
        bars.append((f"{a.upper()} alone", fnum(m.get("recall")), plots.agent_colour(a)))
    fe = data.fused_eval or {}
    srows.append(["<b>fused (all agents)</b>", fnumf(total_ticks if total_ticks is None else int(total_ticks)),
                  "1.000" if total_ticks else "&mdash;", fnumf(fe.get("recall"), 3), fnumf(fe.get("precision"), 3),
                  fnumf(fe.get("MOTA"), 3)])
    bars.append(("fused", fnum(fe.get("recall")), "#2ca02c"))
    bars.append(("post-processed", fnum(get(data.refined_eval, "recall")), "#1b5e20"))
    parts.append(table(["source", "vehicle-ticks it sees", "share of all seen", "recall", "precision", "MOTA"], srows))
    parts.append(note("Recall, precision and MOTA from <code>fusion_server eval</code> over every vehicle-tick seen by "
                      "any agent (eval/fused.json, eval/single_&lt;agent&gt;.json). A single agent's row is that "
                      "agent's raw sensor recordings run alone through detection, tracking and the world model by "
                      "<code>fusion_server batch --agent</code>: what it delivers without cooperation. Vehicle-ticks "
                      "it sees: eval/report_data.json coverage.per_agent_ticks."))
    vals = [(n, v, c) for n, v, c in bars if v is not None]
    if vals:
        fig, ax = plots.new_figure(1000, 70 + 34 * len(vals))
        ys = list(range(len(vals)))[::-1]
        ax.barh(ys, [v for _, v, _ in vals], color=[c for *_, c in vals], alpha=0.85, height=0.62)
        for y, (n, v, c) in zip(ys, vals):
            inside = v > 0.85
            ax.text(v - 0.01 if inside else v + 0.01, y, f"{v:.3f}", va="center", ha="right" if inside else "left",
                    color="white" if inside else "#111", fontsize=10, fontweight="bold" if inside else "normal")
        ax.set_yticks(ys)
        ax.set_yticklabels([n for n, _, _ in vals])
        ax.set_xlim(0, 1.0)
        ax.set_ylim(-0.6, len(vals) - 0.4)
        ax.grid(axis="y", visible=False)
        ax.set_xlabel("recall over all vehicle-ticks seen by any agent")
        ax.set_title("Cooperative perception: single agent vs fused", pad=8)
        parts.append(figure(plots.to_svg(fig), "Recall over the union of what the agents see (same denominator for "
                                               "every bar)."))
    return "".join(parts)


# ----------------------------------------------------------------------------------------------------
# Offline batch vs live, inputs
# ----------------------------------------------------------------------------------------------------

def section_offline(data):
    c = data.offline_vs_live_eval
    if not isinstance(c, dict):
        return note("eval/offline_vs_live.json missing: the recording was not processed offline.")
    o = data.offline_eval or {}
    f = data.fused_eval or {}
    rows = [["rows", fnumf(c.get("rows_a")), fnumf(c.get("rows_b"))],
            ["tracks", fnumf(c.get("tracks_a")), fnumf(c.get("tracks_b"))],
            ["output instants", fnumf(c.get("instants_a")), fnumf(c.get("instants_b"))],
            ["rows paired with the other table", fnumf(c.get("fraction_a_paired"), 3),
             fnumf(c.get("fraction_b_paired"), 3)],
            ["MOTA", fnumf(f.get("MOTA"), 3), fnumf(o.get("MOTA"), 3)],
            ["ID switches", fnumf(f.get("id_switches")), fnumf(o.get("id_switches"))],
            ["position RMSE [m]", fnumf(get(f, "errors", "position_rmse_m"), 3),
             fnumf(get(o, "errors", "position_rmse_m"), 3)]]
    parts = [table(["", "live (DDS)", "offline (batch of the recording)"], rows)]
    parts.append(note(f"Rows of the two tables paired per output instant within {fnumf(c.get('max_distance_m'), 1)} m "
                      f"(<code>fusion_server compare</code>): median position difference "
                      f"{fnumf(c.get('position_diff_p50_m'), 3)} m, 95th percentile "
                      f"{fnumf(c.get('position_diff_p95_m'), 3)} m, speed difference p95 "
                      f"{fnumf(c.get('speed_diff_p95_mps'), 2)} m/s; {fnumf(c.get('id_changes'))} changes of the id "
                      "pairing. The offline run reads the same DetectionArray and EgoState samples from the recording "
                      "and ticks on the same data clock; the live table differs where frames reached the server after "
                      "their tick or in another order."))
    return "".join(parts)


def section_inputs(data):
    rows = []
    for n, ok in data.files.items():
        if ok:
            status = "read" + (f" ({data.counts[n]:,} rows)" if n in data.counts else "")
            if data.skipped.get(n):
                status += f', <span class="miss">{data.skipped[n]:,} malformed rows skipped</span>'
        else:
            status = '<span class="miss">missing</span>' if not os.path.isfile(data.path(n)) else \
                '<span class="miss">not readable</span>'
        rows.append([f"<code>{esc(n)}</code>", status])
    out = table(["input", "status"], rows)
    skipped = [f"{esc(n)}: {c:,} rows skipped" for n, c in sorted(data.skipped.items())]
    if skipped or data.notes:
        out += "<ul>" + "".join(f"<li>{s}</li>" for s in skipped + [esc(n) for n in data.notes]) + "</ul>"
    else:
        out += note("No malformed rows.")
    out += note("Positions are used as the tables write them (map frame); every derived number (off-road rows, "
                "coverage, distances, the repair example) comes from <code>fusion_server report-data</code> "
                "(eval/report_data.json) and the eval JSON files.")
    return out


SECTIONS = [("summary", "Summary", section_summary), ("map", "Map view", section_map),
            ("timespace", "Time-space diagram per lane", section_time_space),
            ("distance", "Inter-vehicle distance of the followed CAV", section_distance),
            ("carfollowing", "Car following (NGSIM and highD exports)", section_car_following),
            ("repair", "ID-switch repair", section_repair), ("coverage", "Coverage by agent", section_coverage),
            ("offline", "Offline batch of the recording vs live", section_offline),
            ("inputs", "Inputs", section_inputs)]
