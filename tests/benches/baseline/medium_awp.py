"""The reference machine `medium_awp` (SPEC.md) derived with
sympy.physics.mechanics and integrated with SciPy's solve_ivp: the baseline
that awp is measured against, and an independent cross-check of it.

    python medium_awp.py PARAMS.json SCENARIO.json OUT.csv

prints a JSON line with the timings: derivation (symbolic + lambdify), one
right-hand-side evaluation, the whole manoeuvre.
"""

import json
import math
import sys
import time
import timeit

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from machine_params import params_vector
from sympy.physics.mechanics import (LagrangesMethod, Lagrangian, Point,
                                     ReferenceFrame, RigidBody,
                                     dynamicsymbols, inertia)


def symbolic():
    """Lagrange's equations of SPEC §2, symbolically: a dict with the
    frames, points, bodies, the mass matrix M, the forcing (= −h), the
    wheel-centre heights and their Jacobian, in the dynamic symbols q(t)
    and the parameter symbols P (names in `names`)."""
    q = dynamicsymbols("y phi theta alpha_f alpha_r")
    y, phi, theta, af, ar = q
    qd = [v.diff() for v in q]
    names = ["g", "m_sm", "H", "m_fa", "m_ra", "e_w", "track"]
    names += [f"I_{b}_{k}" for b in ("sm", "fa", "ra") for k in ("xx", "yy", "zz", "xy", "yz", "zx")]
    names += [f"{b}_{w}{c}" for b in ("fa", "ra") for w in ("p", "c") for c in "xyz"]
    P = {n: sp.Symbol(n) for n in names}

    N = ReferenceFrame("N")  # ground: x forward, y up, z right
    A = N.orientnew("A", "Axis", [theta, N.z])  # R_sm = Rz(theta)·Rx(phi)
    SM = A.orientnew("SM", "Axis", [phi, A.x])
    O = Point("O")
    O.set_vel(N, 0)
    g_sm = O.locatenew("Gsm", (P["H"] + y) * N.y)
    g_sm.set_vel(N, g_sm.pos_from(O).dt(N))
    bodies = [RigidBody("sm", g_sm, SM, P["m_sm"],
                        (inertia(SM, *[P[f"I_sm_{k}"] for k in ("xx", "yy", "zz", "xy", "yz", "zx")]), g_sm))]
    g_sm_pot = P["m_sm"] * P["g"] * g_sm.pos_from(O).dot(N.y)
    potential = g_sm_pot
    wheels = []
    axles = {}
    for b, angle in (("fa", af), ("ra", ar)):
        F = SM.orientnew(b.upper(), "Axis", [angle, SM.x])
        pivot = g_sm.locatenew(b + "p", P[f"{b}_px"] * SM.x + P[f"{b}_py"] * SM.y + P[f"{b}_pz"] * SM.z)
        cog = pivot.locatenew(b + "c", P[f"{b}_cx"] * F.x + P[f"{b}_cy"] * F.y + P[f"{b}_cz"] * F.z)
        cog.set_vel(N, cog.pos_from(O).dt(N))
        m = P[f"m_{b}"]
        I = inertia(F, *[P[f"I_{b}_{k}"] for k in ("xx", "yy", "zz", "xy", "yz", "zx")])
        bodies.append(RigidBody(b, cog, F, m, (I, cog)))
        potential += m * P["g"] * cog.pos_from(O).dot(N.y)
        axles[b] = {"frame": F, "pivot": pivot, "cog": cog, "mass": m, "inertia": I, "wheels": []}
        for side in (-1, 1):
            w = pivot.locatenew("w", -P["e_w"] * F.y + side * P["track"] / 2 * F.z)
            wheels.append(w.pos_from(O).dot(N.y))
            axles[b]["wheels"].append(w)
    for body in bodies:
        body.potential_energy = 0
    L = Lagrangian(N, *bodies) - potential
    lm = LagrangesMethod(L, q, frame=N)
    lm.form_lagranges_equations()
    M = lm.mass_matrix
    forcing = lm.forcing  # = −h (no forces given)
    yw = sp.Matrix(wheels)
    Jw = yw.jacobian(q)
    return {"q": q, "qd": qd, "names": names, "P": P, "N": N, "SM": SM, "O": O, "g_sm": g_sm,
            "axles": axles, "M": M, "forcing": forcing, "yw": yw, "Jw": Jw}


