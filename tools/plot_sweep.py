#!/usr/bin/env python3
"""Plots a floorbench sweep database: a heatmap over two axes or curves over one, per method.

Usage: /usr/bin/python3 tools/plot_sweep.py DB --x AXIS [--y AXIS] [--metric accuracy] --out PNG
AXIS is a results column (height_m, pitch_deg, roll_deg, noise_scale, obstacles, threshold) or a
detector option a sweep varied, METHOD.OPTION as in the spec's axes (plane.sample_stride_px), read
from the rows' parameters. Cells are averaged over the frames and over every axis not plotted.
Needs python3-matplotlib.
"""
import argparse
import os
import sqlite3
import sys

AXES = ["height_m", "pitch_deg", "roll_deg", "noise_scale", "obstacles", "threshold"]
METRICS = ["accuracy", "precision", "recall", "f1", "iou", "fit_rms", "ms"]


def axis(name):
    """A results column, or METHOD.OPTION of the parameters column."""
    if name in AXES or ("." in name and all(c.isalnum() or c in "._" for c in name)):
        return name
    raise argparse.ArgumentTypeError("%s: not a column (%s) nor METHOD.OPTION" %
                                     (name, ", ".join(AXES)))


def column(name):
    """The SQL expression of an axis, and the method it restricts the rows to (or None)."""
    if name in AXES:
        return name, None
    method, option = name.split(".", 1)
    return "json_extract(parameters, '$.\"%s\"')" % option, method


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("db")
    parser.add_argument("--x", required=True, type=axis)
    parser.add_argument("--y", type=axis)
    parser.add_argument("--metric", default="accuracy", choices=METRICS)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.stderr.write("plot_sweep.py: needs matplotlib (Debian: python3-matplotlib; run with "
                         "/usr/bin/python3)\n")
        return 2
    if not os.path.isfile(args.db):
        sys.stderr.write("plot_sweep.py: %s: no such database\n" % args.db)
        return 2
    db = sqlite3.connect(args.db)
    axes = [args.x] + ([args.y] if args.y else [])
    columns = [column(a) for a in axes]
    exprs = ", ".join(c for c, _ in columns)
    methods_of = sorted({m for _, m in columns if m})
    where = "WHERE method IN (%s)" % ", ".join("?" * len(methods_of)) if methods_of else ""
    query = ("SELECT method, %s, AVG(%s) FROM results %s GROUP BY method, %s ORDER BY method, %s" %
             (exprs, args.metric, where, exprs, exprs))
    try:
        rows = db.execute(query, methods_of).fetchall()
    except sqlite3.Error as e:
        sys.stderr.write("plot_sweep.py: %s: %s\n" % (args.db, e))
        return 2
    # Groups where every frame failed average to NULL; an axis the sweep did not vary is NULL.
    rows = [r for r in rows if r[-1] is not None and all(v is not None for v in r[1:-1])]
    if not rows:
        sys.stderr.write("plot_sweep.py: %s: no %s values over %s\n" %
                         (args.db, args.metric, " and ".join(axes)))
        return 2
    methods = sorted({r[0] for r in rows})
    scale = 100 if args.metric in ("accuracy", "precision", "recall", "f1", "iou") else 1
    unit = " (%)" if scale == 100 else ""
    if not args.y:
        fig, ax = plt.subplots(figsize=(6, 4))
        for m in methods:
            points = [(r[1], r[2]) for r in rows if r[0] == m]
            ax.plot([p[0] for p in points], [scale * p[1] for p in points], marker="o", label=m)
        ax.set_xlabel(args.x)
        ax.set_ylabel(args.metric + unit)
        ax.grid(alpha=0.3)
        ax.legend()
    else:
        fig, grid = plt.subplots(1, len(methods), figsize=(3.8 * len(methods) + 1, 3.8),
                                 squeeze=False, constrained_layout=True)
        # One colour scale for every method, so the panels compare.
        values = [scale * r[3] for r in rows if r[3] is not None]
        low, high = min(values), max(values)
        for ax, m in zip(grid[0], methods):
            mine = [r for r in rows if r[0] == m]
            xs = sorted({r[1] for r in mine if r[1] is not None})
            ys = sorted({r[2] for r in mine if r[2] is not None})
            value = {(r[1], r[2]): r[3] for r in mine}
            image = [[scale * value[(x, y)] if value.get((x, y)) is not None else float("nan")
                      for x in xs] for y in ys]
            shown = ax.imshow(image, origin="lower", aspect="auto", cmap="viridis", vmin=low,
                              vmax=high)
            ax.set_xticks(range(len(xs)), ["%g" % x for x in xs])
            ax.set_yticks(range(len(ys)), ["%g" % y for y in ys])
            for j, row in enumerate(image):
                for i, v in enumerate(row):
                    bright = high > low and (v - low) / (high - low) > 0.6
                    ax.text(i, j, "%.1f" % v, ha="center", va="center", fontsize=7,
                            color="k" if bright else "w")
            ax.set_xlabel(args.x)
            ax.set_ylabel(args.y)
            ax.set_title(m)
        fig.colorbar(shown, ax=list(grid[0]), label=args.metric + unit)
    fig.suptitle("%s: mean %s" % (os.path.basename(args.db), args.metric))
    # Written beside the target under a hidden name, in the target's format, then renamed.
    extension = os.path.splitext(args.out)[1].lstrip(".").lower() or "png"
    tmp = os.path.join(os.path.dirname(args.out) or ".",
                       "." + os.path.basename(args.out) + ".tmp." + extension)
    fig.savefig(tmp, dpi=110, format=extension)
    os.replace(tmp, args.out)
    print("wrote", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
