#!/usr/bin/python3
"""PyTorch (CPU) twin of onsac_nn_bench's BM_CriticStep, for a side-by-side speed comparison.

One ON-SAC critic-ensemble training step: K = 5 critics, 2 x 256 tanh hidden layers with LayerNorm,
batch 256; the next action a' ~ pi(.|s') from the actor (same architecture, 2A outputs), the
self-bootstrapped targets y_k = r + gamma m (Q_k(s', a') - alpha log pi(a'|s')) under no_grad, the
summed MSE losses, and loss.backward() for the full parameter gradient of all K critics. The
ensemble is batched (torch.baddbmm over a stacked (K, in, H) weight tensor), the usual fast way to
run an ensemble in PyTorch.

Two variants:
  (default)  the network part only, the twin of onsac_nn_bench's BM_CriticStep (no optimizer);
  --full     the whole training step, the twin of `onsac bench critic` (the real agent's
             critic_update): the minibatch gathered from a 100k-transition replay buffer by random
             indices, the step above, the gradient norm, and torch.optim.Adam (lr 3e-4, the
             multi-tensor `foreach` implementation, its fastest on CPU).

  /usr/bin/python3 core/nn/bench/torch_critic_step.py --task hopper --threads 1 [--full]
prints one JSON line with the median and minimum time per step, and the BLAS libraries PyTorch
loaded. Debian's python3-torch links whatever libblas.so.3 the alternatives system points to: with
`apt-get install --no-install-recommends python3-torch` that is the reference BLAS, about 15x
slower here than OpenBLAS (`apt-get install libopenblas0-pthread` switches it); the script warns.
"""
import argparse
import json
import math
import os
import statistics
import sys
import time

import torch

TASKS = {"hopper": (11, 3), "humanoid": (348, 17)}
K, B, H = 5, 256, 256


class Ensemble(torch.nn.Module):
    def __init__(self, k, n_in, hidden, eps=1e-6):
        super().__init__()
        dims = [n_in] + hidden + [1]
        self.w = torch.nn.ParameterList()
        self.b = torch.nn.ParameterList()
        self.g = torch.nn.ParameterList()
        self.beta = torch.nn.ParameterList()
        for i in range(len(dims) - 1):
            w = torch.empty(k, dims[i], dims[i + 1])
            for j in range(k):
                wt = torch.empty(dims[i + 1], dims[i])  # (out, in) as torch.nn.Linear stores it
                torch.nn.init.orthogonal_(wt, gain=math.sqrt(2) if i + 1 < len(dims) - 1 else 1.0)
                w[j] = wt.T
            self.w.append(torch.nn.Parameter(w))
            self.b.append(torch.nn.Parameter(torch.zeros(k, 1, dims[i + 1])))
            if i + 1 < len(dims) - 1:
                self.g.append(torch.nn.Parameter(torch.ones(k, 1, dims[i + 1])))
                self.beta.append(torch.nn.Parameter(torch.zeros(k, 1, dims[i + 1])))
        self.eps = eps

    def forward(self, x):  # x: (N, in) shared by all members -> (K, N, 1)
        # A contiguous copy: baddbmm on the stride-0 expanded view is ~7x slower in torch 1.13.
        h = x.unsqueeze(0).expand(self.w[0].shape[0], -1, -1).contiguous()
        n = len(self.w)
        for i in range(n):
            h = torch.baddbmm(self.b[i], h, self.w[i])
            if i + 1 < n:
                h = torch.nn.functional.layer_norm(h, h.shape[-1:], eps=self.eps) * self.g[i] + self.beta[i]
                h = torch.tanh(h)
        return h


def actor(obs, act):
    layers = []
    for n_in in (obs, H):
        layers += [torch.nn.Linear(n_in, H), torch.nn.LayerNorm(H, eps=1e-6), torch.nn.Tanh()]
    layers.append(torch.nn.Linear(H, 2 * act))
    return torch.nn.Sequential(*layers)


