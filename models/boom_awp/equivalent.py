"""How models/boom_awp/equivalent.json was derived (plain Python, no packages).

Given the turntable, boom, fly, platform and payload and a pose, the chassis
is whatever makes the whole suspended mass exactly medium_awp's: mass
8000 kg, CoG at the chassis reference point O, inertia SPEC §2's tensor. The
combination repeats what the model's derivation folds (rotated tensors,
parallel axes); the test in tests/tests/boom_awp.rs checks the result
against `awp mass-properties`, independently of this script.

    python3 models/boom_awp/equivalent.py          # prints the chassis group
"""
import json
import math
import sys


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def apply(r, v):
    return [sum(r[i][k] * v[k] for k in range(3)) for i in range(3)]


def add(*vs):
    return [sum(v[i] for v in vs) for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def parallel(m, d):
    """m·(|d|²·E − d·dᵀ): the parallel-axis term for an offset d."""
    dd = sum(x * x for x in d)
    return [[m * ((dd if i == j else 0.0) - d[i] * d[j]) for j in range(3)] for i in range(3)]


def placed_parts(p):
    """Each part but the chassis as (mass, cog, inertia about its cog), in chassis axes."""
    pose, tt, boom = p["pose"], p["turntable"], p["boom"]
    ry, rz = rot_y(pose["slew"]), rot_z(pose["luff"])
    r_boom = mul(ry, rz)
    foot = add(tt["slew_axis"], apply(ry, boom["foot"]))
    tip = add(foot, apply(r_boom, [boom["length"] + pose["extension"], 0.0, 0.0]))
    fly_at = add(foot, apply(r_boom, [pose["extension"], 0.0, 0.0]))
    zero = [[0.0] * 3 for _ in range(3)]
    frames = [
        ("turntable", tt["slew_axis"], ry),
        ("boom", foot, r_boom),
        ("fly", fly_at, r_boom),
        ("platform", tip, ry),
        ("payload", tip, ry),
    ]
    parts = []
    for name, at, r in frames:
        g = p[name]
        inertia = g.get("inertia", zero)
        parts.append((g["mass"], add(at, apply(r, g["cog"])), mul(mul(r, inertia), transpose(r))))
    return parts


def chassis_for(p, mass, inertia):
    """The chassis group that makes the total (mass, CoG at O, inertia about O)."""
    parts = placed_parts(p)
    m_c = mass - sum(m for m, _, _ in parts)
    cog = [-sum(m * c[i] for m, c, _ in parts) / m_c for i in range(3)]
    rest = [row[:] for row in inertia]
    for m, c, i_c in parts + [(m_c, cog, [[0.0] * 3 for _ in range(3)])]:
        term = parallel(m, c)
        for a in range(3):
            for b in range(3):
                rest[a][b] -= i_c[a][b] + term[a][b]
    return m_c, cog, rest


def main():
    here = sys.argv[1] if len(sys.argv) > 1 else "models/boom_awp/equivalent.json"
    with open(here) as f:
        p = json.load(f)
    target = [[6000.0, -800.0, 0.0], [-800.0, 14000.0, 0.0], [0.0, 0.0, 12000.0]]
    m_c, cog, inertia = chassis_for(p, 8000.0, target)
    print(json.dumps({"mass": m_c, "cog": cog, "inertia": inertia}))


if __name__ == "__main__":
    main()
