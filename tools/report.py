#!/usr/bin/env python3
"""Draws the report of `floorbench experiment paper`: figures, report.md and index.html.

Usage: /usr/bin/python3 tools/report.py REPORT_DIR
REPORT_DIR holds experiment.json and eval/DATASET_METHOD/{metrics.json,roc.csv,per_frame.csv}.
Needs Debian's python3-matplotlib (apt-get install python3-matplotlib).
"""
import csv
import html
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("report.py: needs matplotlib (Debian: apt-get install python3-matplotlib; "
                     "run with /usr/bin/python3)\n")
    sys.exit(2)

NAMES = {"a1": "A1 fixed pitch", "a2": "A2 pitch compensated", "a3": "A3 pitch+roll compensated",
         "vdisp": "V-disparity", "plane": "inverse-depth plane (ours)"}
STYLE = {"a1": ("tab:blue", "-"), "a2": ("tab:red", "-"), "a3": ("tab:orange", "--"),
         "vdisp": ("tab:green", "-"), "plane": ("tab:purple", ":")}


def fmt(value, pattern="%.3f", scale=1.0):
    """A number for the tables; an em dash where it does not exist (JSON null)."""
    return "—" if value is None else pattern % (scale * value)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    def number(x):
        try:
            return float(x)
        except ValueError:
            return math.nan
    return {key: [number(r[key]) if key != "status" else r[key] for r in rows] for key in rows[0]}


def load(root):
    with open(os.path.join(root, "experiment.json")) as f:
        experiment = json.load(f)
    if not experiment.get("complete", False):
        raise ValueError("the experiment has not finished (run it again to resume)")
    runs = {}
    for run in experiment["runs"]:
        folder = os.path.join(root, run["report"])  # relative to the report folder
        with open(os.path.join(folder, "metrics.json")) as f:
            metrics = json.load(f)
        entry = {"metrics": metrics, "per_frame": read_csv(os.path.join(folder, "per_frame.csv"))}
        if os.path.exists(os.path.join(folder, "roc.csv")):
            entry["roc"] = read_csv(os.path.join(folder, "roc.csv"))
        runs[(run["dataset"], run["method"])] = entry
    return experiment, runs