BLAS_NAMES = ("blas", "blis", "mkl", "atlas")


def loaded_blas():
    """The real paths of the BLAS libraries mapped into this process, sorted. Debian's torch links
    libblas.so.3, so its products run on whatever that resolves to, even when another module
    (numpy's LAPACK, say) has loaded OpenBLAS beside it."""
    paths = set()
    with open("/proc/self/maps") as maps:
        for line in maps:
            fields = line.rstrip("\n").split(maxsplit=5)
            if len(fields) < 6 or not fields[5].startswith("/"):
                continue
            path = fields[5].removesuffix(" (deleted)")
            if any(n in os.path.basename(path).lower() for n in BLAS_NAMES):
                paths.add(os.path.realpath(path))
    return sorted(paths)


def is_reference_blas(path):
    """Debian's netlib reference BLAS: .../x86_64-linux-gnu/blas/libblas.so.3."""
    return os.path.basename(os.path.dirname(path)) == "blas"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", choices=TASKS, default="hopper")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--full", action="store_true",
                    help="the whole training step: replay gather, gradient norm and Adam")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.set_num_interop_threads(1)
    torch.manual_seed(0)
    obs, act = TASKS[args.task]
    critics = Ensemble(K, obs + act, [H, H])
    pi = actor(obs, act)
    s, a, s2 = torch.randn(B, obs), torch.randn(B, act), torch.randn(B, obs)
    r, m = torch.randn(B, 1), torch.ones(B, 1)
    gamma, alpha = 0.995, 0.01
    log2, half_log_2pi = math.log(2.0), 0.5 * math.log(2 * math.pi)
    sa = torch.cat([s, a], 1)
    N = 100_000
    replay = {"s": torch.randn(N, obs), "a": torch.randn(N, act), "s2": torch.randn(N, obs),
              "r": torch.randn(N, 1), "m": torch.ones(N, 1)}
    adam = torch.optim.Adam(critics.parameters(), lr=3e-4, foreach=True)
    params = list(critics.parameters())

    def step():
        nonlocal s, s2, r, m, sa
        if args.full:
            idx = torch.randint(0, N, (B,))
            s, a, s2 = replay["s"][idx], replay["a"][idx], replay["s2"][idx]
            r, m = replay["r"][idx], replay["m"][idx]
            sa = torch.cat([s, a], 1)
        with torch.no_grad():
            mu, ls = pi(s2).chunk(2, dim=1)
            ls = ls.clamp(-10.0, 2.0)
            eps = torch.randn_like(mu)
            u = mu + ls.exp() * eps
            a2 = torch.tanh(u)
            logp = (-0.5 * eps * eps - ls - half_log_2pi
                    - 2.0 * (log2 - u - torch.nn.functional.softplus(-2.0 * u))).sum(1, keepdim=True)
            y = r + gamma * m * (critics(torch.cat([s2, a2], 1)) - alpha * logp)
        q = critics(sa)
        loss = ((q - y) ** 2).mean(dim=(1, 2)).sum()
        for p in critics.parameters():
            p.grad = None
        loss.backward()
        if args.full:
            torch.nn.utils.clip_grad_norm_(params, float("inf"))  # the norm only, as logged
            adam.step()

    for _ in range(20):
        step()
    blas = loaded_blas()
    for path in filter(is_reference_blas, blas):
        print(f"torch_critic_step.py: PyTorch runs on {path}, the reference BLAS, not a fast one; "
              "install libopenblas0-pthread for a fair comparison", file=sys.stderr)
    times = []
    for _ in range(args.steps):
        t0 = time.perf_counter()
        step()
        times.append(time.perf_counter() - t0)
    print(json.dumps({"impl": "pytorch", "version": torch.__version__, "task": args.task,
                      "threads": args.threads, "median_ms": 1e3 * statistics.median(times),
                      "min_ms": 1e3 * min(times), "steps": args.steps,
                      "variant": "full" if args.full else "network", "blas": blas}))


if __name__ == "__main__":
    main()