def derive():
    """Lagrange's equations of SPEC §2 (`symbolic`), lambdified: functions
    of (q, qd, p) with p the flat parameter vector."""
    s = symbolic()
    q, qd, names, P = s["q"], s["qd"], s["names"], s["P"]
    M, forcing, yw, Jw = s["M"], s["forcing"], s["yw"], s["Jw"]
    qs = sp.symbols("q0:5")
    qds = sp.symbols("qd0:5")
    sub = dict(zip(qd, qds))
    sub.update(dict(zip(q, qs)))
    params = [P[n] for n in names]

    def lam(expr):
        # Scalar math for the entries, nested lists for the matrices: the
        # fastest of lambdify's pure-Python backends for a 5×5 system.
        return sp.lambdify([qs, qds, params], expr.xreplace(sub),
                           modules=[{"ImmutableDenseMatrix": lambda rows: rows}, "math"], cse=True)

    return names, lam(M), lam(forcing), lam(yw), lam(Jw)


def curb(u, H, L, W):
    if u < 0 or u >= 2 * L + W:
        return 0.0, 0.0
    if u < L:
        a = math.pi * u / L
        return H * (1 - math.cos(a)) / 2, H * math.pi / (2 * L) * math.sin(a)
    if u < L + W:
        return H, 0.0
    a = math.pi * (u - L - W) / L
    return H * (1 + math.cos(a)) / 2, -H * math.pi / (2 * L) * math.sin(a)


class Machine:
    def __init__(self, p, scenario, fns, names):
        self.names, self.M, self.F, self.yw, self.Jw = names, *fns
        self.pv = params_vector(names, p)
        t = p["tyre"]
        self.k, self.c, self.r0 = t["k_t"], t["c_t"], t["R_0"]
        c = p["front_cylinders"]
        ap = math.pi * c["D"] ** 2 / 4
        ar = math.pi * (c["D"] ** 2 - c["d"] ** 2) / 4
        kc = c["beta"] * ap * ap / (ap * c["x_0"] + c["V_hose"])
        kt = c["beta"] * ar * ar / (ar * (c["S"] - c["x_0"]) + c["V_hose"])
        self.k_txx = kc * c["b_AB"] ** 2 + kt * c["b_CD"] ** 2
        self.c_txx = c["C_txx"]
        s = p["rear_stops"]
        self.a_s, self.k_c, self.c_c, self.c_p = s["A_S"], s["k_c"], s["c_c"], s["c_p"]
        self.v = scenario["speed"]
        self.x = [p["fa"]["pivot"][0]] * 2 + [p["ra"]["pivot"][0]] * 2
        road = scenario["road"]
        self.left = road["left"]
        self.right = road["right"]

    def road(self, i, t):
        prof = self.left if i % 2 == 0 else self.right
        if prof["type"] == "flat":
            return 0.0, 0.0
        h, s = curb(self.x[i] + self.v * t - prof["xi_0"], prof["H"], prof["L"], prof["W"])
        return h, self.v * s

    def loads(self, t, q, qd, mode):
        """Tyre forces and the two moments with the branches `mode`
        (None: the laws as SPEC writes them)."""
        yw = self.yw(q, qd, self.pv)
        J = np.array(self.Jw(q, qd, self.pv), dtype=float)
        ywd = J @ qd
        tyres = []
        for i in range(4):
            h, hd = self.road(i, t)
            d = h + self.r0 - yw[i][0]
            dd = hd - ywd[i]
            f = self.k * d + self.c * dd
            on = (d > 0 and f > 0) if mode is None else (mode[2 * i] and mode[2 * i + 1])
            tyres.append(f if on else 0.0)
        m_f = -self.k_txx * q[3] - self.c_txx * qd[3]
        dlt, r = q[4], qd[4]
        if mode is None:
            pen = abs(dlt) - self.a_s
            sg = math.copysign(1.0, dlt)
            mc = -sg * max(0.0, self.k_c * pen + self.c_c * sg * r) if pen > 0 else 0.0
        else:
            if (mode[8] or mode[9]) and mode[10]:
                sg = 1.0 if mode[8] else -1.0
                mc = -sg * (self.k_c * (sg * dlt - self.a_s) + self.c_c * sg * r)
            else:
                mc = 0.0
        m_r = mc - self.c_p * r
        return tyres, m_f, m_r, J

    def indicators(self, t, q, qd):
        yw = self.yw(q, qd, self.pv)
        J = np.array(self.Jw(q, qd, self.pv), dtype=float)
        ywd = J @ qd
        out = []
        for i in range(4):
            h, hd = self.road(i, t)
            d = h + self.r0 - yw[i][0]
            out += [d, self.k * d + self.c * (hd - ywd[i])]
        dlt, r = q[4], qd[4]
        out += [dlt - self.a_s, -dlt - self.a_s,
                self.k_c * (abs(dlt) - self.a_s) + self.c_c * math.copysign(1.0, dlt) * r
                if abs(dlt) > 0.5 * self.a_s else -self.k_c * self.a_s]
        return out

    def rhs(self, t, x, mode):
        q, qd = x[:5], x[5:]
        tyres, m_f, m_r, J = self.loads(t, q, qd, mode)
        Q = J.T @ np.array(tyres)
        Q[3] += m_f
        Q[4] += m_r
        M = np.array(self.M(q, qd, self.pv), dtype=float)
        F = np.array(self.F(q, qd, self.pv), dtype=float).ravel()
        return np.concatenate([qd, np.linalg.solve(M, F + Q)])


