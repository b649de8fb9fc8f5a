#!/usr/bin/env python3
"""Runs every benchmark of a build (tests/bench/bench_*) and prints one Markdown table: median and
minimum per benchmark, with the machine. --save keeps the figures; --before adds a saved run's
figures beside them, so one table shows a change's before and after.

  python3 tools/bench_all.py                       # build/bin/bench_*
  python3 tools/bench_all.py --save before.json    # ... and keep the figures
  python3 tools/bench_all.py --before before.json  # after a change: before | after
  python3 tools/bench_all.py --only depth_detectors --filter 'A2|A3'
"""
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile


def fail(message):
    print(f"bench_all: {message}", file=sys.stderr)
    sys.exit(2)


def machine():
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            names = re.findall(r"^model name\s*:\s*(.+)$", f.read(), re.M)
        if names:
            model = names[0].strip()
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} logical cores"


def run(binary, bench_filter):
    """{name: {"median": t, "min": t, "unit": u, "fps": f}} of one benchmark binary."""
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        command = [binary, f"--benchmark_out={out.name}", "--benchmark_out_format=json"]
        if bench_filter:
            command.append(f"--benchmark_filter={bench_filter}")
        done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            fail(f"{binary} exited {done.returncode}: {done.stderr.strip().splitlines()[-1:]}")
        with open(out.name) as f:
            report = json.load(f)
    figures = {}
    for row in report.get("benchmarks", []):
        name = row.get("run_name", row["name"])
        # UseRealTime() benchmarks are timed on the wall clock, the others on the CPU's.
        time = row["real_time"] if name.endswith("/real_time") else row["cpu_time"]
        entry = figures.setdefault(name, {"unit": row["time_unit"]})
        kind = row.get("aggregate_name") if row.get("run_type") == "aggregate" else "single"
        if kind == "single":
            entry.setdefault("median", time)
            entry["min"] = min(entry.get("min", time), time)
        elif kind in ("median", "min"):
            entry[kind] = time
        if kind in ("median", "single") and "fps" in row:
            entry["fps"] = row["fps"]
    return figures


def cell(entry, key):
    if entry is None or key not in entry:
        return "—"
    return f"{entry[key]:.3g} {entry['unit']}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build", help="build folder (default: build)")
    parser.add_argument("--only", action="append", default=[],
                        help="one binary, bench_NAME's NAME (repeatable)")
    parser.add_argument("--filter", help="--benchmark_filter for every binary")
    parser.add_argument("--save", help="write the figures to this JSON file")
    parser.add_argument("--before", help="a file --save wrote: its figures beside these")
    args = parser.parse_args()

    bin_dir = os.path.join(args.build, "bin")
    if not os.path.isdir(bin_dir):
        fail(f"{bin_dir}: no such folder (build first: bash tools/build.sh)")
    names = sorted(f[len("bench_"):] for f in os.listdir(bin_dir) if f.startswith("bench_"))
    if args.only:
        missing = [n for n in args.only if n not in names]
        if missing:
            fail(f"{bin_dir}: no bench_{missing[0]} (have: {', '.join(names)})")
        names = args.only
    if not names:
        fail(f"{bin_dir}: no bench_* binaries (configure with -DFLOORBENCH_BUILD_BENCHMARKS=ON)")
    before = {}
    if args.before:
        try:
            with open(args.before) as f:
                before = json.load(f)["figures"]
        except (OSError, ValueError, KeyError) as e:
            fail(f"{args.before}: not a file bench_all.py --save wrote ({e})")

    figures = {}
    for n in names:
        print(f"bench_all: bench_{n} ...", file=sys.stderr, flush=True)
        for name, entry in run(os.path.join(bin_dir, "bench_" + n), args.filter).items():
            # "BM_X/40/repeats:5/real_time" reads "BM_X/40 (wall)" and keys stay when repeats change.
            label = re.sub(r"/repeats:\d+", "", name).replace("/real_time", " (wall)")
            figures[f"{n}: {label}"] = entry

    print(f"Machine: {machine()}; one core unless the benchmark says otherwise.\n")
    if before:
        print("| benchmark | before median | before min | median | min | fps |")
        print("|---|---|---|---|---|---|")
    else:
        print("| benchmark | median | min | fps |")
        print("|---|---|---|---|")
    for name, entry in figures.items():
        fps = f"{entry['fps']:.1f}" if "fps" in entry else ""
        old = before.get(name)
        columns = [cell(old, "median"), cell(old, "min")] if before else []
        columns += [cell(entry, "median"), cell(entry, "min"), fps]
        print(f"| {name} | " + " | ".join(columns) + " |")
    if args.save:
        temp = args.save + ".tmp"
        with open(temp, "w") as f:
            json.dump({"machine": machine(), "figures": figures}, f, indent=1)
        os.replace(temp, args.save)


if __name__ == "__main__":
    main()
