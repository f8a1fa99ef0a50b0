#!/usr/bin/python3
"""rlshape-bench's PyTorch peer: the training step rlshape times, written the way a PyTorch user
would write it, on the CPU, so the two can be set side by side.

One step on a minibatch of 32 random 84x84 uint8 frames (s and s'), random actions, rewards in
{-1, 0, 1}, no terminal: the target network's forward pass on s' and its max over the 4 actions;
with --shaping also the potential network's forward passes on s and s' (the shaping term
gamma * max P(s') - max P(s)); the online network's forward pass on s, the Huber loss (delta 1)
summed over the minibatch, backward, and one centred RMSProp update (lr 0.00025, alpha 0.95,
eps 0.01). The three networks are the Nature DQN of the paper (conv 8x8/4, 4x4/2, 3x3/1, fc 512).

rlshape stores max P of a frame once, when the frame enters the replay, so its shaped step does
no P forward pass; this peer does both, as a plain PyTorch loop would.

rlshape-bench starts it as it should run: OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE removed,
OPENBLAS_NUM_THREADS=1, glibc malloc's mmap and trim thresholds at 4 GiB, and a one-thread run
pinned to one CPU. By hand:
  env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=1 \
      MALLOC_MMAP_THRESHOLD_=4294967296 MALLOC_TRIM_THRESHOLD_=4294967296 taskset -c 1 \
      python3 tools/bench/torch_dqn_step.py --threads 1 --steps 100 [--shaping]
Needs PyTorch (Debian: python3-torch). Prints one JSON line, the only thing the bench reads:
  {"peer": "pytorch", "torch": "<version>", "threads": T, "shaping": B, "batch": 32,
   "steps": N, "step_ms_median": X, "step_ms_p10": X, "step_ms_p90": X}
"""
import argparse
import json
import statistics
import sys
import time

import torch
from torch import nn
from torch.nn import functional


ACTIONS = 4
GAMMA = 0.99


def dqn_network():
    """The Nature DQN on one 84x84 frame: 32x20x20, 64x9x9, 64x7x7, then 3136 -> 512 -> actions."""
    return nn.Sequential(
        nn.Conv2d(1, 32, kernel_size=8, stride=4), nn.ReLU(),
        nn.Conv2d(32, 64, kernel_size=4, stride=2), nn.ReLU(),
        nn.Conv2d(64, 64, kernel_size=3, stride=1), nn.ReLU(),
        nn.Flatten(),
        nn.Linear(64 * 7 * 7, 512), nn.ReLU(),
        nn.Linear(512, ACTIONS))


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    parser.add_argument("--steps", type=int, default=100, help="timed steps")
    parser.add_argument("--warmup", type=int, default=10, help="untimed steps first")
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--shaping", action="store_true", help="add P's two forward passes")
    args = parser.parse_args(argv)
    if args.threads < 1 or args.steps < 2 or args.warmup < 0 or args.batch < 1:
        parser.error("need --threads >= 1, --steps >= 2, --warmup >= 0, --batch >= 1")
    return args


def make_step(args):
    """A closure running one training step on a fixed random minibatch."""
    torch.manual_seed(1)
    online, target, potential = dqn_network(), dqn_network(), dqn_network()
    target.load_state_dict(online.state_dict())
    for frozen in (target, potential):
        for parameter in frozen.parameters():
            parameter.requires_grad_(False)
    optimiser = torch.optim.RMSprop(online.parameters(), lr=0.00025, alpha=0.95, eps=0.01,
                                    centered=True)
    batch = args.batch
    frames = torch.randint(0, 256, (batch, 1, 84, 84), dtype=torch.uint8)
    next_frames = torch.randint(0, 256, (batch, 1, 84, 84), dtype=torch.uint8)
    actions = torch.randint(0, ACTIONS, (batch, 1))
    rewards = torch.randint(-1, 2, (batch,)).to(torch.float32)
    not_terminal = torch.ones(batch)

    def step():
        s = frames.to(torch.float32) / 255.0
        s_next = next_frames.to(torch.float32) / 255.0
        with torch.no_grad():
            bootstrap = GAMMA * target(s_next).max(dim=1).values
            if args.shaping:
                bootstrap += GAMMA * potential(s_next).max(dim=1).values
                bootstrap -= potential(s).max(dim=1).values
            y = rewards + not_terminal * bootstrap
        q_taken = online(s).gather(1, actions).squeeze(1)
        loss = functional.huber_loss(q_taken, y, reduction="sum", delta=1.0)
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()

    return step


def main(argv):
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    step = make_step(args)
    for _ in range(args.warmup):
        step()
    milliseconds = []
    for _ in range(args.steps):
        start = time.perf_counter()
        step()
        milliseconds.append((time.perf_counter() - start) * 1000.0)
    deciles = statistics.quantiles(milliseconds, n=10)
    print(json.dumps({
        "peer": "pytorch", "torch": torch.__version__, "threads": args.threads,
        "shaping": args.shaping, "batch": args.batch, "steps": args.steps,
        "step_ms_median": round(statistics.median(milliseconds), 3),
        "step_ms_p10": round(deciles[0], 3), "step_ms_p90": round(deciles[-1], 3)}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
