#!/usr/bin/env python3
"""Markdown tables for REPRODUCTION.md from results/<fig>-<N>x<N>/<curve>/seed<k>/scores.csv.

Per curve: runs, epochs, final score (mean, min-max over seeds), the first epoch from which every
test session succeeded (per seed; '-' when the run never got there), the first epoch that ends a
window of 10 tests with at least 9 successes (per seed: learning that has become reliable, less
sensitive than the first to one late failure), first success (per seed), the successes among the
last 20 tests (mean), and the target updates at the end (mean). With --every N, also the score
at every N-th epoch (mean, min-max over seeds). Under each table, the compute its runs took: the
seconds column of every epoch summed (one-thread runs, so core-hours), the runs another figure
owns (listed in the folder's reused.txt) counted apart.

Usage: scripts/results_table.py [--every N] results/short/fig4-5x5 ...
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


def reliable_from(rows, window=10, successes=9):
    """Last epoch of the first `window` consecutive tests with at least `successes` successes."""
    hits = [row["test_success"] == "1" for row in rows]
    for end in range(window, len(hits) + 1):
        if sum(hits[end - window:end]) >= successes:
            return int(rows[end - 1]["epoch"])
    return None


def read_seeds(curve_dir):
    """[rows of each seed's scores.csv] of one curve's folder, seeds in order, empty runs left out."""
    runs = []
    for seed in sorted(s for s in os.listdir(curve_dir) if s.startswith("seed")):
        path = os.path.join(curve_dir, seed, "scores.csv")
        if os.path.exists(path):
            rows = read_run(path)
            if rows:
                runs.append(rows)
    return runs


def read_curves(directory):
    """[(curve, [rows of each seed's scores.csv])], the curves in the figures' order."""
    curves = [c for c in os.listdir(directory) if os.path.isdir(os.path.join(directory, c))]
    curves.sort(key=lambda c: CURVE_ORDER.index(c) if c in CURVE_ORDER else 99)
    result = []
    for curve in curves:
        runs = read_seeds(os.path.join(directory, curve))
        if runs:
            result.append((curve, runs))
    return result


def table(directory):
    curves = read_curves(directory)
    # Actor-critic runs have no target network; their scores.csv has the sampled test instead.
    sampled = any("sampled_score" in runs[0][0] for _, runs in curves if runs[0])
    lines = ["| curve | runs | epochs | final score mean (min-max) | steady from epoch (per seed) "
             "| 9 of 10 tests by epoch (per seed) | first success (per seed) | last 20 tests (mean) "
             "| target updates (mean) |" + (" sampled test's score (mean) |" if sampled else ""),
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |" + (" --- |" if sampled else "")]
    fmt = lambda v: "-" if v is None else str(v)
    mean = lambda values, form: "-" if None in values else form.format(sum(values) / len(values))
    for curve, runs in curves:
        epochs = min(len(r) for r in runs)
        finals = [int(r[epochs - 1]["score"]) for r in runs]
        steady = [steady_from(r[:epochs]) for r in runs]
        reliable = [reliable_from(r[:epochs]) for r in runs]
        last = [sum(x["test_success"] == "1" for x in r[max(0, epochs - 20):epochs]) for r in runs]
        first = [next((int(x["epoch"]) for x in r[:epochs] if x["test_success"] == "1"), None)
                 for r in runs]
        column = lambda name: [int(r[epochs - 1][name]) if name in r[epochs - 1] else None
                               for r in runs]
        line = (f"| {curve} | {len(runs)} | {epochs} | {sum(finals) / len(finals):.1f} "
                f"({min(finals)}-{max(finals)}) | {', '.join(map(fmt, steady))} | "
                f"{', '.join(map(fmt, reliable))} | {', '.join(map(fmt, first))} | "
                f"{sum(last) / len(last):.1f} | {mean(column('target_updates'), '{:.0f}')} |")
        if sampled:
            line += f" {mean(column('sampled_score'), '{:.1f}')} |"
        lines.append(line)
    return "\n".join(lines)


def compute_line(directory):
    """The core-hours of the folder's runs, every epoch each has: its own runs', then the reused."""
    reused = set()
    path = os.path.join(directory, "reused.txt")
    if os.path.exists(path):
        with open(path) as f:
            reused = {line.split(" -> ")[0].strip() for line in f if " -> " in line}
    own = [0.0, 0]
    other = [0.0, 0]
    for curve, runs_dir in ((c, os.path.join(directory, c)) for c in os.listdir(directory)):
        if not os.path.isdir(runs_dir):
            continue
        for seed in os.listdir(runs_dir):
            scores = os.path.join(runs_dir, seed, "scores.csv")
            if not seed.startswith("seed") or not os.path.exists(scores):
                continue
            total = own if f"{curve}/{seed}" not in reused else other
            total[0] += sum(float(row["seconds"]) for row in read_run(scores))
            total[1] += 1
    runs = lambda n: f"{n} run" + ("" if n == 1 else "s")
    line = f"compute: {own[0] / 3600:.1f} core-hours in {runs(own[1])}"
    if other[1]:
        line += (f", and {other[0] / 3600:.1f} in {runs(other[1])} reused from another figure "
                 "(counted there)")
    return line


def scores_at(directory, every):
    """Score (successful tests so far) at every `every`-th epoch, mean (min-max) over the seeds that
    reached that epoch, up to the longest run."""
    curves = read_curves(directory)
    if not curves:
        return ""
    longest = max(len(r) for _, runs in curves for r in runs)
    lines = ["| epoch | " + " | ".join(c for c, _ in curves) + " |",
             "| ---: |" + " --- |" * len(curves)]
    for epoch in range(every, longest + 1, every):
        cells = []
        for _, runs in curves:
            v = [int(r[epoch - 1]["score"]) for r in runs if len(r) >= epoch]
            n = f", {len(v)} of {len(runs)} seeds" if v and len(v) < len(runs) else ""
            cells.append(f"{sum(v) / len(v):.1f} ({min(v)}-{max(v)}{n})" if v else "-")
        lines.append(f"| {epoch} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    args = sys.argv[1:]
    every = 0
    if args[:1] == ["--every"]:
        if len(args) < 2 or not args[1].isdigit() or int(args[1]) < 1:
            sys.exit("results_table.py: --every needs a whole number of epochs >= 1")
        every, args = int(args[1]), args[2:]
    if not args:
        sys.exit("usage: scripts/results_table.py [--every N] RESULTS_DIR ...")
    for d in args:
        if not os.path.isdir(d):
            sys.exit(f"results_table.py: {d}: not a directory")
        print(f"### {os.path.relpath(d.rstrip('/'), 'results')}\n")
        print(table(d))
        print()
        print(compute_line(d))
        print()
        at = scores_at(d, every) if every else ""
        if at:
            print(at)
            print()
