"""The fastest honest Python pipeline for the reference curb manoeuvre
(SPEC §5): generated straight-line code for the right-hand side, SciPy's
solve_ivp, numpy post-processing of every SPEC §6 output channel.

    python fast_pipeline.py [--accuracy X] [--method M --rtol R --atol A]
    python fast_pipeline.py --run-only --method M --rtol R --atol A [--out CSV]

1. Code generation, once: the equations of motion from medium_awp.py's
   kinematics (its frames, points and bodies), assembled in Kane's form
   (the same M(q) and forcing as its LagrangesMethod, checked at random
   states; 752 operations after CSE against 1970), CSE'd and printed
   as a plain-Python module in .cache/: one scalar right-hand side (math
   floats, unrolled 5×5 Cholesky solve) and numpy-vectorised output
   functions (the kinematics and the pin reactions by Newton–Euler).
   The module keeps the parameters symbolic, so one module serves every
   parameter file of the model, as awp's compiled model does.
2. Static equilibrium by Newton's method; solve_ivp piecewise between the
   road's breakpoints (the curb's kinks), without event location.
3. Post-processing over the 5001 output times with numpy.
4. Accuracy against models/medium_awp/reference/curb_timeseries.csv: per
   channel max |python − reference| / range of the reference channel,
   leaving out samples within 20 µs of a switch time.
5. Timings (best of --repeats): equilibrium, integration (1 kHz and 1 Hz
   outputs), post-processing, one right-hand side, and the whole
   `--run-only` process measured from outside. The last line printed is
   a JSON object with all of these.

Without --method the script searches methods × tolerances and keeps the
fastest setting whose every channel is within --accuracy.

--run-only imports only numpy, scipy and the cached module (no SymPy); it
runs the manoeuvre once and, with --out, writes the SPEC §6 CSV.
"""

import argparse
import hashlib
import importlib.util
import inspect
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from machine_params import params_vector

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
MODEL = os.path.join(ROOT, "models", "medium_awp")
CACHE = os.path.join(HERE, ".cache")
REFERENCE_CSV = os.path.join(MODEL, "reference", "curb_timeseries.csv")
REFERENCE_JSON = os.path.join(MODEL, "reference", "curb_reference.json")

CHANNELS = ["y", "phi", "theta", "alpha_f", "alpha_r",
            "y_dot", "phi_dot", "theta_dot", "alpha_f_dot", "alpha_r_dot",
            "F_fl", "F_fr", "F_rl", "F_rr", "M_f", "M_r",
            "pin_f_Fx", "pin_f_Fy", "pin_f_Fz", "pin_f_My", "pin_f_Mz",
            "pin_r_Fx", "pin_r_Fy", "pin_r_Fz", "pin_r_My", "pin_r_Mz"]

# The search of "fastest settings that meet X": every method at these
# relative tolerances, atol = rtol · ATOL_RATIO.
METHODS = ("RK45", "DOP853", "LSODA")
RTOLS = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8)
ATOL_RATIOS = (1e-2, 1e-3)

CODEGEN_VERSION = "4"


# --------------------------------------------------------------------------
# 1. Code generation (SymPy; only when the cache is missing or stale)
# --------------------------------------------------------------------------

def _printers():
    from sympy.printing.numpy import NumPyPrinter
    from sympy.printing.pycode import PythonCodePrinter

    class Fast:
        """Integer powers as products (x*x beats x**2 on floats)."""

        def _print_Pow(self, e, rational=False):
            b, x = e.as_base_exp()
            if x.is_Integer and 2 <= x <= 4:
                s = self.parenthesize(b, 100)
                return "*".join([s] * int(x))
            if x == -1:
                return f"(1/{self.parenthesize(b, 100)})"
            if x.is_Integer and -4 <= x <= -2:
                s = self.parenthesize(b, 100)
                return f"(1/({'*'.join([s] * int(-x))}))"
            return super()._print_Pow(e, rational)

    class Scalar(Fast, PythonCodePrinter):
        pass

    class Vector(Fast, NumPyPrinter):
        pass

    return Scalar({"fully_qualified_modules": False}), Vector({"fully_qualified_modules": True})


def _cse_block(exprs, printer, prefix, indent):
    import sympy as sp
    reps, red = sp.cse(exprs, symbols=sp.numbered_symbols(prefix), optimizations="basic")
    lines = [f"{indent}{s} = {printer.doprint(e)}" for s, e in reps]
    return lines, [printer.doprint(e) for e in red], len(reps), sp.count_ops([e for _, e in reps]) + sp.count_ops(red)