def equilibrium(m):
    q = np.zeros(5)
    for _ in range(50):
        mode = [v >= 0 for v in m.indicators(0.0, q, np.zeros(5))]
        r = m.rhs(0.0, np.concatenate([q, np.zeros(5)]), mode)[5:]
        Mq = np.array(m.M(q, np.zeros(5), m.pv), dtype=float)
        res = Mq @ r
        if np.max(np.abs(res)) < 1e-6:
            break
        Jac = np.zeros((5, 5))
        for j in range(5):
            e = 1e-7
            qp = q.copy()
            qp[j] += e
            rp = np.array(m.M(qp, np.zeros(5), m.pv), dtype=float) @ m.rhs(0.0, np.concatenate([qp, np.zeros(5)]), mode)[5:]
            Jac[:, j] = (rp - res) / e
        q = q - np.linalg.solve(Jac, res)
    return q


def simulate(m, t_end, rate, rtol, atol):
    """Integration restarted at every switch of a force law (terminal
    events, the branch frozen in between) and at the road's breakpoints,
    as the reference solution was computed."""
    x = np.concatenate([equilibrium(m), np.zeros(5)])
    t_out = np.arange(0, round(t_end * rate) + 1) / rate
    breaks = set()
    for prof in (m.left, m.right):
        if prof["type"] == "curb":
            for xi in (prof["xi_0"], prof["xi_0"] + prof["L"], prof["xi_0"] + prof["L"] + prof["W"],
                       prof["xi_0"] + 2 * prof["L"] + prof["W"]):
                for xw in m.x:
                    tb = (xi - xw) / m.v
                    if 0 < tb < t_end:
                        breaks.add(tb)
    stops = sorted(breaks) + [t_end]
    t, nfev, next_out = 0.0, 0, 0
    out_t, out_x = [], []
    mode = [v > 0 for v in m.indicators(t, x[:5], x[5:])]
    while t < t_end - 1e-12:
        stop = min(s for s in stops if s > t + 1e-12)
        events = []
        for k in range(11):
            def ev(tt, xx, k=k, positive=mode[k]):
                v = m.indicators(tt, xx[:5], xx[5:])[k]
                return v if positive else -v
            ev.terminal = True
            ev.direction = -1
            events.append(ev)
        frozen = list(mode)
        sol = solve_ivp(lambda tt, xx: m.rhs(tt, xx, frozen), (t, stop), x, method="DOP853",
                        rtol=rtol, atol=atol, events=events, dense_output=True)
        nfev += sol.nfev
        t_new, x_new = sol.t[-1], sol.y[:, -1]
        while next_out < len(t_out) and t_out[next_out] <= t_new + 1e-12:
            out_t.append(t_out[next_out])
            out_x.append(sol.sol(t_out[next_out]))
            next_out += 1
        t, x = t_new, x_new
        if sol.status == 1:
            for k, te in enumerate(sol.t_events):
                if len(te) and abs(te[0] - t) < 1e-12:
                    mode[k] = not mode[k]
        else:
            mode = [v > 0 for v in m.indicators(t, x[:5], x[5:])]
    return np.array(out_t), np.array(out_x), nfev


def main():
    params_path, scenario_path, out_path = sys.argv[1:4]
    rtol = float(sys.argv[4]) if len(sys.argv) > 4 else 1e-7
    atol = float(sys.argv[5]) if len(sys.argv) > 5 else 1e-9
    p = json.load(open(params_path))
    scenario = json.load(open(scenario_path))
    t0 = time.perf_counter()
    names, *fns = derive()
    t_derive = time.perf_counter() - t0
    m = Machine(p, scenario, fns, names)
    x = np.concatenate([np.full(5, 0.01), np.full(5, 0.1)])
    mode = [True] * 8 + [False, False, False]
    n = 2000
    t_rhs = timeit.timeit(lambda: m.rhs(0.0, x, mode), number=n) / n
    t0 = time.perf_counter()
    ts, xs, nfev = simulate(m, scenario["t_end"], scenario["output_rate_hz"], rtol, atol)
    t_sim = time.perf_counter() - t0
    with open(out_path, "w") as f:
        f.write("t,y,phi,theta,alpha_f,alpha_r,y_dot,phi_dot,theta_dot,alpha_f_dot,alpha_r_dot\n")
        for t, row in zip(ts, xs):
            f.write(",".join(repr(float(v)) for v in [t, *row]) + "\n")
    print(json.dumps({"derivation_s": t_derive, "rhs_s": t_rhs, "manoeuvre_s": t_sim,
                      "rhs_evaluations": nfev, "rows": len(ts)}))


if __name__ == "__main__":
    main()
