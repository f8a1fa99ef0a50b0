#!/usr/bin/env python3
"""Markdown tables for REPRODUCTION.md from results/<fig>-<N>x<N>/<curve>/seed<k>/scores.csv.

Per curve: runs, epochs, final score (mean, min-max over seeds), the first epoch from which every
test session succeeded (per seed; '-' when the run never got there), first success (per seed),
and the target updates at the end (mean). Usage: scripts/results_table.py results/fig4-5x5 ...
"""
import csv
import os
import sys

CURVE_ORDER = ["shaping", "plain", "adaptive", "static-10000", "static-2500", "static-500",
               "static-100"]


def read_run(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def steady_from(rows):
    """First epoch e such that every test from e to the end succeeded."""
    start = None
    for row in rows:
        if row["test_success"] == "1":
            if start is None:
                start = int(row["epoch"])
        else:
            start = None
    return start


def table(directory):
    curves = [c for c in os.listdir(directory) if os.path.isdir(os.path.join(directory, c))]
    curves.sort(key=lambda c: CURVE_ORDER.index(c) if c in CURVE_ORDER else 99)
    lines = ["| curve | runs | epochs | final score mean (min-max) | steady from epoch (per seed) "
             "| first success (per seed) | target updates (mean) |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for curve in curves:
        seeds = sorted(s for s in os.listdir(os.path.join(directory, curve)) if s.startswith("seed"))
        runs = []
        for seed in seeds:
            path = os.path.join(directory, curve, seed, "scores.csv")
            if os.path.exists(path):
                rows = read_run(path)
                if rows:
                    runs.append(rows)
        if not runs:
            continue
        epochs = min(len(r) for r in runs)
        finals = [int(r[epochs - 1]["score"]) for r in runs]
        steady = [steady_from(r[:epochs]) for r in runs]
        first = [next((int(x["epoch"]) for x in r[:epochs] if x["test_success"] == "1"), None)
                 for r in runs]
        updates = [int(r[epochs - 1]["target_updates"]) for r in runs]
        fmt = lambda v: "-" if v is None else str(v)
        lines.append(f"| {curve} | {len(runs)} | {epochs} | {sum(finals) / len(finals):.1f} "
                     f"({min(finals)}-{max(finals)}) | {', '.join(map(fmt, steady))} | "
                     f"{', '.join(map(fmt, first))} | {sum(updates) / len(updates):.0f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    for d in sys.argv[1:]:
        print(f"### {os.path.basename(d.rstrip('/'))}\n")
        print(table(d))
        print()