def generate(path):
    """Derives the equations (medium_awp.symbolic's frames and bodies in
    Kane's form, checked against its LagrangesMethod) and writes the module."""
    import random

    import sympy as sp

    sys.path.insert(0, HERE)
    import medium_awp as base

    t0 = time.perf_counter()
    s = base.symbolic()
    t_lagrange = time.perf_counter() - t0
    q, qd, P, names, N, SM = s["q"], s["qd"], s["P"], s["names"], s["N"], s["SM"]

    # Kane's equations assembled by hand on the same bodies, every vector in
    # the suspended mass' axes (angular velocities in each body's own) and
    # trig-simplified component by component:
    #   M = Σ m VᵀV + WᵀIW,   h = Σ m Vᵀ(a₀ − g) + Wᵀ(Iα₀ + ω × Iω)
    # with V, W the partial velocities and a₀, α₀ the accelerations at q̈ = 0.
    # The same M(q) and forcing (−h) as LagrangesMethod's (checked below),
    # in 0.4 times the operations after CSE.
    qs, qds, qdds = sp.symbols("q0:5"), sp.symbols("qd0:5"), sp.symbols("qdd0:5")
    lsub = {**{a.diff().diff(): b for a, b in zip(q, qdds)}, **{a: b for a, b in zip(qd, qds)},
            **{a: b for a, b in zip(q, qs)}}
    qdv = sp.Matrix(qds)

    def simp(e):
        return sp.trigsimp(sp.expand(sp.sympify(e).xreplace(lsub)))

    def tensor(b):
        return sp.Matrix(3, 3, [P[f"I_{b}_{k}"] for k in ("xx", "xy", "zx", "xy", "yy", "yz", "zx", "yz", "zz")])

    bodies = [(s["g_sm"], SM, P["m_sm"], tensor("sm"))]
    bodies += [(a["cog"], a["frame"], a["mass"], tensor(b)) for b, a in s["axles"].items()]
    w_sm = sp.Matrix([simp(c) for c in SM.ang_vel_in(N).to_matrix(SM)])
    g_sm = sp.Matrix([simp(c) for c in (-P["g"] * N.y).to_matrix(SM)])
    M = sp.zeros(5, 5)
    h = sp.zeros(5, 1)
    for C, B, m, I in bodies:
        v = sp.Matrix([simp(c) for c in C.vel(N).to_matrix(SM)])
        w = sp.Matrix([simp(c) for c in B.ang_vel_in(N).to_matrix(B)])
        V, W = v.jacobian(qds), w.jacobian(qds)
        a0 = v.jacobian(qs) * qdv + w_sm.cross(v)  # d/dt in N of v (SM axes), q̈ = 0
        al0 = w.jacobian(qs) * qdv                 # ω in its own axes: d/dt in B = in N
        M += m * V.T * V + W.T * I * W
        h += m * V.T * (a0 - g_sm) + W.T * (I * al0 + w.cross(I * w))
    forcing = -h
    yw = sp.Matrix([simp(e) for e in s["yw"]])
    Ml, Fl = s["M"].xreplace(lsub), s["forcing"].xreplace(lsub)
    rng = random.Random(1)
    for _ in range(3):
        v = {x: rng.uniform(-1, 1) for x in (*qs, *qds)}
        v.update({P[n]: rng.uniform(0.3, 2) for n in names})
        dm = float((M.xreplace(v) - Ml.xreplace(v)).norm())
        df = float((forcing.xreplace(v) - Fl.xreplace(v)).norm())
        dy = float((yw.xreplace(v) - s["yw"].xreplace(lsub).xreplace(v)).norm())
        scale = float(Fl.xreplace(v).norm()) + float(Ml.xreplace(v).norm())
        if dm + df + dy > 1e-12 * scale:
            sys.exit(f"the hand-assembled and LagrangesMethod's equations differ: |ΔM| {dm:e}, "
                     f"|Δforcing| {df:e}, |Δy_w| {dy:e}")

    Jw = yw.jacobian(qs)
    ywd = Jw * sp.Matrix(qds)
    jw_nz = [(i, j) for i in range(4) for j in range(5) if Jw[i, j] != 0]

    tri = [(i, j) for i in range(5) for j in range(i + 1)]
    kin = [M[i, j] for i, j in tri] + list(forcing) + list(yw) + list(ywd) + [Jw[i, j] for i, j in jw_nz]
    kin_names = ([f"m{i}{j}" for i, j in tri] + [f"f{i}" for i in range(5)] + [f"yw{i}" for i in range(4)]
                 + [f"ywd{i}" for i in range(4)] + [f"j{i}{j}" for i, j in jw_nz])

    # Pin reactions (SPEC §6) by Newton–Euler on each axle, in sm's axes.
    Fs = sp.symbols("F0:4")
    Mel = sp.symbols("Mf Mr")
    pins = []
    for k, (b, a) in enumerate(s["axles"].items()):
        Fa, C, Pp = a["frame"], a["cog"], a["pivot"]
        acc = C.acc(N)
        f_pin = a["mass"] * (acc + P["g"] * N.y) - (Fs[2 * k] + Fs[2 * k + 1]) * N.y
        w, al, I = Fa.ang_vel_in(N), Fa.ang_acc_in(N), a["inertia"]
        hdot = I.dot(al) + w.cross(I.dot(w))
        m_pin = hdot - Mel[k] * SM.x - Pp.pos_from(C).cross(f_pin)
        for side, wpt in enumerate(a["wheels"]):
            m_pin -= wpt.pos_from(C).cross(Fs[2 * k + side] * N.y)
        fv = f_pin.to_matrix(SM)
        mv = m_pin.to_matrix(SM)
        pins += [fv[0], fv[1], fv[2], mv[1], mv[2], mv[0]]
    pins = [sp.sympify(e).xreplace(lsub) for e in pins]
    pin_names = ["pin_f_Fx", "pin_f_Fy", "pin_f_Fz", "pin_f_My", "pin_f_Mz", "pin_f_Mx",
                 "pin_r_Fx", "pin_r_Fy", "pin_r_Fz", "pin_r_My", "pin_r_Mz", "pin_r_Mx"]
    t_derive = time.perf_counter() - t0

    scalar, vector = _printers()
    params = ", ".join(names)
    qargs = "q0, q1, q2, q3, q4, qd0, qd1, qd2, qd3, qd4"

    # The scalar right-hand side.
    klines, kexprs, nrep, nops = _cse_block(kin, scalar, "x", "        ")
    out = [f'"""Generated by fast_pipeline.py (codegen {CODEGEN_VERSION}) from medium_awp.py; do not edit."""',
           "from math import sin, cos, sqrt", "import numpy", "",
           f"PARAM_NAMES = {names!r}", f"KIN_OPS = {nops}", f"JW_NONZERO = {jw_nz!r}", "",
           "",
           "def make_rhs(p, law, road):",
           '    """The right-hand side f(t, y) -> list (y = [q, q̇]) for the parameters p',
           "    (PARAM_NAMES order), the force laws `law` and the four wheels' road `road`.\"\"\"",
           f"    {params}, = p",
           "    k_t, c_t, R_0, k_txx, c_txx, A_S, k_c, c_c, c_p = law",
           ]
    for i in range(4):
        out.append(f"    on{i}, v{i}, u{i}, H{i}, hH{i}, L{i}, LW{i}, LLW{i}, piL{i}, vk{i} = road[{i}]")
    out += ["",
            "    def rhs(t, y):",
            f"        {qargs} = y.tolist()"]
    out += klines
    for nm, e in zip(kin_names, kexprs):
        out.append(f"        {nm} = {e}")
    for i in range(4):
        out += [f"        if on{i}:",
                f"            u = v{i} * t + u{i}",
                f"            if u < 0.0 or u >= LLW{i}:",
                f"                h = 0.0; hd = 0.0",
                f"            elif u < L{i}:",
                f"                a = piL{i} * u",
                f"                h = hH{i} * (1.0 - cos(a)); hd = vk{i} * sin(a)",
                f"            elif u < LW{i}:",
                f"                h = H{i}; hd = 0.0",
                f"            else:",
                f"                a = piL{i} * (u - LW{i})",
                f"                h = hH{i} * (1.0 + cos(a)); hd = -vk{i} * sin(a)",
                f"            d = h + R_0 - yw{i}",
                f"            dd = hd - ywd{i}",
                f"        else:",
                f"            d = R_0 - yw{i}",
                f"            dd = -ywd{i}",
                f"        if d > 0.0:",
                f"            F{i} = k_t * d + c_t * dd",
                f"            if F{i} < 0.0:",
                f"                F{i} = 0.0",
                f"        else:",
                f"            F{i} = 0.0"]
    out += ["        Mf = -k_txx * q3 - c_txx * qd3",
            "        pen = abs(q4) - A_S",
            "        if pen > 0.0:",
            "            if q4 > 0.0:",
            "                mc = k_c * pen + c_c * qd4",
            "                Mr = (-mc if mc > 0.0 else 0.0) - c_p * qd4",
            "            else:",
            "                mc = k_c * pen - c_c * qd4",
            "                Mr = (mc if mc > 0.0 else 0.0) - c_p * qd4",
            "        else:",
            "            Mr = -c_p * qd4"]
    for j in range(5):
        terms = [f"f{j}"] + [f"j{i}{j} * F{i}" for i, jj in jw_nz if jj == j]
        if j == 3:
            terms.append("Mf")
        if j == 4:
            terms.append("Mr")
        out.append(f"        b{j} = " + " + ".join(terms))
    # Unrolled Cholesky M = L·Lᵀ, then L z = b, Lᵀ x = z.
    for j in range(5):
        acc = f"m{j}{j}" + "".join(f" - l{j}{k} * l{j}{k}" for k in range(j))
        out.append(f"        l{j}{j} = sqrt({acc})")
        out.append(f"        r{j} = 1.0 / l{j}{j}")
        for i in range(j + 1, 5):
            acc = f"m{i}{j}" + "".join(f" - l{i}{k} * l{j}{k}" for k in range(j))
            out.append(f"        l{i}{j} = ({acc}) * r{j}")
    for i in range(5):
        acc = f"b{i}" + "".join(f" - l{i}{k} * z{k}" for k in range(i))
        out.append(f"        z{i} = ({acc}) * r{i}")
    for i in reversed(range(5)):
        acc = f"z{i}" + "".join(f" - l{k}{i} * a{k}" for k in range(i + 1, 5))
        out.append(f"        a{i} = ({acc}) * r{i}")
    out += [f"        return [qd0, qd1, qd2, qd3, qd4, a0, a1, a2, a3, a4]", "",
            "    return rhs", "", ""]

    # The static residual for the equilibrium: generalised forces at q̇ = 0
    # on a flat road, the tyres on their compression side (linear).
    zq = {x: 0 for x in qds}
    static = [e.xreplace(zq) for e in list(forcing) + list(yw) + [Jw[i, j] for i, j in jw_nz]]
    snames = [f"f{i}" for i in range(5)] + [f"yw{i}" for i in range(4)] + [f"j{i}{j}" for i, j in jw_nz]
    slines, sexprs, _, _ = _cse_block(static, scalar, "x", "        ")
    out += ["def make_static(p, law):",
            '    """r(q) -> list: the static generalised forces (SPEC §5), tyres linear."""',
            f"    {params}, = p",
            "    k_t, c_t, R_0, k_txx, c_txx, A_S, k_c, c_c, c_p = law", "",
            "    def residual(q0, q1, q2, q3, q4):"]
    out += slines
    for nm, e in zip(snames, sexprs):
        out.append(f"        {nm} = {e}")
    for i in range(4):
        out.append(f"        F{i} = k_t * (R_0 - yw{i})")
    out += ["        pen = abs(q4) - A_S",
            "        Mr = (-k_c * pen if q4 > 0.0 else k_c * pen) if pen > 0.0 else 0.0"]
    for j in range(5):
        terms = [f"f{j}"] + [f"j{i}{j} * F{i}" for i, jj in jw_nz if jj == j]
        if j == 3:
            terms.append("-k_txx * q3")
        if j == 4:
            terms.append("Mr")
        out.append(f"        r{j} = " + " + ".join(terms))
    out += ["        return [r0, r1, r2, r3, r4]", "", "    return residual", "", ""]

    # numpy versions: the kinematics, and the pin reactions.
    vlines, vexprs, _, _ = _cse_block(kin, vector, "x", "    ")
    out += [f"def kin_np({qargs}, p):",
            '    """M (lower triangle, row-major), forcing, wheel heights, their rates and',
            '    the non-zero entries of their Jacobian (JW_NONZERO), on numpy arrays."""',
            f"    {params}, = p"]
    out += vlines
    out.append("    return {" + ", ".join(f"{nm!r}: {e}" for nm, e in zip(kin_names, vexprs)) + "}")
    out += ["", ""]
    plines, pexprs, _, pops = _cse_block(pins, vector, "x", "    ")
    out += [f"def pins_np({qargs}, qdd0, qdd1, qdd2, qdd3, qdd4, F0, F1, F2, F3, Mf, Mr, p):",
            '    """Pin reactions (SPEC §6, sm axes) by Newton–Euler on each axle;',
            '    pin_*_Mx is the moment about the pivot axis, zero by construction."""',
            f"    {params}, = p"]
    out += plines
    out.append("    return {" + ", ".join(f"{nm!r}: {e}" for nm, e in zip(pin_names, pexprs)) + "}")
    out.append("")
    out.append(f"PIN_OPS = {pops}")
    out.append(f"DERIVATION_S = {t_derive!r}")
    out.append(f"LAGRANGE_S = {t_lagrange!r}")
    out.append("")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(out))
    os.replace(tmp, path)
    return time.perf_counter() - t0


