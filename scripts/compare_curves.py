#!/usr/bin/env python3
"""The measures behind REPRODUCTION.md's verdicts: curve A against curve B, of one results folder
or of two figures.

For every seed of both curves, read at the last epoch all of them reached: the score, the first
success, the first window of 10 tests with 9 successes, and the successes among the last 20
tests. For each measure, the pairs (a seed of A, a seed of B) in which A is better (a tie counts
one half; a run that never got there is worse than any that did, and ties with another that never
did) and the exact one-sided p of that count (Mann-Whitney U) under no difference between the
curves: the share of all splits of the pooled runs into groups of A's and B's sizes whose count
is at least as high. Three seeds against three, all of A better, is 9 of 9 pairs and p = 1/20.
Then the ratios the verdicts quote: B's first success over A's (means), the epochs A gains on
every pair, and A's score over B's at that epoch.

Usage: scripts/compare_curves.py [--at EPOCH] CURVE_A CURVE_B RESULTS_DIR ...
       scripts/compare_curves.py [--at EPOCH] --curves CURVE_DIR_A CURVE_DIR_B
  --at EPOCH reads every run at that epoch instead (to compare grids at the same epoch)
  --curves compares two curves of different figures, each a folder of seed<k> runs
e.g.
  scripts/compare_curves.py shaping plain results/paper/fig4-15x15 results/paper/fig4-30x30
  scripts/compare_curves.py --curves results/paper/fig6-30x30/plain results/paper/fig4-30x30/plain
"""
import itertools
import os
import sys

from results_table import read_curves, read_seeds, reliable_from


def first_success(rows):
    return next((int(r["epoch"]) for r in rows if r["test_success"] == "1"), None)


# name, value of a run read to `epochs`, whether a higher value is better
MEASURES = [
    ("score at epoch {e}", lambda rows: int(rows[-1]["score"]), True),
    ("first success (epoch)", first_success, False),
    ("9 of 10 tests by epoch", reliable_from, False),
    ("successes in the last 20 tests", lambda rows: sum(r["test_success"] == "1" for r in rows[-20:]),
     True),
]


def better(a, b, higher):
    """1 if a is better than b, 0.5 on a tie, else 0; None (never got there) is the worst."""
    if a == b:
        return 0.5
    if a is None or b is None:
        return 1.0 if b is None else 0.0
    return 1.0 if (a > b) == higher else 0.0


def pairs_better(group_a, group_b, higher):
    return sum(better(a, b, higher) for a in group_a for b in group_b)


def one_sided_p(group_a, group_b, higher):
    """Exact P(U >= observed U) over every split of the pooled values into the two group sizes."""
    observed = pairs_better(group_a, group_b, higher)
    pooled = group_a + group_b
    splits = at_least = 0
    for chosen in itertools.combinations(range(len(pooled)), len(group_a)):
        a = [pooled[i] for i in chosen]
        b = [pooled[i] for i in range(len(pooled)) if i not in chosen]
        splits += 1
        at_least += pairs_better(a, b, higher) >= observed
    return at_least / splits


def fmt(value):
    return "-" if value is None else str(value)


def compare_in(directory, name_a, name_b, at):
    """Two curves of one results folder."""
    curves = dict(read_curves(directory))
    for name in (name_a, name_b):
        if name not in curves:
            sys.exit(f"compare_curves.py: {directory}: no curve '{name}' (has: "
                     f"{', '.join(curves) or 'none'})")
    return compare(os.path.relpath(directory.rstrip('/'), 'results') + ": ", directory, name_a,
                   curves[name_a], name_b, curves[name_b], at)


def compare_dirs(dir_a, dir_b, at):
    """Two curve folders, of any figures."""
    runs = []
    for d in (dir_a, dir_b):
        runs.append(read_seeds(d))
        if not runs[-1]:
            sys.exit(f"compare_curves.py: {d}: no seed<k>/scores.csv with an epoch")
    # <figure>-<grid>/<curve>: the folder's last two parts
    name_a, name_b = ("/".join(os.path.normpath(d).split(os.sep)[-2:]) for d in (dir_a, dir_b))
    return compare("", dir_a, name_a, runs[0], name_b, runs[1], at)


def compare(title, where, name_a, runs_a, name_b, runs_b, at):
    epochs = min(len(r) for r in runs_a + runs_b)
    if at:
        if at > epochs:
            sys.exit(f"compare_curves.py: {where}: --at {at} is past epoch {epochs}, the "
                     "last one every run reached")
        epochs = at
    lines = [f"### {title}{name_a} against {name_b}, at epoch {epochs} ({len(runs_a)} and "
             f"{len(runs_b)} seeds)", "",
             f"| measure | {name_a} (per seed) | {name_b} (per seed) | pairs {name_a} better "
             f"| one-sided p |", "| --- | --- | --- | --- | --- |"]
    values = {}
    for label, measure, higher in MEASURES:
        a = [measure(r[:epochs]) for r in runs_a]
        b = [measure(r[:epochs]) for r in runs_b]
        values[label] = (a, b)
        count = pairs_better(a, b, higher)
        lines.append(f"| {label.format(e=epochs)} | {', '.join(map(fmt, a))} | "
                     f"{', '.join(map(fmt, b))} | {count:g} of {len(a) * len(b)} | "
                     f"{one_sided_p(a, b, higher):.3f} |")
    lines.append("")
    a, b = values["first success (epoch)"]
    if None in a or None in b:
        never = sum(v is None for v in a + b)
        lines.append(f"- first success: {never} run(s) never succeeded by epoch {epochs}, so no "
                     "ratio")
    else:
        mean_a, mean_b = sum(a) / len(a), sum(b) / len(b)
        lines.append(f"- first success, {name_b} over {name_a} (means): {mean_b / mean_a:.1f}x "
                     f"({mean_b:.0f} against {mean_a:.0f}); {name_a} sooner by "
                     f"{min(b) - max(a)} to {max(b) - min(a)} epochs over every pair")
    a, b = values["score at epoch {e}"]
    mean_a, mean_b = sum(a) / len(a), sum(b) / len(b)
    ratio = f"{mean_a / mean_b:.1f}x" if mean_b else f"no ratio ({name_b} has no success)"
    lines.append(f"- score at epoch {epochs}, {name_a} over {name_b} (means): {ratio}, "
                 f"{mean_a:.1f} against {mean_b:.1f} ({mean_a - mean_b:+.1f} successes)")
    return "\n".join(lines)


if __name__ == "__main__":
    args = sys.argv[1:]
    at = 0
    if args[:1] == ["--at"]:
        if len(args) < 2 or not args[1].isdigit() or int(args[1]) < 1:
            sys.exit("compare_curves.py: --at needs an epoch, a whole number >= 1")
        at, args = int(args[1]), args[2:]
    usage = ("usage: scripts/compare_curves.py [--at EPOCH] CURVE_A CURVE_B RESULTS_DIR ...\n"
             "       scripts/compare_curves.py [--at EPOCH] --curves CURVE_DIR_A CURVE_DIR_B")
    by_dirs = args[:1] == ["--curves"]
    if by_dirs:
        args = args[1:]
    if (by_dirs and len(args) != 2) or (not by_dirs and len(args) < 3):
        sys.exit(usage)
    dirs = args if by_dirs else args[2:]
    for d in dirs:
        if not os.path.isdir(d):
            sys.exit(f"compare_curves.py: {d}: not a directory")
    if by_dirs:
        print(compare_dirs(args[0], args[1], at))
    else:
        print("\n\n".join(compare_in(d, args[0], args[1], at) for d in dirs))
