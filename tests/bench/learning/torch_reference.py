#!/usr/bin/env python3
"""PyTorch reference for learning_train_bench: trains the IDENTICAL plain network
(23 -> 500 ReLU -> 500 ReLU -> 24) on the IDENTICAL normalised data, from the IDENTICAL initial
weights, in the IDENTICAL batch order, with the same Adam settings and MSE loss, and prints the
wall time and the validation loss.

    learning_train_bench --export DIR          # writes DIR/*.npy and DIR/settings.txt
    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE python3 torch_reference.py DIR --threads 1 2

Timing covers the same work as the C++ figure: every epoch's mini-batch steps plus the
validation loss after every epoch.
"""
import argparse
import os
import time

import numpy as np
import torch


def load(d, name):
    return np.load(os.path.join(d, name + ".npy"))


def run(d, threads, settings):
    torch.set_num_threads(threads)
    x_tr = torch.from_numpy(np.ascontiguousarray(load(d, "x_train").T))  # N x 23
    y_tr = torch.from_numpy(np.ascontiguousarray(load(d, "y_train").T))
    x_va = torch.from_numpy(np.ascontiguousarray(load(d, "x_val").T))
    y_va = torch.from_numpy(np.ascontiguousarray(load(d, "y_val").T))
    order = torch.from_numpy(load(d, "order"))
    model = torch.nn.Sequential(
        torch.nn.Linear(23, 500), torch.nn.ReLU(),
        torch.nn.Linear(500, 500), torch.nn.ReLU(),
        torch.nn.Linear(500, 24))
    linears = [m for m in model if isinstance(m, torch.nn.Linear)]
    with torch.no_grad():
        for i, lin in enumerate(linears):
            lin.weight.copy_(torch.from_numpy(np.ascontiguousarray(load(d, "w%d" % i))))
            lin.bias.copy_(torch.from_numpy(load(d, "b%d" % i).reshape(-1)))
    opt = torch.optim.Adam(model.parameters(), lr=settings["lr"],
                           betas=(settings["beta1"], settings["beta2"]), eps=settings["eps"])
    batch = int(settings["batch"])
    epochs = int(settings["epochs"])
    n = x_tr.shape[0]
    history = []
    t0 = time.perf_counter()
    for e in range(epochs):
        total = 0.0
        for s in range(0, n, batch):
            idx = order[e, s:s + batch]
            xb, yb = x_tr[idx], y_tr[idx]
            opt.zero_grad(set_to_none=True)
            loss = torch.nn.functional.mse_loss(model(xb), yb)
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
        with torch.no_grad():
            se = 0.0
            for s in range(0, x_va.shape[0], batch):
                se += torch.sum((model(x_va[s:s + batch]) - y_va[s:s + batch]) ** 2).item()
            val = se / (x_va.shape[0] * y_va.shape[1])
        history.append((e + 1, total / n, val, time.perf_counter() - t0))
    seconds = time.perf_counter() - t0
    return seconds, history


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    settings = {}
    with open(os.path.join(args.dir, "settings.txt")) as f:
        for line in f:
            k, v = line.split()
            settings[k] = float(v)
    print("torch %s, config: %s" % (torch.__version__, torch.__config__.parallel_info()
                                    .splitlines()[0:4]))
    print("load average before: %s" % " ".join(open("/proc/loadavg").read().split()[:3]))
    best = None
    for threads in args.threads:
        for _ in range(args.repeats):
            seconds, history = run(args.dir, threads, settings)
            for e, tr, va, t in history:
                if e == 1 or e % 10 == 0:
                    print("  epoch %3d  train %.6f  val %.6f  %.2f s" % (e, tr, va, t))
            print("RESULT torch: %d thread(s): %.3f s, final train loss %.6f, final validation "
                  "loss %.6f" % (threads, seconds, history[-1][1], history[-1][2]))
            if best is None or seconds < best[1]:
                best = (threads, seconds, history[-1][2])
    print("BEST torch: %d thread(s): %.3f s, final validation loss %.6f" % best)
    print("load average after: %s" % " ".join(open("/proc/loadavg").read().split()[:3]))


if __name__ == "__main__":
    main()