def cache_key():
    h = hashlib.sha256()
    h.update(CODEGEN_VERSION.encode())
    with open(os.path.join(HERE, "medium_awp.py"), "rb") as f:
        h.update(f.read())
    for fn in (_printers, _cse_block, generate):
        h.update(inspect.getsource(fn).encode())
    return h.hexdigest()[:16]


def load_generated(run_only=False):
    path = os.path.join(CACHE, f"medium_awp_gen_{cache_key()}.py")
    codegen_s = None
    if not os.path.exists(path):
        if run_only:
            sys.exit(f"{path} is missing: run fast_pipeline.py once without --run-only")
        print("generating the right-hand side (SymPy, once) …", file=sys.stderr, flush=True)
        codegen_s = generate(path)
        for old in os.listdir(CACHE):  # modules of older code generators
            if old.startswith("medium_awp_gen_") and old.endswith(".py") and old != os.path.basename(path):
                os.remove(os.path.join(CACHE, old))
                stale = importlib.util.cache_from_source(os.path.join(CACHE, old))
                if os.path.exists(stale):
                    os.remove(stale)
    # Byte-compile it once (this environment may set PYTHONDONTWRITEBYTECODE;
    # an ordinary install would cache the bytecode on the first import).
    pyc = importlib.util.cache_from_source(path)
    if not os.path.exists(pyc):
        import py_compile
        py_compile.compile(path, cfile=pyc, doraise=True)
    spec = importlib.util.spec_from_file_location("medium_awp_gen", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod, path, codegen_s


# --------------------------------------------------------------------------
# The machine: parameters, laws, road (no SymPy)
# --------------------------------------------------------------------------

class Setup:
    """Parameters, force-law constants (SPEC §3) and road (SPEC §4)."""

    def __init__(self, gen, scenario_path):
        with open(scenario_path) as f:
            sc = json.load(f)
        ppath = sc["parameters"]
        if not os.path.isabs(ppath):
            ppath = os.path.join(os.path.dirname(os.path.abspath(scenario_path)), ppath)
        with open(ppath) as f:
            p = json.load(f)
        self.scenario = sc
        self.pv = params_vector(gen.PARAM_NAMES, p)
        t = p["tyre"]
        c = p["front_cylinders"]
        ap = math.pi * c["D"] ** 2 / 4
        ar = math.pi * (c["D"] ** 2 - c["d"] ** 2) / 4
        kc = c["beta"] * ap * ap / (ap * c["x_0"] + c["V_hose"])
        kt = c["beta"] * ar * ar / (ar * (c["S"] - c["x_0"]) + c["V_hose"])
        k_txx = kc * c["b_AB"] ** 2 + kt * c["b_CD"] ** 2
        s = p["rear_stops"]
        self.law = (t["k_t"], t["c_t"], t["R_0"], k_txx, c["C_txx"], s["A_S"], s["k_c"], s["c_c"], s["c_p"])
        self.v = float(sc.get("speed", 0.0))
        self.x = [p["fa"]["pivot"][0]] * 2 + [p["ra"]["pivot"][0]] * 2
        road = sc.get("road", {})
        self.profiles = [road.get("left", {"type": "flat"}), road.get("right", {"type": "flat"})]
        self.road = []
        for i in range(4):
            prof = self.profiles[i % 2]
            if prof.get("type", "flat") == "flat":
                self.road.append((False,) + (0.0,) * 9)
            elif prof["type"] == "curb":
                H, L, W = prof["H"], prof["L"], prof["W"]
                self.road.append((True, self.v, self.x[i] - prof["xi_0"], H, H / 2, L, L + W, 2 * L + W,
                                  math.pi / L, self.v * H * math.pi / (2 * L)))
            else:
                sys.exit(f"road type {prof['type']!r}: only flat and curb are implemented")
        self.t_end = float(sc["t_end"])
        self.rate = float(sc["output_rate_hz"])
        self.rhs = gen.make_rhs(self.pv, self.law, self.road)
        self.static = gen.make_static(self.pv, self.law)
        self.gen = gen

    def breakpoints(self):
        """Times at which a wheel meets a kink of its curb profile."""
        out = set()
        for i in range(4):
            on, v, u0, H, hH, L, LW, LLW, piL, vk = self.road[i]
            if on and v > 0:
                for ub in (0.0, L, LW, LLW):
                    tb = (ub - u0) / v
                    if 0.0 < tb < self.t_end:
                        out.add(tb)
        return sorted(out)

    def road_np(self, i, t):
        on, v, u0, H, hH, L, LW, LLW, piL, vk = self.road[i]
        if not on:
            return np.zeros_like(t), np.zeros_like(t)
        u = v * t + u0
        up = np.clip(u, 0.0, L)
        down = np.clip(u - LW, 0.0, L)
        h = np.where((u < 0) | (u >= LLW), 0.0,
                     np.where(u < L, hH * (1 - np.cos(piL * up)),
                              np.where(u < LW, H, hH * (1 + np.cos(piL * down)))))
        hd = np.where((u < 0) | (u >= LLW), 0.0,
                      np.where(u < L, vk * np.sin(piL * up),
                               np.where(u < LW, 0.0, -vk * np.sin(piL * down))))
        return h, hd


# --------------------------------------------------------------------------
# 2. Equilibrium and integration
# --------------------------------------------------------------------------

def equilibrium(m, tol=1e-13, max_iter=50):
    """Newton on the static equations (q̇ = 0, flat road), the tyres on
    their compression side (SPEC §5: at q = 0 every deflection is 0), the
    Jacobian by central differences. Returns (q*, iterations)."""
    res = m.static
    q = [0.0] * 5
    it = 0
    for it in range(1, max_iter + 1):
        r = res(*q)
        J = np.empty((5, 5))
        for j in range(5):
            e = 1e-7
            qp = list(q)
            qp[j] += e
            qm = list(q)
            qm[j] -= e
            J[:, j] = np.subtract(res(*qp), res(*qm)) / (2 * e)
        dq = np.linalg.solve(J, np.negative(r)).tolist()
        q = [a + b for a, b in zip(q, dq)]
        if max(abs(d) for d in dq) < tol:
            break
    return np.array(q), it


def output_times(m):
    n = int(round(m.t_end * m.rate))
    return np.arange(n + 1) / m.rate


def integrate(m, q0, method, rtol, atol, t_out, piecewise=True):
    """solve_ivp from the equilibrium, restarted at the road's breakpoints,
    the states at t_out. Returns (Y (10 × len(t_out)), nfev, njev)."""
    y = np.concatenate([q0, np.zeros(5)])
    cuts = [0.0] + (m.breakpoints() if piecewise else []) + [m.t_end]
    ys, nfev, njev = [], 0, 0
    for k in range(len(cuts) - 1):
        a, b = cuts[k], cuts[k + 1]
        last = k == len(cuts) - 2
        sel = t_out[(t_out >= a) & ((t_out <= b) if last else (t_out < b))]
        te = sel if (len(sel) and sel[-1] == b) else np.append(sel, b)
        sol = solve_ivp(m.rhs, (a, b), y, method=method, rtol=rtol, atol=atol, t_eval=te)
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp {method} failed on [{a}, {b}]: {sol.message}")
        nfev += int(sol.nfev)
        njev += int(sol.njev)
        y = sol.y[:, -1]
        ys.append(sol.y[:, :len(sel)])
    return np.hstack(ys), nfev, njev


# --------------------------------------------------------------------------
# 3. Post-processing (numpy over the output times)
# --------------------------------------------------------------------------

def outputs(m, t, Y):
    """Every SPEC §6 channel at the times t (Y: 10 × len(t)): a dict of arrays."""
    k_t, c_t, R_0, k_txx, c_txx, A_S, k_c, c_c, c_p = m.law
    gen, pv = m.gen, m.pv
    n = len(t)
    q, qd = Y[:5], Y[5:]
    k = gen.kin_np(*q, *qd, pv)
    F = []
    for i in range(4):
        h, hd = m.road_np(i, t)
        d = h + R_0 - k[f"yw{i}"]
        f = k_t * d + c_t * (hd - k[f"ywd{i}"])
        F.append(np.where((d > 0) & (f > 0), f, 0.0))
    Mf = -k_txx * q[3] - c_txx * qd[3]
    pen = np.abs(q[4]) - A_S
    sg = np.sign(q[4])
    mc = np.where(pen > 0, -sg * np.maximum(0.0, k_c * pen + c_c * sg * qd[4]), 0.0)
    Mr = mc - c_p * qd[4]
    Mm = np.empty((n, 5, 5))
    for i in range(5):
        for j in range(i + 1):
            Mm[:, i, j] = Mm[:, j, i] = k[f"m{i}{j}"]
    b = np.empty((n, 5))
    for j in range(5):
        b[:, j] = k[f"f{j}"]
    for (i, j) in gen.JW_NONZERO:
        b[:, j] += k[f"j{i}{j}"] * F[i]
    b[:, 3] += Mf
    b[:, 4] += Mr
    qdd = np.linalg.solve(Mm, b[:, :, None])[:, :, 0].T
    pins = gen.pins_np(*q, *qd, *qdd, *F, Mf, Mr, pv)
    out = {"t": t}
    for i, nm in enumerate(CHANNELS[:10]):
        out[nm] = Y[i]
    for nm, f in zip(("F_fl", "F_fr", "F_rl", "F_rr"), F):
        out[nm] = f
    out["M_f"], out["M_r"] = Mf, Mr
    ones = np.ones(n)
    for nm, v in pins.items():
        out[nm] = v * ones
    out["q_ddot"] = qdd
    return out


def run_once(m, method, rtol, atol, rate=None):
    """The whole manoeuvre: equilibrium, integration, outputs; with the
    phases' times."""
    t0 = time.perf_counter()
    q0, _ = equilibrium(m)
    t1 = time.perf_counter()
    t_out = output_times(m) if rate is None else np.arange(int(round(m.t_end * rate)) + 1) / rate
    Y, nfev, njev = integrate(m, q0, method, rtol, atol, t_out)
    t2 = time.perf_counter()
    out = outputs(m, t_out, Y)
    t3 = time.perf_counter()
    return out, {"equilibrium_s": t1 - t0, "integration_s": t2 - t1, "post_s": t3 - t2,
                 "rhs_evaluations": nfev, "jacobian_evaluations": njev}


def write_csv(path, out):
    cols = ["t"] + CHANNELS
    data = np.column_stack([out[c] for c in cols]).tolist()
    with open(path, "w") as f:
        f.write(",".join(cols) + "\n")
        f.write("\n".join(",".join(map(repr, row)) for row in data))
        f.write("\n")


# --------------------------------------------------------------------------
# 4. Accuracy
# --------------------------------------------------------------------------

def load_reference():
    with open(REFERENCE_CSV) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(REFERENCE_CSV, delimiter=",", skiprows=1)
    with open(REFERENCE_JSON) as f:
        switches = np.array(json.load(f)["switch_times_s"])
    return {h: data[:, i] for i, h in enumerate(header)}, switches


def deviations(columns, ref, switches, window=20e-6):
    """Per channel max |x − reference| / range(reference), leaving out
    samples within `window` of a switch time. `columns`: dict of arrays at
    the reference's times."""
    t = ref["t"]
    if len(columns["t"]) != len(t) or np.max(np.abs(columns["t"] - t)) > 1e-9:
        raise ValueError("output times differ from the reference's")
    keep = np.min(np.abs(t[:, None] - switches[None, :]), axis=1) >= window
    dev = {}
    for c in CHANNELS:
        r = ref[c]
        rng = r.max() - r.min()
        d = np.max(np.abs(np.asarray(columns[c])[keep] - r[keep]))
        dev[c] = float(d / rng if rng > 0 else d)
    return dev


def worst(dev):
    c = max(dev, key=dev.get)
    return c, float(dev[c])


# --------------------------------------------------------------------------
# 5. Timing and the command line
# --------------------------------------------------------------------------

def best_of(fn, repeats):
    best = None
    for _ in range(repeats):
        r = fn()
        best = r if best is None else {k: min(best[k], r[k]) if k.endswith("_s") else r[k] for k in r}
    return best


def rhs_time(m, q0, n=20000):
    """One right-hand side at a state of the run (the equilibrium, moving),
    called as solve_ivp calls it (a numpy array in, a list out)."""
    import timeit
    y = np.concatenate([q0, np.array([0.01, 0.002, -0.003, 0.004, -0.005])])
    f = m.rhs
    return min(timeit.repeat(lambda: f(1.05, y), number=n, repeat=5)) / n


def process_time(args, repeats):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = subprocess.run(args, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        if r.returncode != 0:
            sys.exit(f"{' '.join(args)} failed:\n{r.stderr}")
        best = min(best, dt)
    return best


def search(m, ref, switches, accuracy, methods=METHODS, rtols=RTOLS, atol_ratios=ATOL_RATIOS, log=sys.stderr):
    """Every method × tolerance: the deviation and the time of one run
    (best of 3 for those that meet `accuracy`). Returns the list of rows."""
    rows = []
    for method in methods:
        for ratio in atol_ratios:
            for rtol in rtols:
                atol = float(f"{rtol * ratio:.3g}")
                try:
                    out, tm = run_once(m, method, rtol, atol)
                except RuntimeError as e:
                    print(f"  {method:6} rtol {rtol:.0e} atol {atol:.0e}: {e}", file=log)
                    continue
                ch, dv = worst(deviations(out, ref, switches))
                ok = bool(dv <= accuracy)
                if ok:
                    tm = best_of(lambda: run_once(m, method, rtol, atol)[1], 3)
                total = tm["equilibrium_s"] + tm["integration_s"] + tm["post_s"]
                rows.append({"method": method, "rtol": rtol, "atol": atol, "worst_channel": ch, "worst": dv,
                             "ok": ok, "total_s": total, **tm})
                print(f"  {method:6} rtol {rtol:.0e} atol {atol:.0e}: worst {dv:.2e} ({ch:11}) "
                      f"{'meets' if ok else 'misses'} X; {total * 1e3:7.1f} ms, {tm['rhs_evaluations']} rhs",
                      file=log, flush=True)
                if ok:
                    break  # tighter ones only cost more
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default=os.path.join(MODEL, "curb.json"))
    ap.add_argument("--accuracy", type=float, default=1e-4,
                    help="every channel within this fraction of the reference channel's range (default 1e-4)")
    ap.add_argument("--method", choices=METHODS)
    ap.add_argument("--rtol", type=float)
    ap.add_argument("--atol", type=float)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--run-only", action="store_true",
                    help="run the manoeuvre once with the cached module (needs --method/--rtol/--atol)")
    ap.add_argument("--out", help="write the SPEC §6 time series here (CSV)")
    ap.add_argument("--regen", action="store_true", help="regenerate the cached module")
    ap.add_argument("--no-process", action="store_true", help="skip timing the --run-only process")
    a = ap.parse_args()
    told = a.method is not None
    if told and (a.rtol is None or a.atol is None):
        ap.error("--method needs --rtol and --atol")

    if a.run_only:
        if not told:
            ap.error("--run-only needs --method, --rtol and --atol")
        gen, _, _ = load_generated(run_only=True)
        m = Setup(gen, a.scenario)
        out, tm = run_once(m, a.method, a.rtol, a.atol)
        if a.out:
            t0 = time.perf_counter()
            write_csv(a.out, out)
            tm["write_s"] = time.perf_counter() - t0
        print(json.dumps({k: (float(v) if k.endswith("_s") else int(v)) for k, v in tm.items()}))
        return

    if a.regen:
        path = os.path.join(CACHE, f"medium_awp_gen_{cache_key()}.py")
        if os.path.exists(path):
            os.remove(path)
    gen, gen_path, codegen_s = load_generated()
    m = Setup(gen, a.scenario)
    ref, switches = load_reference()
    # Warm-up (imports, caches) before anything is timed.
    run_once(m, "RK45", 1e-5, 1e-7)

    if told:
        method, rtol, atol = a.method, a.rtol, a.atol
        rows = []
    else:
        print(f"searching the fastest settings with every channel within {a.accuracy:g} of its range:",
              file=sys.stderr)
        rows = search(m, ref, switches, a.accuracy)
        good = [r for r in rows if r["ok"]]
        if not good:
            sys.exit(f"no method and tolerance tried meets {a.accuracy:g}")
        pick = min(good, key=lambda r: r["total_s"])
        method, rtol, atol = pick["method"], pick["rtol"], pick["atol"]
        print(f"picked {method} rtol {rtol:g} atol {atol:g}", file=sys.stderr)

    out, _ = run_once(m, method, rtol, atol)
    dev = deviations(out, ref, switches)
    ch, dv = worst(dev)
    tm = best_of(lambda: run_once(m, method, rtol, atol)[1], a.repeats)
    tm1 = best_of(lambda: run_once(m, method, rtol, atol, rate=1.0)[1], a.repeats)
    t_rhs = rhs_time(m, equilibrium(m)[0])
    pin_mx = max(float(np.max(np.abs(out["pin_f_Mx"]))), float(np.max(np.abs(out["pin_r_Mx"]))))
    eq = out["q_ddot"][:, 0]
    proc = proc_csv = None
    dev_csv = dev
    if not a.no_process:
        tmp_csv = os.path.join(CACHE, "run_only_timeseries.csv")
        cmd = [sys.executable, os.path.abspath(__file__), "--run-only", "--scenario", a.scenario,
               "--method", method, "--rtol", repr(rtol), "--atol", repr(atol)]
        proc = process_time(cmd, 5)
        proc_csv = process_time(cmd + ["--out", tmp_csv], 5)
        with open(tmp_csv) as f:
            header = f.readline().strip().split(",")
        written = np.loadtxt(tmp_csv, delimiter=",", skiprows=1)
        dev_csv = deviations({h: written[:, i] for i, h in enumerate(header)}, ref, switches)
        os.remove(tmp_csv)

    print(f"\nsettings: solve_ivp {method} rtol {rtol:g} atol {atol:g}, piecewise between "
          f"{len(m.breakpoints())} road breakpoints, no event location")
    meets = dv <= a.accuracy and max(dev_csv.values()) <= a.accuracy
    print(f"accuracy: worst channel {ch} at {dv:.3e} of its range (target {a.accuracy:g}: "
          f"{'met' if meets else 'MISSED'}); written CSV worst {max(dev_csv.values()):.3e}")
    for c in CHANNELS:
        print(f"  {c:12} {dev[c]:.3e}")
    print(f"equilibrium      {tm['equilibrium_s'] * 1e3:9.3f} ms  (|q̈(0)| = {np.max(np.abs(eq)):.1e})")
    print(f"integration 1kHz {tm['integration_s'] * 1e3:9.3f} ms  ({tm['rhs_evaluations']} rhs)")
    print(f"integration 1Hz  {tm1['integration_s'] * 1e3:9.3f} ms  ({tm1['rhs_evaluations']} rhs)")
    print(f"post-processing  {tm['post_s'] * 1e3:9.3f} ms  ({len(out['t'])} rows, all channels; "
          f"pin moment about the pivot axis ≤ {pin_mx:.1e} N·m, zero as SPEC says)")
    print(f"one rhs          {t_rhs * 1e6:9.3f} µs")
    if proc is not None:
        print(f"process          {proc * 1e3:9.1f} ms  (--run-only, best of 5; {proc_csv * 1e3:.1f} ms with --out, "
              f"writing the CSV)")
    result = {"method": method, "rtol": rtol, "atol": atol, "accuracy_target": a.accuracy,
              "meets_target": meets, "worst_channel": ch, "worst_deviation": dv, "deviations": dev,
              "equilibrium_s": tm["equilibrium_s"], "integration_s": tm["integration_s"],
              "integration_1hz_s": tm1["integration_s"], "post_s": tm["post_s"],
              "total_s": tm["equilibrium_s"] + tm["integration_s"] + tm["post_s"],
              "rhs_evaluations": tm["rhs_evaluations"], "rhs_evaluations_1hz": tm1["rhs_evaluations"],
              "jacobian_evaluations": tm["jacobian_evaluations"], "rhs_s": t_rhs,
              "process_s": proc, "process_csv_s": proc_csv, "codegen_s": codegen_s,
              "derivation_s": gen.DERIVATION_S, "generated_module": os.path.relpath(gen_path, ROOT),
              "search": rows}
    print(json.dumps(result))
    if not meets:
        sys.exit(1)


if __name__ == "__main__":
    main()
