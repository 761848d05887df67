"""Matplotlib figure helpers for the report: each figure becomes inline SVG text.

Text stays text (svg.fonttype none, so the browser draws it and the file stays small); layers with
thousands of points are rasterized inside the SVG (RASTER_POINTS), everything else is vector.
"""

import io
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402

PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
           "#bcbd22", "#393b79", "#ad494a", "#637939", "#7b4173", "#3182bd", "#e6550d", "#31a354"]
AGENT_COLOURS = {"cav1": "#08306b", "cav2": "#a63603", "rsu": "#54278f"}
RASTER_POINTS = 2000  # a layer with more points than this is drawn as an image inside the SVG
DPI = 100  # figure pixels per inch: sizes below are in pixels
RASTER_DPI = 200  # resolution of the rasterized layers

plt.rcParams.update({
    "svg.fonttype": "none", "font.family": "sans-serif",
    "font.sans-serif": ["Helvetica", "Arial", "DejaVu Sans"], "font.size": 9.5,
    "axes.titlesize": 11, "axes.titleweight": "bold", "axes.titlelocation": "left", "axes.labelsize": 10,
    "axes.grid": True, "grid.color": "#e6e6e6", "grid.linewidth": 0.7, "axes.axisbelow": True,
    "legend.fontsize": 9, "legend.frameon": False, "legend.handlelength": 2.4,
    "savefig.dpi": RASTER_DPI, "figure.dpi": DPI,
})


def agent_colour(agent, i=0):
    return AGENT_COLOURS.get(agent, PALETTE[(i + 9) % len(PALETTE)])


def track_colour(track_id):
    """A stable colour per track ID."""
    try:
        k = int(track_id)
    except (TypeError, ValueError):
        k = sum(ord(c) for c in str(track_id))
    return PALETTE[k % len(PALETTE)]


def new_figure(width_px=1000, height_px=320):
    """(figure, axes) of the given pixel size."""
    fig, ax = plt.subplots(figsize=(width_px / DPI, height_px / DPI))
    return fig, ax


def close(fig):
    """Drops a figure that is not drawn."""
    plt.close(fig)


def to_svg(fig):
    """The figure as an inline <svg> element (no XML prolog or doctype); closes the figure."""
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight", pad_inches=0.06, facecolor="white",
                metadata={"Date": None, "Creator": None})
    plt.close(fig)
    text = buf.getvalue()
    text = re.sub(r"^<\?xml[^>]*\?>\s*", "", text)
    text = re.sub(r"^<!DOCTYPE[^>]*>\s*", "", text)
    text = re.sub(r"<metadata>.*?</metadata>\s*", "", text, flags=re.S)
    return text.strip()


def title_legend(ax, title, ncol=4):
    """The title, and under it the legend in rows above the axes (never over the data)."""
    handles, labels = ax.get_legend_handles_labels()
    rows = 0
    if handles:
        # As many columns as fit the axes' width, so that every figure keeps the page's width.
        fig_w_px = ax.figure.get_figwidth() * DPI
        pos = ax.get_position()
        col_px = 48 + 5.4 * max(len(label) for label in labels)
        ncol = max(1, min(ncol, len(handles), int(fig_w_px * pos.width // col_px)))
        rows = -(-len(handles) // ncol)
        # Matplotlib fills a legend column by column; reorder so that it reads row by row.
        order = [r * ncol + c for c in range(ncol) for r in range(rows) if r * ncol + c < len(handles)]
        ax.legend([handles[i] for i in order], [labels[i] for i in order], loc="lower left",
                  bbox_to_anchor=(0.0, 1.005), ncol=ncol, borderaxespad=0.2, columnspacing=1.6)
    ax.set_title(title, pad=6 + 15.5 * rows)


def split(points, max_gap=None, key=0):
    """Lists of consecutive points, cut where None appears or point[key] jumps by more than max_gap."""
    out, cur, last = [], [], None
    for p in points:
        if p is None or (max_gap is not None and last is not None and abs(p[key] - last) > max_gap):
            if cur:
                out.append(cur)
            cur, last = [], None
            if p is None:
                continue
        cur.append(p)
        last = p[key]
    if cur:
        out.append(cur)
    return out


def lines(ax, segments, colour, width=1.2, style="solid", alpha=1.0, label=None, zorder=2, colours=None):
    """Polylines (lists of (x, y)) as one collection; rasterized when dense. Single points are dropped."""
    segs = [[(p[0], p[1]) for p in s] for s in segments if len(s) >= 2]
    if label is not None:  # a legend entry even when there is nothing to draw
        ax.plot([], [], color=colour, lw=width, ls=style, alpha=alpha, label=label)
    if not segs:
        return None
    lc = LineCollection(segs, colors=colours if colours is not None else colour, linewidths=width,
                        linestyles=style, alpha=alpha, zorder=zorder, capstyle="round", joinstyle="round")
    lc.set_rasterized(sum(len(s) for s in segs) > RASTER_POINTS)
    ax.add_collection(lc)
    return lc


def polygons(ax, polys, face, edge="none", width=0.5, alpha=1.0, zorder=1, label=None):
    """Filled polygons (lists of (x, y)) as one collection; rasterized when dense."""
    polys = [p for p in polys if len(p) >= 3]
    if label is not None:
        ax.fill([], [], color=face, alpha=alpha, label=label)
    if not polys:
        return None
    pc = PolyCollection(polys, facecolors=face, edgecolors=edge, linewidths=width, alpha=alpha, zorder=zorder)
    pc.set_rasterized(sum(len(p) for p in polys) > 4 * RASTER_POINTS)
    ax.add_collection(pc)
    return pc


def points(ax, pts, colour, size=3.0, marker="o", alpha=1.0, label=None, zorder=3, edge=None):
    """A scatter layer of (x, y) points; rasterized when dense."""
    pts = [p for p in pts if p is not None]
    if not pts:
        if label is not None:
            ax.plot([], [], ls="none", marker=marker, color=colour, ms=size, label=label)
        return None
    return ax.plot([p[0] for p in pts], [p[1] for p in pts], ls="none", marker=marker, ms=size, color=colour,
                   alpha=alpha, label=label, zorder=zorder, mec=edge or colour,
                   rasterized=len(pts) > RASTER_POINTS)[0]


def pad(lo, hi, frac=0.04, minimum=1.0):
    """(lo, hi) widened by frac of the span (at least minimum wide)."""
    span = max(hi - lo, minimum)
    mid_pad = (span - (hi - lo)) / 2
    return lo - mid_pad - span * frac, hi + mid_pad + span * frac
