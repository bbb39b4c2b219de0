"""awp against the fastest Python pipeline (fast_pipeline.py), at equal
accuracy, on the reference curb manoeuvre.

    tests/benches/baseline/install.sh
    tests/benches/baseline/.venv/bin/python tests/benches/baseline/compare.py [--accuracy X]

Both sides are held to the same target: every output channel within the
fraction X (default 1e-4) of the range of the reference solution's channel
(models/medium_awp/reference), samples within 20 µs of a switch left out.
awp runs at its default settings if they meet X, otherwise at the loosest
of rtol 1e-5, 3e-6, 1e-6, 1e-7 (atol = rtol/100) that does; Python at the
fastest of its methods and tolerances that meets X (fast_pipeline.py's
search), so that neither side runs tighter than X needs. Printed: X, each
side's settings and worst deviation, and the ratios Python/awp of

  (a) the integration: solve_ivp's time vs awp's compute_time_s for the
      same scenario with "output_rate_hz": 1,
  (b) the whole run with outputs at 1 kHz: Python's equilibrium +
      integration + post-processing vs awp's compute_time_s,
  (c) whole processes from outside (perf_counter around the subprocess,
      best of 5): `awp simulate --no-plots` vs
      `python fast_pipeline.py --run-only --out CSV`, both writing the
      5001-row time series.

The awp binary is $AWP_BIN, default target/release/awp (built with cargo
only if missing). Exit status 1 if either side cannot meet X.
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
MODEL = os.path.join(ROOT, "models", "medium_awp")
sys.path.insert(0, HERE)
import fast_pipeline as fp  # noqa: E402  (numpy/scipy only; SymPy is imported lazily)

AWP_RTOLS = (1e-5, 3e-6, 1e-6, 1e-7)


def awp_binary():
    path = os.environ.get("AWP_BIN", os.path.join(ROOT, "target", "release", "awp"))
    if not os.path.exists(path):
        if "AWP_BIN" in os.environ:
            sys.exit(f"AWP_BIN={path} does not exist")
        print("building awp (release) …", flush=True)
        r = subprocess.run(["cargo", "build", "--release", "-q", "-p", "awp-cli"], cwd=ROOT)
        if r.returncode != 0 or not os.path.exists(path):
            sys.exit("cargo build failed")
    return path


def scenario(tmp, name, integrator=None, rate=None):
    """curb.json with an absolute parameters path, and optionally other
    integrator settings or output rate."""
    with open(os.path.join(MODEL, "curb.json")) as f:
        sc = json.load(f)
    sc["parameters"] = os.path.join(MODEL, sc["parameters"])
    if integrator is not None:
        sc["integrator"] = {"method": "dormand_prince", "rtol": integrator[0], "atol": integrator[1]}
    if rate is not None:
        sc["output_rate_hz"] = rate
    path = os.path.join(tmp, name + ".json")
    with open(path, "w") as f:
        json.dump(sc, f, indent=1)
    return path


def cpu_busy(seconds=1.0):
    """The fraction of all CPUs busy over `seconds` (Linux /proc/stat), or
    None elsewhere: how much else runs on the machine before we time."""
    def sample():
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:8]]
        return sum(v), v[3] + v[4]
    try:
        t0, i0 = sample()
        time.sleep(seconds)
        t1, i1 = sample()
    except OSError:
        return None
    return 1.0 - (i1 - i0) / max(t1 - t0, 1)


def timed(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{r.stderr}")
    return dt, r.stdout


def awp_run(awp, sc, out):
    dt, _ = timed([awp, "simulate", sc, "--out", out, "--no-plots"])
    with open(os.path.join(out, "summary.json")) as f:
        return dt, json.load(f)


def csv_columns(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--accuracy", type=float, default=1e-4,
                    help="every channel within this fraction of the reference channel's range (default 1e-4)")
    ap.add_argument("--repeats", type=int, default=7, help="best of this many for the in-process times")
    ap.add_argument("--process-repeats", type=int, default=5)
    a = ap.parse_args()
    X = a.accuracy
    awp = awp_binary()
    ref, switches = fp.load_reference()
    tmp = tempfile.mkdtemp(prefix="awp_compare_")
    try:
        busy = cpu_busy()
        note = "" if busy is None else (f"; other processes use {100 * busy:.0f} % of the {os.cpu_count()} CPUs"
                                        + (" (times are disturbed)" if busy > 0.05 else ""))
        print(f"target X = {X:g} of each channel's reference range{note}", flush=True)

        # awp: the default if it meets X, else the loosest rtol that does.
        awp_set, awp_dev = None, None
        for settings in [None] + [(r, float(f"{r / 100:.3g}")) for r in AWP_RTOLS]:
            sc = scenario(tmp, "awp_check", settings)
            out = os.path.join(tmp, "awp_check")
            _, summ = awp_run(awp, sc, out)
            dev = fp.deviations(csv_columns(os.path.join(out, "timeseries.csv")), ref, switches)
            ch, dv = fp.worst(dev)
            label = "default" if settings is None else f"rtol {settings[0]:g} atol {settings[1]:g}"
            print(f"awp {label}: worst {dv:.2e} ({ch})", flush=True)
            if dv <= X:
                awp_set, awp_dev = settings, (ch, dv)
                break
        if awp_dev is None:
            sys.exit(f"awp meets {X:g} at none of its settings tried")
        integ = summ["integrator"]
        awp_label = (f"dormand_prince rtol {integ['rtol']:g} atol {integ['atol']:g}"
                     + (" (default)" if awp_set is None else ""))
        sc_1k = scenario(tmp, "awp_1khz", awp_set)
        sc_1 = scenario(tmp, "awp_1hz", awp_set, rate=1)
        out_1k, out_1 = os.path.join(tmp, "awp_1khz"), os.path.join(tmp, "awp_1hz")
        awp_1k = [awp_run(awp, sc_1k, out_1k)[1] for _ in range(a.repeats)]
        awp_1 = [awp_run(awp, sc_1, out_1)[1] for _ in range(a.repeats)]
        awp_b = min(s["compute_time_s"] for s in awp_1k)
        awp_a = min(s["compute_time_s"] for s in awp_1)
        awp_rhs_1k, awp_rhs_1 = awp_1k[0]["statistics"]["rhs_evaluations"], awp_1[0]["statistics"]["rhs_evaluations"]
        awp_cols = csv_columns(os.path.join(out_1k, "timeseries.csv"))

        # Python: fast_pipeline.py's search and timings.
        print(f"\nPython: fast_pipeline.py --accuracy {X:g} (searching methods × tolerances) …", flush=True)
        r = subprocess.run([sys.executable, os.path.join(HERE, "fast_pipeline.py"), "--accuracy", repr(X),
                            "--repeats", str(a.repeats), "--no-process"], stdout=subprocess.PIPE, text=True)
        if r.returncode != 0:
            sys.exit(f"fast_pipeline.py failed (status {r.returncode})")
        py = json.loads(r.stdout.strip().splitlines()[-1])
        py_label = f"solve_ivp {py['method']} rtol {py['rtol']:g} atol {py['atol']:g}"

        # (c) whole processes, measured here, interleaved, best of N; both write their CSV.
        py_csv = os.path.join(tmp, "python.csv")
        py_cmd = [sys.executable, os.path.join(HERE, "fast_pipeline.py"), "--run-only", "--method", py["method"],
                  "--rtol", repr(py["rtol"]), "--atol", repr(py["atol"])]
        awp_cmd = [awp, "simulate", sc_1k, "--out", out_1k, "--no-plots"]
        proc_awp = proc_py = proc_py_nowrite = math.inf
        for _ in range(a.process_repeats):
            proc_awp = min(proc_awp, timed(awp_cmd)[0])
            proc_py = min(proc_py, timed(py_cmd + ["--out", py_csv])[0])
            proc_py_nowrite = min(proc_py_nowrite, timed(py_cmd)[0])
        py_cols = csv_columns(py_csv)
        py_dev = fp.deviations(py_cols, ref, switches)
        py_ch, py_dv = fp.worst(py_dev)
        awp_ch, awp_dv = awp_dev
        cross = {c: np.max(np.abs(awp_cols[c] - py_cols[c])) / (ref[c].max() - ref[c].min()) for c in fp.CHANNELS}
        cross_ch = max(cross, key=cross.get)

        py_b = py["equilibrium_s"] + py["integration_s"] + py["post_s"]
        print()
        print(f"accuracy target X = {X:g} (max |x − reference| / reference range, every channel)")
        print(f"  awp     {awp_label:42} worst {awp_dv:.2e} ({awp_ch})")
        print(f"  Python  {py_label:42} worst {py_dv:.2e} ({py_ch}) [its --run-only CSV]")
        print(f"  awp vs Python directly: worst {cross[cross_ch]:.2e} of range ({cross_ch})")
        print()
        print(f"{'':44} {'awp':>11} {'Python':>11} {'Python/awp':>11}")
        rows = [
            ("(a) integration (1 Hz output)", awp_a, py["integration_1hz_s"]),
            ("(b) whole run, outputs at 1 kHz", awp_b, py_b),
            ("(c) whole process, writing the CSV", proc_awp, proc_py),
        ]
        for label, x, y in rows:
            print(f"{label:44} {x * 1e3:>8.2f} ms {y * 1e3:>8.1f} ms {y / x:>10.1f}×")
        print(f"{'    Python process without writing':44} {'':>11} {proc_py_nowrite * 1e3:>8.1f} ms "
              f"{proc_py_nowrite / proc_awp:>10.1f}×")
        print(f"{'right-hand sides (1 kHz / 1 Hz run)':44} {awp_rhs_1k:>5} / {awp_rhs_1:<5} "
              f"{py['rhs_evaluations']:>5} / {py['rhs_evaluations_1hz']}")
        print(f"{'one right-hand side (Python)':44} {'':>11} {py['rhs_s'] * 1e6:>8.1f} µs")
        print(f"{'Python phases: equilibrium / integration / post':44} "
              f"{py['equilibrium_s'] * 1e3:.2f} / {py['integration_s'] * 1e3:.1f} / {py['post_s'] * 1e3:.1f} ms")
        print(json.dumps({"accuracy": X, "awp": {"settings": awp_label, "worst_channel": awp_ch, "worst": awp_dv,
                                                 "compute_1hz_s": awp_a, "compute_1khz_s": awp_b,
                                                 "process_s": proc_awp, "rhs_1khz": awp_rhs_1k, "rhs_1hz": awp_rhs_1},
                          "python": {"settings": py_label, "worst_channel": py_ch, "worst": py_dv,
                                     "integration_1hz_s": py["integration_1hz_s"], "whole_run_s": py_b,
                                     "equilibrium_s": py["equilibrium_s"], "integration_s": py["integration_s"],
                                     "post_s": py["post_s"], "process_s": proc_py,
                                     "process_no_write_s": proc_py_nowrite, "rhs_1khz": py["rhs_evaluations"],
                                     "rhs_1hz": py["rhs_evaluations_1hz"], "rhs_s": py["rhs_s"]},
                          "ratios": {"a_integration": py["integration_1hz_s"] / awp_a, "b_whole_run": py_b / awp_b,
                                     "c_process": proc_py / proc_awp},
                          "cpu_busy_before": busy}))
        ok = awp_dv <= X and py_dv <= X
        sys.exit(0 if ok else 1)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
