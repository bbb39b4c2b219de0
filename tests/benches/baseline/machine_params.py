"""The reference machine's parameter file as the flat vector of symbols the
baseline's generated code takes (no SymPy: fast_pipeline.py --run-only and
medium_awp.py both read it)."""


def params_vector(names, p):
    """The values of the symbols `names` from the parameter file `p` (a dict)."""
    v = {"g": p["g"], "m_sm": p["sm"]["mass"], "H": p["sm"]["H_cg"], "m_fa": p["fa"]["mass"],
         "m_ra": p["ra"]["mass"], "e_w": p["wheels"]["e_w"], "track": p["wheels"]["track"]}
    for b in ("sm", "fa", "ra"):
        I = p[b]["inertia"]
        for k, (r, c) in {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "yz": (1, 2), "zx": (2, 0)}.items():
            v[f"I_{b}_{k}"] = I[r][c]
    for b in ("fa", "ra"):
        for w, key in (("p", "pivot"), ("c", "cog")):
            for i, c in enumerate("xyz"):
                v[f"{b}_{w}{c}"] = p[b][key][i]
    return [float(v[n]) for n in names]
