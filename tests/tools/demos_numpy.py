#!/usr/bin/env python3
"""NumPy's side of the demonstration-folder tests (tests/tools/demos_numpy_test.sh).

  check-record DIR PGM_DIR   np.load reads `rlshape-sim record`'s files back unchanged: dtypes,
                             shapes, the teacher's actions on the 5x5 grid, each frame equal to
                             `rlshape-sim render` of its cell (PGM_DIR/cell<K>.pgm), the 5 episodes'
                             starts every 7 pairs, and np.save of the loaded arrays gives the same
                             bytes.
  write DIR OUT              np.save of DIR's arrays into OUT: frames as uint8, actions as '>i2',
                             episode starts as '<i8'.
  write-bad DIR OUT KIND     one bad frames.npy (KIND float32 or fortran) beside good actions.
  crc DIR                    zlib's CRC32 of frames.npy and actions.npy, as "ffffffff,aaaaaaaa".
"""
import io
import os
import sys
import zlib

import numpy as np


def fail(message):
    print("demos_numpy: " + message, file=sys.stderr)
    sys.exit(1)


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    header = b"P5\n84 84\n255\n"
    if not data.startswith(header) or len(data) != len(header) + 84 * 84:
        fail(path + " is not an 84x84 binary PGM")
    return np.frombuffer(data[len(header):], dtype=np.uint8).reshape(84, 84)


def check_record(folder, pgm_dir):
    frames = np.load(os.path.join(folder, "frames.npy"))
    actions = np.load(os.path.join(folder, "actions.npy"))
    starts = np.load(os.path.join(folder, "episode_starts.npy"))
    if frames.dtype != np.uint8 or frames.shape != (35, 84, 84):
        fail("frames.npy: %s %s, expected uint8 (35, 84, 84)" % (frames.dtype, frames.shape))
    if actions.dtype != np.int32 or actions.shape != (35,):
        fail("actions.npy: %s %s, expected int32 (35,)" % (actions.dtype, actions.shape))
    if starts.dtype != np.int32 or starts.tolist() != [0, 7, 14, 21, 28]:
        fail("episode_starts.npy: %s %s, expected int32 [0, 7, 14, 21, 28]"
             % (starts.dtype, starts.tolist()))
    # The paper's teacher on 5x5 from (0,0) to (3,4): RIGHT, FORWARD alternately, then FORWARD.
    route_actions = [1, 2, 1, 2, 1, 2, 2]
    route_cells = [1, 6, 7, 12, 13, 18, 19]  # (y + 1) + 5x along that route
    if actions.tolist() != route_actions * 5:
        fail("actions.npy holds %s" % actions.tolist())
    for i in range(35):
        expected = read_pgm(os.path.join(pgm_dir, "cell%d.pgm" % route_cells[i % 7]))
        if not np.array_equal(frames[i], expected):
            fail("frame %d differs from the render of cell %d" % (i, route_cells[i % 7]))
    for name, array in (("frames.npy", frames), ("actions.npy", actions),
                        ("episode_starts.npy", starts)):
        with open(os.path.join(folder, name), "rb") as f:
            on_disk = f.read()
        saved = io.BytesIO()
        np.save(saved, array)
        saved = saved.getvalue()
        if hasattr(np.lib.format, "GROWTH_AXIS_MAX_DIGITS"):
            # NumPy 1.23 and later pad the header as record does: the whole file is the same.
            if saved != on_disk:
                fail(name + ": np.save of the loaded array differs from record's file")
        elif saved[-array.nbytes:] != on_disk[-array.nbytes:]:
            fail(name + ": data differs from np.save's")
    print("record's files load unchanged in NumPy %s" % np.__version__)


def write(folder, out):
    os.makedirs(out, exist_ok=True)
    frames = np.load(os.path.join(folder, "frames.npy"))
    actions = np.load(os.path.join(folder, "actions.npy"))
    np.save(os.path.join(out, "frames.npy"), frames.astype(np.uint8))
    np.save(os.path.join(out, "actions.npy"), actions.astype(">i2"))
    starts = np.load(os.path.join(folder, "episode_starts.npy"))
    np.save(os.path.join(out, "episode_starts.npy"), starts.astype("<i8"))


def write_bad(folder, out, kind):
    os.makedirs(out, exist_ok=True)
    frames = np.load(os.path.join(folder, "frames.npy"))
    if kind == "float32":
        frames = frames.astype(np.float32) / 255.0
    elif kind == "fortran":
        frames = np.asfortranarray(frames)
    else:
        fail("unknown kind " + kind)
    np.save(os.path.join(out, "frames.npy"), frames)
    np.save(os.path.join(out, "actions.npy"), np.load(os.path.join(folder, "actions.npy")))


def crc(folder):
    values = []
    for name in ("frames.npy", "actions.npy"):
        with open(os.path.join(folder, name), "rb") as f:
            values.append("%08x" % (zlib.crc32(f.read()) & 0xFFFFFFFF))
    print(",".join(values))


def main():
    args = sys.argv[1:]
    if args[:1] == ["check-record"] and len(args) == 3:
        check_record(args[1], args[2])
    elif args[:1] == ["write"] and len(args) == 3:
        write(args[1], args[2])
    elif args[:1] == ["write-bad"] and len(args) == 4:
        write_bad(args[1], args[2], args[3])
    elif args[:1] == ["crc"] and len(args) == 2:
        crc(args[1])
    else:
        fail("usage: see the docstring")


if __name__ == "__main__":
    main()
