#!/usr/bin/env python3
"""Plots `floorbench noise-profile --out CSV` against Nguyen et al.'s axial noise model.

Usage: python3 tools/plot_noise.py noise.csv out.png   (python3-matplotlib from Debian)
"""
import csv
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("plot_noise.py: error: matplotlib is missing: install Debian's python3-matplotlib "
          "(tools/install-deps.sh) and run with /usr/bin/python3", file=sys.stderr)
    sys.exit(2)


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: plot_noise.py NOISE.csv OUT.png")
    try:
        with open(argv[1], newline="") as f:
            rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_noise.py: error: {argv[1]}: {e}", file=sys.stderr)
        sys.exit(2)
    z = [r["z_m"] for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    ax.plot(z, [1e3 * r["sigma_nguyen_m"] for r in rows], "k-",
            label="Nguyen et al. 2012: 1.2 + 1.9 (z - 0.4)$^2$ mm")
    ax.plot(z, [1e3 * r["sigma_sim_m"] for r in rows], "o", color="tab:blue",
            label="simulated (σd 0.06 px + 1/8 px rounding)")
    ax.plot(z, [1e3 * r["step_m"] for r in rows], "--", color="tab:orange",
            label="quantization step z$^2$/(8 f b)")
    ax.set_xlabel("depth z (m)")
    ax.set_ylabel("axial σ, step (mm)")
    ax.set_title("Kinect v1 depth noise: floorbench's sensor model")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2])


if __name__ == "__main__":
    main(sys.argv)
