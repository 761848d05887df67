#!/usr/bin/python3
"""HTML report of CoopTraj's main job (./run demo, deploy/demo/run-demo.sh).

Usage: tools/report/make_report.py OUT [--report FILE]

OUT is the demo's output folder (default of run-demo.sh: out/demo). Reads, each optional:
  OUT/sim/manifest.yaml, truth_vehicles.csv, truth_agents.csv, clutter.csv         (cooptraj-sim)
  OUT/tracks.csv, tracks_refined.csv, detections.csv, summary.json                   (fusion_server)
  OUT/eval/report_data.json                                   (fusion_server report-data: map, off-road
      rows, coverage, inter-vehicle distance, the ID-switch repair example)
  OUT/eval/fused.json, refined.json, detection_<agent>.json, single_<agent>.json, postprocess.json,
      offline.json, offline_vs_live.json                                            (evaluation)
  OUT/highd/, OUT/ngsim/                                                             (exports)
and writes OUT/report.html (or --report FILE): one static file, plots as inline SVG, no external
resources. The report only loads and draws: whatever needs computing is computed by the C++ tools.

Needs Debian's python3-matplotlib and python3-yaml (hence /usr/bin/python3). A missing or unreadable
input costs its own section a one-line note; malformed rows are counted and skipped (listed under
Inputs). Exit status: 0 when the report was written, 2 when OUT is not a folder, the report cannot be
written or matplotlib is missing.
"""

import argparse
import datetime
import os
import sys
import traceback

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

CSS = """
body{font-family:Helvetica,Arial,sans-serif;max-width:1040px;margin:0 auto;padding:16px;color:#1a1a1a;
line-height:1.4;background:#fafafa}
h1{font-size:24px;margin:8px 0 2px}h2{font-size:19px;border-bottom:2px solid #ccc;padding-bottom:3px;margin-top:34px}
h3{font-size:15px;margin:18px 0 6px}
table{border-collapse:collapse;margin:6px 0 10px;font-size:13px;background:#fff}
th,td{border:1px solid #d0d0d0;padding:3px 7px;text-align:right;vertical-align:top}
th{background:#eef1f5;text-align:center}td:first-child{text-align:left}
table.counters td:nth-child(odd){text-align:left}table.kv td:first-child{font-weight:bold;background:#f3f5f8}
table.kv td{text-align:left}table.kv thead{display:none}
pre.small{font-size:11px;overflow-x:auto;background:#f6f6f6;padding:6px;border:1px solid #ddd}
figure{margin:10px 0 18px;background:#fff;border:1px solid #ddd;padding:4px}
figure svg{display:block;width:100%;height:auto}figcaption{font-size:12.5px;color:#444;padding:4px 6px}
.note{font-size:12.5px;color:#555;margin:4px 0 10px}.miss{color:#b71c1c}.toc{font-size:14px}
.sub{color:#555;font-size:13px}.warn{background:#fff3cd;border:1px solid #e0b400;padding:6px 10px;font-size:13px}
code{font-size:12px;background:#eef;padding:0 3px}
"""


def build_report(out_dir):
    """The report's HTML text for the demo folder out_dir."""
    import inputs
    import sections
    esc = sections.esc
    data = inputs.Inputs(out_dir)
    body = []
    for anchor, title, fn in sections.SECTIONS:
        try:
            content = fn(data)
        except Exception as e:  # a bad input must never cost the whole report
            traceback.print_exc(file=sys.stderr)
            content = sections.note(f'<span class="miss">This section could not be built: '
                                    f'{esc(type(e).__name__)}: {esc(e)}</span>')
        body.append(f'<section id="{anchor}"><h2>{esc(title)}</h2>{content}</section>')
    scen = inputs.get(data.manifest, "scenario") or "unknown scenario"
    dur = inputs.fnum(inputs.get(data.manifest, "duration_s"))
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    sub = (f"{esc(scen)}, {dur:.0f} s, agents: {esc(', '.join(data.agent_ids) or 'unknown')} &middot; "
           if dur else f"{esc(scen)} &middot; ") + f"{esc(os.path.abspath(out_dir))} &middot; generated {now}"
    toc = " &middot; ".join(f'<a href="#{a}">{esc(t)}</a>' for a, t, _ in sections.SECTIONS)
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
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print(f"make_report: matplotlib is not importable by {sys.executable} (Debian: apt-get install "
              "python3-matplotlib python3-yaml, and run with /usr/bin/python3)", file=sys.stderr)
        return 2
    html_text = build_report(args.out)
    path = args.report or os.path.join(args.out, "report.html")
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(html_text)
    except OSError as e:
        print(f"make_report: cannot write {path}: {e}", file=sys.stderr)
        return 2
    print(f"make_report: wrote {path} ({len(html_text.encode('utf-8')) / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
