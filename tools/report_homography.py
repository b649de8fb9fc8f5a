#!/usr/bin/env python3
"""Draws the report of `floorbench experiment homography` from what it wrote into OUT.

Reads OUT/experiment.json and each run's metrics.json and per_pair.csv; writes
OUT/fig_motion_error.png (yaw and forward errors over each drive), OUT/fig_iterations.png
(samples drawn per pair), and OUT/report.md (the table and the verdict on the paper's claim).
Usage: report_homography.py OUT
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SEARCH_TITLES = {
    "2pt": "2-point constrained (ours)",
    "paper": "paper's constrained search",
    "unconstrained": "dominant homography (RANSAC)",
    "usac": "dominant homography (MAGSAC++)",
}
COLOURS = {"2pt": "tab:green", "paper": "tab:blue", "unconstrained": "tab:red", "usac": "tab:orange"}


def load(out):
    with open(os.path.join(out, "experiment.json")) as f:
        experiment = json.load(f)
    runs = []
    for run in experiment["runs"]:
        folder = os.path.join(out, run["report"])
        with open(os.path.join(folder, "metrics.json")) as f:
            metrics = json.load(f)
        with open(os.path.join(folder, "per_pair.csv")) as f:
            rows = list(csv.DictReader(f))
        runs.append(dict(run, metrics=metrics, rows=rows))
    return experiment, runs


def number(row, key):
    try:
        return float(row[key])
    except (KeyError, ValueError):
        return float("nan")


def plot_motion(runs, recipes, path):
    fig, axes = plt.subplots(2, len(recipes), figsize=(5 * len(recipes), 6.5), squeeze=False)
    for col, recipe in enumerate(recipes):
        for run in (r for r in runs if r["recipe"] == recipe):
            ok = [row for row in run["rows"] if row["status"] == "ok"]
            x = [int(row["first"]) for row in ok]
            s = run["search"]
            axes[0][col].plot(x, [number(row, "yaw_err") for row in ok], ".-", ms=3, lw=0.8,
                              color=COLOURS.get(s), label=s)
            axes[1][col].plot(x, [number(row, "fwd_err") for row in ok], ".-", ms=3, lw=0.8,
                              color=COLOURS.get(s), label=s)
        axes[0][col].set_title(recipe)
        axes[0][col].set_ylabel("|Δ yaw| (deg)")
        axes[1][col].set_ylabel("|Δ forward| / height")
        axes[1][col].set_xlabel("first frame of the pair")
        for ax in (axes[0][col], axes[1][col]):
            ax.set_yscale("symlog", linthresh=1e-3)
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.suptitle("Motion error over each drive (pairs with a model)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_iterations(runs, recipes, path):
    searches = [s for s in SEARCH_TITLES if any(r["search"] == s for r in runs)]
    fig, ax = plt.subplots(figsize=(8, 4))
    width = 0.8 / max(1, len(searches))
    for i, s in enumerate(searches):
        values = []
        for recipe in recipes:
            m = next((r["metrics"] for r in runs if r["recipe"] == recipe and r["search"] == s), {})
            values.append(m.get("iterations_median", float("nan")))
        ax.bar([k + i * width for k in range(len(recipes))], values, width, label=s,
               color=COLOURS.get(s))
    ax.set_xticks([k + 0.4 - width / 2 for k in range(len(recipes))], recipes)
    ax.set_yscale("log")
    ax.set_ylabel("samples drawn per pair (median)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fmt(x, digits=3):
    return "–" if x is None or x != x else f"{x:.{digits}f}"


def verdict(runs):
    trap = [r for r in runs if r["recipe"] == "mono_virtual_plane"] or runs
    rate = {r["search"]: r["metrics"].get("virtual_plane_rate") for r in trap}
    mixed = {r["search"]: r["metrics"].get("mixed_plane_rate") for r in trap}
    constrained = [rate.get(s) for s in ("2pt", "paper") if rate.get(s) is not None]
    direct = [rate.get(s) for s in ("unconstrained", "usac") if rate.get(s) is not None]
    if not constrained or not direct:
        return "Not enough runs for a verdict."
    worst_constrained, best_direct = max(constrained), min(direct)
    text = (f"On `{trap[0]['recipe']}` the constrained searches win a virtual plane in "
            f"{', '.join(f'{s} {fmt(rate[s])}' for s in ('2pt', 'paper') if s in rate)} of the pairs, "
            f"the direct searches in "
            f"{', '.join(f'{s} {fmt(rate[s])}' for s in ('unconstrained', 'usac') if s in rate)}. ")
    text += ("Mixed planes (more than a tenth of the inliers off the floor): "
             f"{', '.join(f'{s} {fmt(mixed[s])}' for s in SEARCH_TITLES if mixed.get(s) is not None)}. ")
    if worst_constrained <= 0.1 and best_direct >= worst_constrained + 0.2:
        return text + "**The paper's claim holds**: the eq. 9 constraint avoids virtual planes."
    if worst_constrained < best_direct:
        return text + ("**The claim holds in part**: the constraint lowers the virtual-plane rate "
                       "but does not remove it.")
    return text + "**The claim does not hold here**: the constraint does not avoid virtual planes."


def main(out):
    experiment, runs = load(out)
    recipes = []
    for r in runs:
        if r["recipe"] not in recipes:
            recipes.append(r["recipe"])
    plot_motion(runs, recipes, os.path.join(out, "fig_motion_error.png"))
    plot_iterations(runs, recipes, os.path.join(out, "fig_iterations.png"))
    r1 = experiment.get("r1", {})
    lines = [
        "# Monocular ground detection: constrained against direct search (Zhou & Li, Fig. 3)",
        "",
        f"{len(recipes)} recipes, {experiment.get('seconds', 0):.0f} s. R1 from the "
        f"`mono_checkerboard` image by `calibrate-r1`: pitch {fmt(r1.get('pitch_deg'))}° "
        f"(truth {fmt(r1.get('true_pitch_deg'))}°), roll {fmt(r1.get('roll_deg'))}° "
        f"(truth {fmt(r1.get('true_roll_deg'))}°), height {fmt(r1.get('height_m'), 4)} m "
        f"(truth {fmt(r1.get('true_height_m'), 4)} m).",
        "",
        "Features are scored where they are decidable: floor, or off it by at least "
        "2 px of true parallax (docs/monocular.md). A virtual-plane win is a pair whose model's "
        "inliers are mostly not floor, or whose motion is off by more than the bounds in each "
        "metrics.json.",
        "",
        "| recipe | search | pairs | failed | precision | recall | F1 | virtual-plane rate | "
        "mixed-plane rate | yaw err median / p90 (deg) | fwd/h err median / p90 | mask IoU | "
        "ms/pair | samples |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        m = r["metrics"]
        lines.append(
            f"| {r['recipe']} | {r['search']} | {m.get('pairs', 0)} | {m.get('failed_pairs', 0)} | "
            f"{fmt(m.get('precision'))} | {fmt(m.get('recall'))} | {fmt(m.get('f1'))} | "
            f"{fmt(m.get('virtual_plane_rate'))} | {fmt(m.get('mixed_plane_rate'))} | "
            f"{fmt(m.get('yaw_error_deg_median'))} / "
            f"{fmt(m.get('yaw_error_deg_p90'))} | {fmt(m.get('forward_error_median'), 4)} / "
            f"{fmt(m.get('forward_error_p90'), 4)} | {fmt(m.get('mask_iou'))} | "
            f"{fmt(m.get('ms_per_pair_mean'), 1)} | {fmt(m.get('iterations_median'), 0)} |")
    lines += ["", "## Verdict", "", verdict(runs), ""]
    lines += ["## Figures", ""]
    for recipe in recipes:
        name = f"fig3_{recipe}_overlays.jpg"
        if os.path.exists(os.path.join(out, name)):
            lines.append(f"![{recipe}: 2pt, paper / unconstrained, usac]({name})")
            lines.append("")
            lines.append(f"{recipe}: the pair where the dominant homography strays furthest; "
                         "2pt and paper above, unconstrained and usac below. Crosses: green floor "
                         "called floor, red non-floor called floor, orange floor missed, blue "
                         "non-floor rejected, grey undecidable; the tint is the dense mask.")
            lines.append("")
    lines += ["![motion error](fig_motion_error.png)", "", "![samples](fig_iterations.png)", ""]
    tmp = os.path.join(out, ".report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(lines))
    os.replace(tmp, os.path.join(out, "report.md"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
