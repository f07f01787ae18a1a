#!/usr/bin/python3
"""ON-SAC's critic-ensemble training step: onsac against PyTorch 1.13 (CPU), side by side.

For each thread count, alternates `onsac bench critic --task Hopper-v5 --threads N` (the real
agent's critic_update over one critic phase on a full 100k-transition replay buffer: replay
gather, a' sample (onsac runs the actor's MLP once per replay slot per phase and samples from the
memoized heads; PyTorch runs the actor on every minibatch), fused ensemble forward, targets,
backward, gradient norm, Adam; onsac's figure is the mean over the phase) with core/nn/bench/torch_critic_step.py --full --threads N (the same step in
PyTorch: replay gather, batched-ensemble forward/backward, gradient norm, torch.optim.Adam), the
same number of rounds each, and prints one JSON line per measurement and a summary per thread
count with the medians and the speed-up. Both get the same threads: onsac's kernel pool, and
torch.set_num_threads(N) with OMP_NUM_THREADS=N.

OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE (set on these machines, they halve OpenBLAS, see
shared/spec/dependencies.md) are removed from PyTorch's environment, so PyTorch runs at its best;
onsac's kernels do not read them.

  scripts/bench_vs_torch.py [--onsac build/bin/onsac] [--threads 1 2] [--rounds 3]
Needs python3-torch (Debian) with OpenBLAS (libopenblas0-pthread; without it, as after
`apt-get install --no-install-recommends python3-torch`, PyTorch runs on the reference BLAS, about
15x slower here, and torch_critic_step.py warns), benchmark-only dependencies.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def last_json(text):
    lines = [l for l in text.splitlines() if l.startswith("{")]
    return json.loads(lines[-1])


def run(cmd, env=None):
    out = subprocess.run(cmd, capture_output=True, text=True, env=env)
    sys.stderr.write(out.stderr)
    if out.returncode != 0:
        raise subprocess.CalledProcessError(out.returncode, cmd, out.stdout, out.stderr)
    return last_json(out.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--onsac", default=str(ROOT / "build" / "bin" / "onsac"))
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--updates", type=int, default=5000,
                    help="onsac critic updates per round, from the start of a phase (5000: the "
                         "reference's whole phase)")
    ap.add_argument("--steps", type=int, default=200, help="PyTorch steps per round")
    args = ap.parse_args()
    try:
        import torch  # noqa: F401  (only to fail early with a clear message)
    except ImportError:
        sys.exit("bench_vs_torch: PyTorch is missing; install Debian's python3-torch")

    torch_script = ROOT / "core" / "nn" / "bench" / "torch_critic_step.py"
    for n in args.threads:
        torch_env = {k: v for k, v in os.environ.items()
                     if k not in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")}
        torch_env["OMP_NUM_THREADS"] = str(n)
        ours, theirs = [], []
        for r in range(args.rounds):
            o = run([args.onsac, "bench", "critic", "--task", "Hopper-v5", "--threads", str(n),
                     "--updates", str(args.updates)])
            o["round"] = r
            print(json.dumps(o), flush=True)
            ours.append(o.get("phase_mean_ms", o["median_ms"]))
            t = run([sys.executable, str(torch_script), "--task", "hopper", "--full",
                     "--threads", str(n), "--steps", str(args.steps)], env=torch_env)
            t["round"] = r
            print(json.dumps(t), flush=True)
            theirs.append(t["median_ms"])
        a, b = statistics.median(ours), statistics.median(theirs)
        print(json.dumps({"summary": "critic_step_vs_pytorch", "task": "Hopper-v5", "threads": n,
                          "rounds": args.rounds, "onsac_median_ms": a, "pytorch_median_ms": b,
                          "speedup": b / a, "onsac_rounds_ms": ours, "pytorch_rounds_ms": theirs,
                          "load_average": list(os.getloadavg())}), flush=True)


if __name__ == "__main__":
    main()
