"""Runs awp and the SymPy/SciPy baseline on the same machine and prints
the ratio of their wall times for (a) one right-hand-side evaluation,
(b) the whole curb manoeuvre, (c) the derivation of the equations; then
checks that the two trajectories agree within 0.1 % of each channel's
range. Exit status 1 if they do not.

    tests/benches/baseline/install.sh
    tests/benches/baseline/.venv/bin/python tests/benches/baseline/compare.py
"""

import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
MODEL = os.path.join(ROOT, "models", "medium_awp")


def run(cmd, **kw):
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{r.stderr}")
    return r.stdout


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(v) for v in line.split(",")] for line in f if line.strip()]
    return header, rows


def main():
    print("building awp (release) …", flush=True)
    run(["cargo", "build", "--release", "-q", "-p", "awp-cli", "-p", "tests", "--examples"])
    out_dir = os.path.join(ROOT, "results", "baseline_awp")
    run([os.path.join(ROOT, "target", "release", "awp"), "simulate", os.path.join(MODEL, "curb.json"),
         "--out", out_dir, "--no-plots"])
    awp = json.loads(run(["cargo", "run", "--release", "-q", "-p", "tests", "--example", "timings"]).strip().splitlines()[-1])
    print("running the SymPy/SciPy baseline …", flush=True)
    py_csv = os.path.join(ROOT, "results", "baseline_python.csv")
    py = json.loads(run([sys.executable, os.path.join(HERE, "medium_awp.py"), os.path.join(MODEL, "medium_awp.json"),
                         os.path.join(MODEL, "curb.json"), py_csv]).strip().splitlines()[-1])

    print()
    print(f"{'':28} {'awp':>12} {'SymPy/SciPy':>14} {'ratio':>10}")
    for key, label in (("rhs_s", "(a) one right-hand side"), ("manoeuvre_s", "(b) whole curb manoeuvre"),
                       ("derivation_s", "(c) derivation")):
        print(f"{label:28} {awp[key]:>10.3e} s {py[key]:>12.3e} s {py[key] / awp[key]:>9.0f}×")
    print(f"{'right-hand sides per run':28} {awp['rhs_evaluations']:>12} {py['rhs_evaluations']:>14}")

    # Cross-check: the trajectories within 0.1 % of each channel's range.
    ha, ra = read_csv(os.path.join(out_dir, "timeseries.csv"))
    hp, rp = read_csv(py_csv)
    switches = json.load(open(os.path.join(out_dir, "summary.json")))["switch_times"]
    worst = 0.0
    print()
    for name in hp[1:]:
        ia, ip = ha.index(name), hp.index(name)
        col = [r[ia] for r in ra]
        rng = max(col) - min(col)
        dev = 0.0
        for a, p in zip(ra, rp):
            if abs(a[0] - p[0]) > 1e-9:
                sys.exit(f"output times differ: {a[0]} vs {p[0]}")
            if any(abs(s - a[0]) < 20e-6 for s in switches):
                continue
            dev = max(dev, abs(a[ia] - p[ip]))
        rel = dev / rng if rng > 0 else 0.0
        worst = max(worst, rel)
        print(f"  {name:12} max |awp − baseline| = {100 * rel:.2e} % of range")
    ok = worst < 1e-3
    print(f"\ntrajectories {'agree' if ok else 'DISAGREE'}: worst {100 * worst:.2e} % of range (limit 0.1 %)")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
