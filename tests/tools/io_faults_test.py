#!/usr/bin/env python3
"""Every I/O failure of a command tried in turn, as SQLite's test suite does.

The file layer (runtime/host/io_faults.h) numbers each open, read, write, fsync, close and rename of
a run. A reference run logs them (RLS_IO_LOG); then, for every N, the same command runs again with
operation N failed (RLS_IO_FAULT=N:EIO, and N:ENOSPC where N is a write: a write that fails with
ENOSPC first takes half its bytes, like a full disk) or the process killed at it (N:KILL). Each
failure must end with exit 1 and one line on stderr naming the file (a kill: signal 9), leave every
file finished before N exactly as it was and no file half written under a final name (a kill may
leave a .tmp, a failure may not), and the command run again (train: --resume) must then end with
the reference's bytes.

usage: io_faults_test.py MODE RLSHAPE_SIM RLSHAPE_EXPORT DIR
  MODE: train-eio-1, train-eio-2 (the odd and the even N of a fresh run), train-enospc,
        train-kill, train-resume (a resumed run's operations, EIO), record, export, collect
"""

import os
import re
import shutil
import subprocess
import sys

TRAIN = ["--grid", "3", "--steps-per-epoch", "100", "--replay-start", "50",
         "--replay-capacity", "200", "--test-steps", "20", "--p-epochs", "5",
         "--demo-episodes", "2", "--epochs", "2", "--quiet"]

failures = []
tried = []
RECOVERIES = [0]


def fail(label, message):
    failures.append(f"{label}: {message}")
    print(f"FAIL {label}: {message}", file=sys.stderr)


