#!/usr/bin/env python3
"""PyTorch peer of planning_bench (docs/planner.md, "Measured figures").

One planning step as roachlab's RolloutEngine does it, written the way a PyTorch user would:
the action in flight is predicted once (one column), then N candidates x H free actions are
rolled through the same network shapes, batched, float32, s(t+1) = s(t) + delta, and after
every step the critic's points (x, y, cos yaw, sin yaw) are copied out. Per step it also samples
the candidates (uniform for random shooting; Gaussian around a mean for CEM / MPPI) and scores
them with a cheap vectorised critic (squared lateral offset from a straight line), so the peer
does the same kind of work around the GEMMs as our act(); CEM refits to its elites, MPPI takes
the exponentially weighted mean. torch.inference_mode, preallocated tensors and out= where
torch allows it.

Models (random weights: the timing does not depend on them):
  plain   [s';a] (23) -> 500 ReLU -> 500 ReLU -> 24          (PlainModelSettings{})
  image   folded image-conditioned model, ImageModelSettings{}: [s';a] -> 200 ReLU = u ->
          W_fold u (200 x 200, folded once for the step's constant conditioning) ReLU -> 24

Threads: OPENBLAS_NUM_THREADS must be set by the caller before Python starts (OpenBLAS reads it
at load); --threads sets torch's intra-op threads to the same number.

Output: one line of JSON per run with the median, p10, p90 of the per-step wall time over all
timed steps, the per-step process CPU time, and the median over repetitions of each
repetition's mean (google-benchmark's aggregate, for a like-for-like ratio).
"""
import argparse
import ctypes
import ctypes.util
import json
import os
import statistics
import sys
import time

import torch

STATE_DIM = 24
SKIPPED = 3  # x, y, z are not network inputs
ACTION_DIM = 2
K_X, K_Y, K_COS_YAW, K_SIN_YAW = 0, 1, 10, 11


def openblas_info():
    """Core type and threads of the OpenBLAS that torch's BLAS resolved to, if any."""
    for name in ("libopenblas.so.0", "libblas.so.3"):
        try:
            lib = ctypes.CDLL(name)
            lib.openblas_get_corename.restype = ctypes.c_char_p
            lib.openblas_get_config.restype = ctypes.c_char_p
            return {
                "lib": name,
                "core": lib.openblas_get_corename().decode(),
                "config": lib.openblas_get_config().decode(),
                "threads": lib.openblas_get_num_threads(),
            }
        except (OSError, AttributeError):
            continue
    return {"lib": None}


class Net:
    """Dense ReLU network in row-major batch layout (N x features), preallocated for N rows."""

    def __init__(self, sizes, gen):
        self.w_t = []  # in x out (x @ W^T with W out x in)
        self.b = []
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            a = (6.0 / (fan_in + fan_out)) ** 0.5
            w = (torch.rand(fan_out, fan_in, generator=gen) * 2 - 1) * a
            self.w_t.append(w.t().contiguous())
            self.b.append(torch.zeros(fan_out))
        self.in_mean = torch.randn(sizes[0], generator=gen) * 0.1
        self.in_inv = torch.rand(sizes[0], generator=gen) + 0.5
        self.out_mean = torch.randn(sizes[-1], generator=gen) * 0.01
        self.out_sd = torch.rand(sizes[-1], generator=gen) * 0.01
        self.sizes = sizes
        self.buffers = {}

    def flops_per_column(self):
        return sum(2.0 * a * b for a, b in zip(self.sizes[:-1], self.sizes[1:]))

    def _bufs(self, n):
        if n not in self.buffers:
            self.buffers[n] = (
                torch.empty(n, self.sizes[0]),
                [torch.empty(n, s) for s in self.sizes[1:]],
            )
        return self.buffers[n]

    def step(self, state, action):
        """state (n x 24) += delta(state, action), in place."""
        x, acts = self._bufs(state.shape[0])
        ns = STATE_DIM - SKIPPED
        x[:, :ns].copy_(state[:, SKIPPED:])
        x[:, ns:].copy_(action)
        x.sub_(self.in_mean).mul_(self.in_inv)
        h = x
        last = len(self.w_t) - 1
        for i, (w_t, b) in enumerate(zip(self.w_t, self.b)):
            torch.addmm(b, h, w_t, out=acts[i])
            h = acts[i]
            if i < last:
                h.relu_()
        h.mul_(self.out_sd).add_(self.out_mean)
        state.add_(h)


