#!/usr/bin/python3
"""Learning curve of one run: returns against environment steps, from RUN_DIR/metrics.csv.

    scripts/plot_run.py RUN_DIR [--out FILE]

Draws the stochastic-policy evaluation return (mean +- std over its episodes), the deterministic
evaluation return, and the training episodes' return when the algorithm reports one
(`train_return`). Writes RUN_DIR/learning_curve.png by default.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def column(rows, name):
    xs, ys = [], []
    for r in rows:
        v = r.get(name, "")
        if v not in ("", None):
            y = float(v)
            if math.isfinite(y):
                xs.append(float(r["env_steps"]))
                ys.append(y)
    return xs, ys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    path = os.path.join(args.run_dir, "metrics.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        print(f"plot_run: cannot read {path}: {e}", file=sys.stderr)
        return 1
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=120)
    drawn = 0
    x, y = column(rows, "eval_return")
    if x:
        _, s = column(rows, "eval_return_std")
        ax.plot(x, y, label="eval (stochastic)", color="C0")
        if len(s) == len(y):
            ax.fill_between(x, [a - b for a, b in zip(y, s)], [a + b for a, b in zip(y, s)],
                            color="C0", alpha=0.2, linewidth=0)
        drawn += 1
    x, y = column(rows, "eval_det_return")
    if x:
        ax.plot(x, y, label="eval (deterministic)", color="C1")
        drawn += 1
    x, y = column(rows, "train_return")
    if x:
        ax.plot(x, y, label="training episodes", color="C2", alpha=0.6, linewidth=0.8)
        drawn += 1
    if not drawn:
        x, y = column(rows, "loss")
        if x:
            ax.plot(x, y, label="loss", color="C3")
            ax.set_yscale("log")
            drawn += 1
    ax.set_xlabel("environment steps")
    ax.set_ylabel("return" if drawn and not column(rows, "loss")[0] else "value")
    ax.set_title(os.path.basename(os.path.normpath(args.run_dir)))
    ax.grid(alpha=0.3)
    if drawn:
        ax.legend()
    out = args.out or os.path.join(args.run_dir, "learning_curve.png")
    fig.tight_layout()
    fig.savefig(out)
    print(f"plot_run: wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
