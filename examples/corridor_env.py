#!/usr/bin/env python3
"""A corridor simulator for `rlshape-sim train --task external` (docs/PROTOCOL.md), Python 3
standard library only. The agent stands in one of N cells of a corridor (argument 1, default 8),
starting at the left end; action 0 moves left, 1 right. Reaching the right end gives +1 and ends
the episode; walking into the left wall gives -1 (it stays); every other step 0. The frame is the
corridor seen from above: a grey band, the goal cell light, the agent a black square. Its teacher
always goes right; its state (save/restore) is the agent's cell, one byte.

    rlshape-sim train --task external --env-cmd "python3 examples/corridor_env.py 8" \\
        --epochs 10 --steps-per-epoch 500 --out runs/corridor
"""
import struct
import sys

SIDE = 84
CELLS = int(sys.argv[1]) if len(sys.argv) > 1 else 8
if not 2 <= CELLS <= 16:
    sys.exit("corridor_env.py: the corridor has 2..16 cells")
WIDTH = SIDE // CELLS  # pixels a cell
HELLO, RESET, STEP, TEACHER, SAVE, RESTORE, CLOSE, ERROR = 1, 2, 3, 4, 5, 6, 7, 0x7F


def draw(agent):
    """The 84x84 greyscale frame (row-major, 0 black) with the agent in cell `agent`."""
    rows = []
    for y in range(SIDE):
        row = bytearray(b"\xff" * SIDE)
        if 30 <= y < 54:  # the corridor's band
            for cell in range(CELLS):
                shade = 230 if cell == CELLS - 1 else 150
                if cell == agent and 34 <= y < 50:
                    shade = 0
                row[cell * WIDTH + 1:(cell + 1) * WIDTH - 1] = bytes([shade]) * (WIDTH - 2)
        rows.append(bytes(row))
    return b"".join(rows)


FRAMES = [draw(cell) for cell in range(CELLS)]


def head(kind):
    return bytes([kind, 0, 0, 0])


def main():
    read, out = sys.stdin.buffer.read, sys.stdout.buffer
    extra = {HELLO: 4, STEP: 4, RESTORE: 1}  # request bytes after the head
    agent = 0
    while True:
        request = read(4)
        if len(request) < 4:
            return  # end of input: rlshape has gone
        kind = request[0]
        body = read(extra.get(kind, 0))
        if kind == HELLO:
            # version 1, 2 actions, 84x84x1, teacher + save/restore, 1 state byte, CELLS states,
            # the teacher's episode is CELLS - 1 steps.
            reply = head(HELLO) + b"RLSE" + struct.pack(
                "<9I", 1, 2, SIDE, SIDE, 1, 3, 1, CELLS, CELLS - 1)
        elif kind == RESET:
            agent = 0
            reply = head(RESET) + FRAMES[agent]
        elif kind == STEP:
            action = struct.unpack("<I", body)[0]
            if action > 1:
                reply = head(ERROR) + b"action %d outside 0..1" % action
                out.write(reply.ljust(128, b"\0"))
                out.flush()
                return
            reward = 0.0
            if action == 0 and agent == 0:
                reward = -1.0
            agent = max(0, agent - 1) if action == 0 else agent + 1
            terminal = agent == CELLS - 1
            if terminal:
                reward = 1.0
            reply = head(STEP) + struct.pack("<fB3x", reward, terminal) + FRAMES[agent]
        elif kind == TEACHER:
            reply = head(TEACHER) + struct.pack("<i", 1 if agent < CELLS - 1 else -1)
        elif kind == SAVE:
            reply = head(SAVE) + bytes([agent])
        elif kind == RESTORE:
            agent = min(body[0], CELLS - 1)
            reply = head(RESTORE)
        else:  # close, or a kind this program does not know
            return
        out.write(reply)
        out.flush()


if __name__ == "__main__":
    main()