def run(args, fault=None, log=None, cwd=None):
    env = {k: v for k, v in os.environ.items() if k not in ("RLS_IO_FAULT", "RLS_IO_LOG")}
    if fault:
        env["RLS_IO_FAULT"] = fault
    if log:
        env["RLS_IO_LOG"] = log
    p = subprocess.run(args, env=env, cwd=cwd, capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def read_log(path):
    ops = []
    with open(path) as f:
        for line in f:
            n, op, rest = line.rstrip("\n").split(" ", 2)
            ops.append((int(n), op, rest.split(" <- ")[0]))
    for i, (n, _, _) in enumerate(ops):
        assert n == i + 1, f"{path}: line {i + 1} numbers operation {n}"
    return ops


def final_name(path):
    base = os.path.basename(path)
    return base[:-4] if base.endswith(".tmp") else base


def contents(d):
    """The regular files in d (the lock aside) and their bytes."""
    out = {}
    for name in sorted(os.listdir(d)) if os.path.isdir(d) else []:
        p = os.path.join(d, name)
        if name != "lock" and os.path.isfile(p):
            with open(p, "rb") as f:
                out[name] = f.read()
    return out


def scores_lines(data):
    """scores.csv's whole lines without the wall-clock seconds, and the torn tail if any."""
    text = data.decode()
    whole, _, tail = text.rpartition("\n")
    lines = [",".join(line.split(",")[:8]) for line in whole.split("\n")] if whole else []
    return lines, tail


def check_error_line(label, code, err, name, expect_code=1):
    lines = err.strip().splitlines()
    if code != expect_code:
        fail(label, f"exit {code}, expected {expect_code}; stderr: {err.strip()!r}")
    elif len(lines) != 1:
        fail(label, f"expected one line on stderr, got {len(lines)}: {err.strip()!r}")
    elif name not in lines[0]:
        fail(label, f"the error does not name {name}: {lines[0]!r}")


def no_temporaries(label, d, earlier=()):
    """No .tmp but those in `earlier` (a killed run's, there before this one started)."""
    names = os.listdir(d) if os.path.isdir(d) else []
    left = [n for n in names if n.endswith(".tmp") and n not in earlier]
    if left:
        fail(label, f"temporary file(s) left behind: {left}")


# ---------------------------------------------------------------------------------------------
# train


class TrainReference:
    """A fresh 2-epoch run's operations and files, and the files after its first checkpoint."""

    def __init__(self, sim, root):
        self.sim = sim
        self.root = root
        d = os.path.join(root, "reference")
        shutil.rmtree(d, ignore_errors=True)
        code, _, err = run([sim, "train", *TRAIN, "--out", d], log=d + ".log")
        assert code == 0, f"reference run failed ({code}): {err}"
        self.ops = read_log(d + ".log")
        self.files = contents(d)
        self.scores = scores_lines(self.files["scores.csv"])[0]
        assert len(self.scores) == 3, self.scores
        # The state right after the first checkpoint's rename: a run killed at the next operation.
        renames = [n for n, op, p in self.ops if op == "rename" and final_name(p) == "checkpoint"]
        assert len(renames) == 2, renames
        self.checkpoint_renames = renames
        d1 = os.path.join(root, "after-epoch-1")
        shutil.rmtree(d1, ignore_errors=True)
        code, _, err = run([sim, "train", *TRAIN, "--out", d1], fault=f"{renames[0] + 1}:KILL")
        assert code == -9, f"the run to be killed after epoch 1 ended {code}: {err}"
        self.checkpoint_1 = contents(d1)["checkpoint"]
        self.recovered = set()
        self.recoveries = 0

    def expected(self, ops, n, start=None):
        """What each final file must hold when operation n of `ops` failed or was killed:
        name -> bytes, or for scores.csv the number of whole lines. `start` is the run's files
        before it began (a resumed run's), or None for a fresh run."""
        files = dict(start or {})
        for name in list(files):
            if name.endswith(".tmp"):
                del files[name]
        lines = len(scores_lines(files["scores.csv"])[0]) if "scores.csv" in files else None
        checkpoints = 0
        if start and "checkpoint" in start:
            checkpoints = 1 if start["checkpoint"] == self.checkpoint_1 else 2
        for i, op, path in ops[: n - 1]:
            name = final_name(path)
            if op == "open" and name == "scores.csv":
                if start is None:
                    lines = 0
            elif op == "write" and name == "scores.csv":
                lines += 1
            elif op == "rename" and name == "scores.csv":
                lines = 1 + checkpoints  # the rows of the checkpoint's epochs
            elif op == "rename" and name == "checkpoint":
                checkpoints += 1
                files["checkpoint"] = self.checkpoint_1 if checkpoints == 1 else self.files[name]
            elif op == "rename":
                files[name] = self.files[name]
        if lines is not None:
            files["scores.csv"] = lines
        return files

    def check_state(self, label, d, expected, torn_allowed, kill, earlier):
        got = contents(d)
        names = sorted(n for n in got if not (n.endswith(".tmp") and (kill or n in earlier)))
        if names != sorted(expected):
            fail(label, f"files {names}, expected {sorted(expected)}")
            return
        for name, want in expected.items():
            if name == "scores.csv":
                lines, tail = scores_lines(got[name])
                if lines != self.scores[:want]:
                    fail(label, f"scores.csv rows {lines}, expected {self.scores[:want]}")
                elif tail and not (torn_allowed and want < len(self.scores)
                                   and self.scores[want].startswith(",".join(tail.split(",")[:8]))):
                    fail(label, f"scores.csv ends in a torn line {tail!r}")
            elif name == "summary.json":
                pass  # its wall-clock times differ from run to run; present or not is checked
            elif got[name] != want:
                fail(label, f"{name} differs from the copy taken before the failure")

    def state_key(self, d):
        """What a recovery from d can depend on: which files (temporaries by name: they are never
        read), the bytes of args and the checkpoint, scores.csv's rows but for the seconds."""
        key = []
        for name, data in sorted(contents(d).items()):
            if name == "scores.csv":
                key.append((name, tuple(scores_lines(data)[0]), scores_lines(data)[1]))
            elif name in ("args", "checkpoint"):
                key.append((name, hash(data)))
            else:
                key.append((name,))
        return tuple(key)

    def recover(self, label, d):
        """The run finished after the failure: --resume from its checkpoint (or, if it had none
        yet, --resume-or-start as a requeued task does) must end with the reference's files. A
        state already recovered from once (many failures leave the same files) is not run again:
        each failure is still run and its files checked, only the identical second half is not."""
        key = self.state_key(d)
        if key in self.recovered:
            return
        self.recovered.add(key)
        if os.path.exists(os.path.join(d, "checkpoint")):
            args = [self.sim, "train", "--out", d, "--resume", "--quiet"]
        else:
            args = [self.sim, "train", *TRAIN, "--out", d, "--resume-or-start"]
        code, _, err = run(args)
        if code != 0:
            fail(label, f"recovery {' '.join(args[1:])} exited {code}: {err.strip()!r}")
            return
        self.check_finished(label, d)
        self.recoveries += 1

    def check_finished(self, label, d):
        got = contents(d)
        no_temporaries(label + " (recovered)", d)
        for name in ("args", "checkpoint"):
            if got.get(name) != self.files[name]:
                fail(label, f"after recovery {name} differs from the run that never failed")
        if scores_lines(got.get("scores.csv", b""))[0] != self.scores:
            fail(label, "after recovery scores.csv differs from the run that never failed")
        if b'"epochs_completed": 2' not in got.get("summary.json", b""):
            fail(label, "after recovery summary.json does not report 2 epochs")


def train_fault(ref, ops, n, fault, base=None):
    op, path = ops[n - 1][1], ops[n - 1][2]
    label = f"train {'resumed ' if base else ''}{n}:{fault} ({op} {os.path.basename(path)})"
    d = os.path.join(ref.root, "trial")
    shutil.rmtree(d, ignore_errors=True)
    start = None
    if base:
        shutil.copytree(base, d)
        start = contents(d)
        args = [ref.sim, "train", "--out", d, "--resume", "--quiet"]
    else:
        args = [ref.sim, "train", *TRAIN, "--out", d]
    code, _, err = run(args, fault=f"{n}:{fault}")
    kill = fault == "KILL"
    if kill:
        if code != -9:
            fail(label, f"exit {code}, expected death by SIGKILL; stderr {err.strip()!r}")
    else:
        check_error_line(label, code, err, final_name(path))
        no_temporaries(label, d, earlier=start or ())
    expected = ref.expected(ops, n, start)
    ref.check_state(label, d, expected, torn_allowed=fault == "ENOSPC" and op == "write", kill=kill,
                    earlier=start or ())
    ref.recover(label, d)
    tried.append(label)


def train_mode(mode, sim, root):
    ref = TrainReference(sim, root)
    ops = ref.ops
    if mode in ("train-eio-1", "train-eio-2"):
        first = 1 if mode == "train-eio-1" else 2
        for n in range(first, len(ops) + 1, 2):
            train_fault(ref, ops, n, "EIO")
    elif mode == "train-enospc":
        # Every write to scores.csv (appended in place: a torn row stays in the file), and the
        # first and last write of each atomic file (a torn write to a .tmp is removed with it, as
        # after EIO, which train-eio tries at every write).
        points = set()
        for n, op, p in ops:
            if op == "write" and final_name(p) == "scores.csv":
                points.add(n)
        writes = [(n, p) for n, op, p in ops if op == "write" and final_name(p) != "scores.csv"]
        for i, (n, p) in enumerate(writes):
            first = i == 0 or writes[i - 1] != (n - 1, p)
            last = i + 1 == len(writes) or writes[i + 1] != (n + 1, p)
            if first or last:
                points.add(n)
        for n in sorted(points):
            train_fault(ref, ops, n, "ENOSPC")
    elif mode == "train-kill":
        # During each checkpoint write: at its open, its first, middle and last write, its fsync,
        # its close (after the fsync), its rename, and the operation after the rename; and during
        # the args, before any checkpoint exists.
        points = set()
        for rename in ref.checkpoint_renames:
            opened = max(n for n, op, p in ops[:rename]
                         if op == "open" and final_name(p) == "checkpoint")
            writes = [n for n in range(opened + 1, rename) if ops[n - 1][1] == "write"]
            points |= {opened, writes[0], writes[len(writes) // 2], writes[-1],
                       rename - 2, rename - 1, rename, rename + 1}
        points |= {n for n, op, p in ops if final_name(p) == "args" and op in ("write", "rename")}
        for n in sorted(points):
            train_fault(ref, ops, n, "KILL")
    elif mode == "train-resume":
        # A run killed while writing its second checkpoint (scores.csv a row ahead of the
        # checkpoint, a checkpoint.tmp left), resumed with each of the resumed run's operations
        # failed in turn.
        base = os.path.join(root, "killed-in-epoch-2")
        shutil.rmtree(base, ignore_errors=True)
        middle = ref.checkpoint_renames[1] - 4
        code, _, _ = run([sim, "train", *TRAIN, "--out", base], fault=f"{middle}:KILL")
        assert code == -9, code
        probe = os.path.join(root, "resume-probe")
        shutil.rmtree(probe, ignore_errors=True)
        shutil.copytree(base, probe)
        code, _, err = run([sim, "train", "--out", probe, "--resume", "--quiet"],
                           log=probe + ".log")
        assert code == 0, err
        # The resume of the untouched base, checked once: failures that leave the base as it was
        # need no recovery of their own.
        ref.recovered.add(ref.state_key(base))
        ref.check_finished("resuming the killed run", probe)
        resumed = read_log(probe + ".log")
        kinds = {op for _, op, _ in resumed}
        assert {"read", "rename", "write"} <= kinds, kinds
        # Every operation but the middle writes of the checkpoint, which the fresh runs' modes
        # try at every N (here the first and last stand for them).
        ckpt_writes = [n for n, op, p in resumed if op == "write" and final_name(p) == "checkpoint"]
        for n in range(1, len(resumed) + 1):
            if n in ckpt_writes[1:-1]:
                continue
            train_fault(ref, resumed, n, "EIO", base=base)
        ops = resumed
    RECOVERIES[0] = ref.recoveries
    return len(ops)


# ---------------------------------------------------------------------------------------------
# record, export, collect: one command, its outputs all or nothing


def record_mode(sim, root):
    ref = os.path.join(root, "reference")
    shutil.rmtree(ref, ignore_errors=True)
    cmd = [sim, "record", "--grid", "3", "--episodes", "2", "--out"]
    code, _, err = run(cmd + [ref], log=ref + ".log")
    assert code == 0, err
    ops = read_log(ref + ".log")
    want = contents(ref)
    assert sorted(want) == ["actions.npy", "episode_starts.npy", "frames.npy"], sorted(want)
    for n, op, path in ops:
        for fault in ["EIO"] + (["ENOSPC"] if op == "write" else []):
            label = f"record {n}:{fault} ({op} {os.path.basename(path)})"
            d = os.path.join(root, "trial")
            shutil.rmtree(d, ignore_errors=True)
            os.makedirs(d)
            with open(os.path.join(d, "keep.txt"), "w") as f:
                f.write("a file that was there before\n")
            code, _, err = run(cmd + [d], fault=f"{n}:{fault}")
            check_error_line(label, code, err, final_name(path))
            no_temporaries(label, d)
            got = contents(d)
            # A folder with some of the three files is no demonstration set (or, without
            # episode_starts.npy, one that lost its episodes), and record refuses to write over
            # any of them: all or none.
            if sorted(got) != ["keep.txt"] or got["keep.txt"] != b"a file that was there before\n":
                fail(label, f"left {sorted(got)}, expected only keep.txt as it was")
            code, _, err = run(cmd + [d])
            got = contents(d)
            if code != 0 or any(got.get(k) != v for k, v in want.items()):
                fail(label, f"recording again: exit {code}, {err.strip()!r}, or different bytes")
            tried.append(label)
    return len(ops)


def export_mode(sim, export, root):
    run_dir = os.path.join(root, "run")
    shutil.rmtree(run_dir, ignore_errors=True)
    code, _, err = run([sim, "train", *TRAIN[:-3], "--epochs", "1", "--quiet", "--out", run_dir])
    assert code == 0, err
    total = 0
    for net in ("q", "p"):
        os.makedirs(os.path.join(root, "reference"), exist_ok=True)
        ref = os.path.join(root, "reference", f"{net}.rlsw")
        code, _, err = run([export, "--from", run_dir, "--net", net, "--out", ref],
                           log=ref + ".log")
        assert code == 0, err
        with open(ref, "rb") as f:
            want = f.read()
        ops = read_log(ref + ".log")
        total += len(ops)
        old = b"an earlier export, to be kept if this one fails\n"
        for n, op, path in ops:
            # The reads of the checkpoint are the same for P as for Q: tried once, for Q.
            reading = final_name(path) == "checkpoint"
            if net == "p" and reading:
                continue
            for fault in ["EIO"] + (["ENOSPC"] if op == "write" else []):
                label = f"export --net {net} {n}:{fault} ({op} {os.path.basename(path)})"
                d = os.path.join(root, "trial")
                shutil.rmtree(d, ignore_errors=True)
                os.makedirs(d)
                out = os.path.join(d, f"{net}.rlsw")
                with open(out, "wb") as f:
                    f.write(old)
                args = [export, "--from", run_dir, "--net", net, "--out", out]
                code, _, err = run(args, fault=f"{n}:{fault}")
                check_error_line(label, code, err, final_name(path))
                no_temporaries(label, d)
                if contents(d) != {f"{net}.rlsw": old}:
                    fail(label, f"{net}.rlsw is not the earlier file, or other files were left")
                tried.append(label)
                if reading:
                    continue  # nothing was written: exporting again would prove nothing more
                code, _, err = run(args)
                if code != 0 or contents(d).get(f"{net}.rlsw") != want:
                    fail(label, f"exporting again: exit {code}, {err.strip()!r}, or other bytes")
    return total


def collect_mode(sim, root):
    exp = os.path.join(root, "fig4")
    shutil.rmtree(exp, ignore_errors=True)
    code, _, err = run([sim, "experiment", "fig4", "--grid", "3", "--seeds", "1", "--epochs", "1",
                        "--steps-per-epoch", "100", "--replay-start", "50", "--replay-capacity",
                        "200", "--test-steps", "20", "--jobs", "2", "--out", exp])
    assert code == 0, err
    code, _, err = run([sim, "experiment", "collect", exp], log=exp + ".log")
    assert code == 0, err
    ops = read_log(exp + ".log")
    outputs = ("fig4.csv", "fig4.svg")
    want = {name: contents(exp)[name] for name in outputs}
    old = {name: f"an earlier {name}\n".encode() for name in outputs}
    for n, op, path in ops:
        for fault in ["EIO"] + (["ENOSPC"] if op == "write" else []):
            label = f"collect {n}:{fault} ({op} {os.path.basename(path)})"
            for name in outputs:
                with open(os.path.join(exp, name), "wb") as f:
                    f.write(old[name])
            code, _, err = run([sim, "experiment", "collect", exp], fault=f"{n}:{fault}")
            check_error_line(label, code, err, final_name(path))
            no_temporaries(label, exp)
            got = contents(exp)
            for name in outputs:
                committed = any(op2 == "rename" and final_name(p2) == name
                                for _, op2, p2 in ops[: n - 1])
                if got.get(name) != (want[name] if committed else old[name]):
                    fail(label, f"{name} is neither the earlier file nor, once renamed, the new")
            code, _, err = run([sim, "experiment", "collect", exp])
            got = contents(exp)
            if code != 0 or any(got.get(k) != v for k, v in want.items()):
                fail(label, f"collecting again: exit {code}, {err.strip()!r}, or other bytes")
            tried.append(label)
    return len(ops)


def main():
    mode, sim, export, root = sys.argv[1:5]
    os.makedirs(root, exist_ok=True)
    root = os.path.join(root, mode)
    shutil.rmtree(root, ignore_errors=True)
    os.makedirs(root)
    if mode.startswith("train-"):
        count = train_mode(mode, sim, root)
    elif mode == "record":
        count = record_mode(sim, root)
    elif mode == "export":
        count = export_mode(sim, export, root)
    elif mode == "collect":
        count = collect_mode(sim, root)
    else:
        sys.exit(f"unknown mode {mode}")
    if not tried:
        fail(mode, "no fault point was tried")
    print(f"{mode}: {len(tried)} fault points tried on {count} operations, "
          f"{len(failures)} failed")
    if mode.startswith("train-"):
        print(f"  ({RECOVERIES[0]} distinct states recovered from)")
    for label in tried:
        print("  " + label)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