def save(fig, root, name):
    path = os.path.join(root, name)
    tmp = os.path.join(root, "." + name + ".tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)
    return name


def fig_roc(runs, root, dataset):
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    widest, lowest = 0.0, 1.0  # the FPR and TPR range the best thresholds need
    for method in ["vdisp", "a1", "a2", "a3", "plane"]:
        run = runs.get((dataset, method))
        if not run or "roc" not in run:
            continue
        roc = run["roc"]
        points = sorted(zip(roc["fpr"], roc["tpr"]))
        best = run["metrics"].get("best_threshold")
        for t, fpr, tpr in zip(roc["threshold"], roc["fpr"], roc["tpr"]):
            if t == best:
                widest, lowest = max(widest, fpr), min(lowest, tpr)
        color, line = STYLE[method]
        ax.plot([0] + [p[0] for p in points] + [1], [0] + [p[1] for p in points] + [1],
                line, color=color, marker=".",
                label="%s (AUC %s)" % (NAMES[method], fmt(run["metrics"]["auc"])))
    ax.set_xlabel("false positive rate (not-ground called ground)")
    ax.set_ylabel("true positive rate (ground found)")
    ax.set_title("ROC on %s (cf. the paper's Fig. 2a)" % dataset)
    # Good detectors live at small FPR: show that end, widened until every best point shows.
    ax.set_xlim(0, min(1.0, max(0.05, 0.25 if widest < 0.2 else 1.25 * widest)))
    ax.set_ylim(max(0.0, min(0.5, lowest - 0.05)), 1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    return save(fig, root, "fig2a_roc_%s.png" % dataset)


def fig_accuracy(runs, root, dataset):
    groups = [("m of depth", ["a1", "a2", "a3"]), ("px of disparity", ["vdisp"]),
              ("m of height", ["plane"])]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True)
    for ax, (unit, methods) in zip(axes, groups):
        for method in methods:
            run = runs.get((dataset, method))
            if not run or "roc" not in run:
                continue
            color, line = STYLE[method]
            ax.plot(run["roc"]["threshold"], [100 * a for a in run["roc"]["mean_frame_accuracy"]],
                    line, color=color, label=NAMES[method])
        ax.set_xlabel("threshold T (%s)" % unit)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("average accuracy over frames (%)")
    fig.suptitle("Average accuracy versus threshold on %s (cf. Fig. 2b)" % dataset)
    return save(fig, root, "fig2b_accuracy_%s.png" % dataset)


def fig_per_frame(runs, root, dataset, methods, name, title):
    fig, ax = plt.subplots(figsize=(9, 3.6))
    for method in methods:
        run = runs.get((dataset, method))
        if not run:
            continue
        color, line = STYLE[method]
        ax.plot([100 * a for a in run["per_frame"]["accuracy"]], line, color=color,
                label="%s accuracy (T = %g)" % (NAMES[method], run["metrics"]["best_threshold"]))
    ax.set_xlabel("frame")
    ax.set_ylabel("accuracy (%)")
    ax.grid(alpha=0.3)
    if len(methods) == 1:
        run = runs.get((dataset, methods[0]))
        if run:
            twin = ax.twinx()
            twin.plot([1000 * r for r in run["per_frame"]["fit_rms"]], color="0.4", lw=0.8,
                      label="curve fit RMS")
            twin.set_ylabel("curve fit RMS (mm)")
            twin.legend(fontsize=7, loc="lower right")
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(title)
    return save(fig, root, name)


def claims(runs):
    def get(dataset, method, key):
        run = runs.get((dataset, method))
        if not run or key not in run["metrics"]:
            return None
        return run["metrics"][key]

    def acc(dataset, method):
        best = get(dataset, method, "best")
        return None if best is None or best["accuracy"] is None else 100 * best["accuracy"]

    out = []
    def compare(text, dataset, better, worse):
        a_auc, b_auc = get(dataset, better, "auc"), get(dataset, worse, "auc")
        a_acc, b_acc = acc(dataset, better), acc(dataset, worse)
        if None in (a_auc, b_auc, a_acc, b_acc):
            return
        holds = a_auc > b_auc and a_acc > b_acc
        mixed = (a_auc > b_auc) != (a_acc > b_acc)
        verdict = "holds" if holds else ("mixed" if mixed else "does not hold")
        out.append((text, verdict,
                    "%s: AUC %.3f vs %.3f, best accuracy %.2f %% vs %.2f %%" %
                    (dataset, a_auc, b_auc, a_acc, b_acc)))

    compare("A2 is better than V-disparity (Fig. 2a)", "dataset2", "a2", "vdisp")
    compare("V-disparity is better than A1 (Fig. 2a)", "dataset2", "vdisp", "a1")
    compare("A3's roll compensation beats A2 under roll (Fig. 3g-i)", "dataset3", "a3", "a2")
    compare("A2 is better than V-disparity on difficult frames (Fig. 3j-k)", "dataset4", "a2",
            "vdisp")
    return out


def table(runs):
    rows = []
    for dataset in ["dataset1", "dataset2", "dataset3", "dataset4"]:
        for method in ["a1", "a2", "a3", "vdisp", "plane"]:
            run = runs.get((dataset, method))
            if not run or not run["metrics"].get("labelled"):
                continue
            m = run["metrics"]
            rows.append([dataset, NAMES[method], fmt(m["auc"]),
                         "%g %s" % (m["best_threshold"], m["threshold_unit"]),
                         fmt(m["best"]["accuracy"], "%.2f", 100), fmt(m["best"]["f1"]),
                         fmt(m["best"]["iou"]), "%d" % m["unreliable_frames"],
                         "%d" % m.get("failed_frames", 0), fmt(m["median_ms"], "%.2f")])
    return ["dataset", "method", "AUC", "best T", "accuracy %", "F1", "IoU", "unreliable",
            "failed", "ms/frame"], rows


def rejection_rows(runs):
    rows = []
    for dataset in ["dataset1", "dataset2", "dataset3"]:
        run = runs.get((dataset, "a2"))
        if not run or "rejection" not in run["metrics"]:
            continue
        r = run["metrics"]["rejection"]
        pct = lambda x: fmt(x, "%.2f", 100)
        corr = r["fit_rms_accuracy_correlation"]
        rows.append([dataset, pct(r["all_frames_mean_accuracy"]),
                     "%s (%d rejected)" % (pct(r["unreliable_flag"]["kept_mean_accuracy"]),
                                           r["unreliable_flag"]["rejected"]),
                     "%s (%d rejected)" % (pct(r["fit_rms_top_decile"]["kept_mean_accuracy"]),
                                           r["fit_rms_top_decile"]["rejected"]),
                     fmt(corr, "%.2f")])
    return ["dataset", "all frames", "without unreliable", "without top-decile fit RMS",
            "corr(fit RMS, accuracy)"], rows


def markdown_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def html_table(header, rows):
    head = "".join("<th>%s</th>" % html.escape(h) for h in header)
    body = "".join("<tr>%s</tr>" % "".join("<td>%s</td>" % html.escape(c) for c in r)
                   for r in rows)
    return "<table><tr>%s</tr>%s</table>" % (head, body)


def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    root = sys.argv[1]
    try:
        experiment, runs = load(root)
    except (OSError, KeyError, ValueError) as e:
        sys.stderr.write("report.py: %s: cannot read the experiment (%s)\n" % (root, e))
        return 2
    figures = [
        ("ROC on dataset 2", fig_roc(runs, root, "dataset2")),
        ("Average accuracy versus threshold on dataset 2", fig_accuracy(runs, root, "dataset2")),
        ("A2 per frame on dataset 2, with its curve fit error",
         fig_per_frame(runs, root, "dataset2", ["a2"], "fig2c_a2_per_frame_dataset2.png",
                       "A2 per frame on dataset2 at its best threshold (cf. Fig. 2c)")),
        ("A2 against A3 under roll (dataset 3)",
         fig_per_frame(runs, root, "dataset3", ["a2", "a3"], "roll_a2_a3_dataset3.png",
                       "Per-frame accuracy on dataset3 (pitch and roll change)")),
        ("ROC on dataset 3", fig_roc(runs, root, "dataset3")),
    ]
    if os.path.exists(os.path.join(root, "fig3_dataset4_overlays.jpg")):
        figures.append(("Dataset 4 frames painted: truth, A2, V-disparity, plane (cf. Fig. 3)",
                        "fig3_dataset4_overlays.jpg"))
    verdicts = claims(runs)
    header, rows = table(runs)
    rej_header, rej_rows = rejection_rows(runs)
    cap = experiment.get("frames_cap", 0)
    scope = ("every frame" if not cap else "at most %d frames a shot" % cap) + \
        (", images at scale %g" % experiment["scale"] if experiment.get("scale", 1) != 1 else "")
    md = ["# The depth paper's experiments on floorbench data", "",
          "Kırcalı & Tek, *Ground Plane Detection Using an RGB-D Sensor*, section 3, reproduced on "
          "the recipe datasets (`floorbench dataset list`; %s). Ground truth is exact, so every "
          "dataset is scored (the paper labelled datasets 1 and 2 by hand). Thresholds are swept "
          "as constant bands; the best threshold maximises pooled accuracy. Wall time: %.0f s." %
          (scope, experiment["seconds"]), "", "## The paper's claims", ""]
    md += ["- **%s**: %s (%s)." % (text, verdict, numbers) for text, verdict, numbers in verdicts]
    md += ["", "## Every method on every dataset", "", markdown_table(header, rows), "",
           "## Rejecting unreliable frames (A2; the paper's future work)", "",
           markdown_table(rej_header, rej_rows), ""]
    for title, name in figures:
        md += ["## " + title, "", "![%s](%s)" % (title, name), ""]
    write_atomic(os.path.join(root, "report.md"), "\n".join(md))
    page = ["<!doctype html><meta charset='utf-8'><title>floorbench: the depth paper's "
            "experiments</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
            "td,th{border:1px solid #ccc;padding:3px 6px}table{border-collapse:collapse}</style>",
            "<h1>The depth paper's experiments on floorbench data</h1>",
            "<p>%s</p>" % html.escape(md[2]), "<h2>The paper's claims</h2><ul>"]
    page += ["<li><b>%s</b>: %s (%s)</li>" % tuple(html.escape(x) for x in v) for v in verdicts]
    page += ["</ul><h2>Every method on every dataset</h2>", html_table(header, rows),
             "<h2>Rejecting unreliable frames (A2)</h2>", html_table(rej_header, rej_rows)]
    for title, name in figures:
        page.append("<h2>%s</h2><img src='%s' style='max-width:100%%'>" % (html.escape(title), name))
    write_atomic(os.path.join(root, "index.html"), "\n".join(page) + "\n")
    for text, verdict, numbers in verdicts:
        print("%-62s %-14s %s" % (text, verdict, numbers))
    return 0


if __name__ == "__main__":
    sys.exit(main())