def make_net(kind, gen):
    n_in = STATE_DIM - SKIPPED + ACTION_DIM
    if kind == "plain":
        return Net([n_in, 500, 500, STATE_DIM], gen)
    if kind == "image":
        # Folded: the fused layer's 200 x 1200 weight times vec(u v^T) for a constant v collapses
        # to a 200 x 200 matrix (done once per conditioning, outside the step, as ours caches it).
        return Net([n_in, 200, 200, STATE_DIM], gen)
    raise ValueError(kind)


class Planner:
    def __init__(self, args, gen):
        self.net = make_net(args.model, gen)
        self.gen = gen
        self.h = args.horizon
        self.iters = args.iterations
        self.n = args.rollouts // self.iters
        self.planner = args.planner
        self.lo, self.hi = 2.0, 9.0
        n, h = self.n, self.h
        self.start = torch.zeros(1, STATE_DIM)
        self.start[0, 6] = self.start[0, 8] = self.start[0, K_COS_YAW] = 1.0
        self.start[0, 15] = self.start[0, 17] = 1.0
        self.start[0, 23] = 3.9
        self.start[0, 3] = 0.2
        self.executing = torch.full((1, ACTION_DIM), 5.0)
        self.one = torch.empty(1, STATE_DIM)
        self.state = torch.empty(n, STATE_DIM)
        self.actions = torch.empty(h, n, ACTION_DIM)
        self.noise = torch.empty(h, n, ACTION_DIM)
        self.mean = torch.full((h, 1, ACTION_DIM), 5.5)
        self.sd = torch.full((h, 1, ACTION_DIM), 2.0)
        self.idx = torch.tensor([K_X, K_Y, K_COS_YAW, K_SIN_YAW])
        self.points = torch.empty(h + 1, n, 4)
        self.cost = torch.empty(n)
        self.tmp = torch.empty(n)
        self.best = torch.empty(h, ACTION_DIM)
        self.elites = max(1, self.n // 10)

    def flops_per_step(self):
        return self.net.flops_per_column() * (1 + self.iters * self.n * self.h)

    def _sample(self):
        if self.planner == "rs":
            torch.rand(self.actions.shape, generator=self.gen, out=self.actions)
            self.actions.mul_(self.hi - self.lo).add_(self.lo)
        else:
            torch.randn(self.noise.shape, generator=self.gen, out=self.noise)
            torch.addcmul(self.mean, self.noise, self.sd, out=self.actions)
            self.actions.clamp_(self.lo, self.hi)
            self.actions[:, 0].copy_(self.mean[:, 0])  # candidate 0 is the mean

    def _roll_out(self):
        self.state.copy_(self.one.expand_as(self.state))
        self.points[0].copy_(torch.index_select(self.one, 1, self.idx).expand(self.n, 4))
        for t in range(self.h):
            self.net.step(self.state, self.actions[t])
            torch.index_select(self.state, 1, self.idx, out=self.points[t + 1])

    def _score(self):
        # Cheap stand-in for the critic: squared offset from the line y = 0, summed over points.
        y = self.points[:, :, 1]
        torch.sum(y * y, dim=0, out=self.cost)

    def act(self):
        self.one.copy_(self.start)
        self.net.step(self.one, self.executing)  # the action in flight, once
        best_cost = float("inf")
        for _ in range(self.iters):
            self._sample()
            self._roll_out()
            self._score()
            i = int(torch.argmin(self.cost))
            c = float(self.cost[i])
            if c < best_cost:
                best_cost = c
                self.best.copy_(self.actions[:, i])
            if self.planner == "cem":
                elite = torch.topk(self.cost, self.elites, largest=False).indices
                ea = self.actions[:, elite]
                self.mean.copy_(ea.mean(dim=1, keepdim=True))
                self.sd.copy_(ea.std(dim=1, keepdim=True).clamp_(min=0.2))
            elif self.planner == "mppi":
                torch.sub(self.cost, self.cost.min(), out=self.tmp)
                w = torch.softmax(-self.tmp, dim=0)
                self.mean.copy_(torch.einsum("n,hna->ha", w, self.actions).unsqueeze(1))
        return self.best[0]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--model", choices=["plain", "image"], default="plain")
    p.add_argument("--planner", choices=["rs", "cem", "mppi"], default="rs")
    p.add_argument("--rollouts", type=int, default=500, help="candidates per step in total")
    p.add_argument("--iterations", type=int, default=1, help="sample/refit rounds (cem, mppi)")
    p.add_argument("--horizon", type=int, default=5, help="H free actions after the one in flight")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--repetitions", type=int, default=5)
    p.add_argument("--min-time", type=float, default=1.0, help="seconds per repetition")
    p.add_argument("--label", default="")
    p.add_argument("--sgemm", metavar="M,K,N", help="instead: time torch.mm of M x K by K x N")
    args = p.parse_args()

    env_threads = os.environ.get("OPENBLAS_NUM_THREADS")
    if env_threads is not None and int(env_threads) != args.threads:
        sys.exit("torch_peer: OPENBLAS_NUM_THREADS=%s but --threads %d" % (env_threads, args.threads))
    torch.set_num_threads(args.threads)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:
        pass
    gen = torch.Generator().manual_seed(1)

    with torch.inference_mode():
        if args.sgemm:
            m, k, n = (int(v) for v in args.sgemm.split(","))
            a, b, c = torch.rand(m, k, generator=gen), torch.rand(k, n, generator=gen), torch.empty(m, n)

            def work():
                torch.mm(a, b, out=c)

            flop = 2.0 * m * k * n
        else:
            planner = Planner(args, gen)
            work = planner.act
            flop = planner.flops_per_step()
        for _ in range(20):  # warm-up: buffers, OpenBLAS threads, caches
            work()
        walls, cpus, rep_means = [], [], []
        for _ in range(args.repetitions):
            rep_start = time.perf_counter()
            rep = []
            while True:
                c0 = time.process_time_ns()
                t0 = time.perf_counter_ns()
                work()
                t1 = time.perf_counter_ns()
                c1 = time.process_time_ns()
                rep.append((t1 - t0) * 1e-6)
                cpus.append((c1 - c0) * 1e-6)
                if time.perf_counter() - rep_start >= args.min_time and len(rep) >= 10:
                    break
            walls.extend(rep)
            rep_means.append(sum(rep) / len(rep))

    walls.sort()
    q = statistics.quantiles(walls, n=10)
    out = {"label": args.label, "threads": args.threads}
    if args.sgemm:
        out["sgemm"] = args.sgemm
    else:
        out.update({"model": args.model, "planner": args.planner,
                    "rollouts": args.iterations * planner.n, "iterations": args.iterations,
                    "H": args.horizon})
    out.update({
        "steps": len(walls),
        "wall_ms_median": statistics.median(walls),
        "wall_ms_p10": q[0],
        "wall_ms_p90": q[-1],
        "cpu_ms_median": statistics.median(cpus),
        "rep_mean_ms_median": statistics.median(rep_means),
        "flop": flop,
        "gflops_median": flop * 1e-6 / statistics.median(walls),
        "torch": torch.__version__,
        "openblas": openblas_info(),
        "env": {k: os.environ.get(k) for k in
                ("OPENBLAS_NUM_THREADS", "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OMP_NUM_THREADS")},
    })
    print(json.dumps(out))


if __name__ == "__main__":
    main()
