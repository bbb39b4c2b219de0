"""awp from Python: the command line's numbers (bit for bit), the curb
run against the independent reference solution, and every mistake an
`awp.AwpError` with the command line's message."""

import json
import math
import threading
import time

import numpy as np
import pytest

import awp
from conftest import MODELS, load_json, read_csv

# Channels that differ between two runs of the same scenario: timings.
TIMINGS = {"wall_time_s", "compute_time_s", "write_time_s"}


def without_timings(summary):
    return {k: v for k, v in summary.items() if k not in TIMINGS}


def test_models_lists_the_compiled_in_machines():
    models = {m["name"]: m for m in awp.models()}
    assert "medium_awp" in models
    m = models["medium_awp"]
    assert m["coordinates"] == ["y", "phi", "theta", "alpha_f", "alpha_r"]
    assert len(m["coordinate_units"]) == 5
    assert "tyre.k_t" in m["parameters"]


def test_simulate_gives_the_command_lines_numbers_bit_for_bit(tmp_path, awp_cli, curb):
    run = awp.simulate(curb)
    awp_cli("simulate", curb, "--out", tmp_path / "r", "--no-plots")
    header, columns = read_csv(tmp_path / "r" / "timeseries.csv")
    assert np.array_equal(run.t, np.array(columns["t"]))
    assert list(run.channels) == [h for h in header if h != "t"]
    for name, values in run.channels.items():
        assert isinstance(values, np.ndarray) and values.dtype == np.float64
        assert np.array_equal(values, np.array(columns[name])), name
    summary = load_json(tmp_path / "r" / "summary.json")
    assert without_timings(run.summary) == without_timings(summary)
    assert run.events == summary["events"]
    assert run.equilibrium == summary["equilibrium"]
    assert "medium_awp" in repr(run) and "5001 rows" in repr(run)


def test_the_curb_run_is_within_a_tenth_of_a_percent_of_the_reference(curb):
    run = awp.simulate(curb)
    _, ref = read_csv(MODELS / "medium_awp" / "reference" / "curb_timeseries.csv")
    assert np.array_equal(run.t, np.array(ref["t"]))
    checked = 0
    for name, values in ref.items():
        if name == "t":
            continue
        r = np.array(values)
        span = r.max() - r.min()
        worst = np.abs(run.channels[name] - r).max() / span
        assert worst < 1e-3, f"{name}: {worst:.2e} of its range"
        checked += 1
    assert checked == 26


def test_a_scenario_dict_runs_as_its_file_does(curb, tmp_path, awp_cli):
    scenario = json.loads(curb.read_text())
    scenario["t_end"] = 1.0
    run = awp.simulate(scenario, base_dir=curb.parent)
    assert run.t[-1] == 1.0 and len(run.t) == 1001
    # The same dict written as a file beside the curb, run by the CLI.
    path = curb.parent / f".dict_scenario_{tmp_path.name}.json"
    try:
        path.write_text(json.dumps(scenario))
        awp_cli("simulate", path, "--out", tmp_path / "r", "--no-plots")
    finally:
        path.unlink()
    _, columns = read_csv(tmp_path / "r" / "timeseries.csv")
    assert np.array_equal(run.t, np.array(columns["t"]))
    for name, values in run.channels.items():
        assert np.array_equal(values, np.array(columns[name])), name


def test_equilibrium_modes_and_inspect_are_the_command_lines(awp_cli, curb, tmp_path):
    params = MODELS / "medium_awp" / "medium_awp.json"
    assert awp.equilibrium(curb) == json.loads(awp_cli("equilibrium", curb))
    assert awp.modes(params) == json.loads(awp_cli("modes", params))
    eq = awp.equilibrium(curb)
    q = list(eq["q"].values())
    got = awp.inspect(curb, 0.0, q)
    assert len(got["q_ddot"]) == 5
    assert max(abs(a) for a in got["q_ddot"]) < 1e-6
    with_rates = awp.inspect(curb, 0.5, q, [0.1, 0.0, 0.0, 0.0, 0.0])
    assert with_rates["q_dot"][0] == 0.1
    state = tmp_path / "state.json"
    state.write_text(json.dumps({"t": 0.5, "q": q, "q_dot": [0.1, 0.0, 0.0, 0.0, 0.0]}))
    assert with_rates == json.loads(awp_cli("inspect", curb, "--state", state))


def test_sweep_figures_are_arrays_per_case(curb, tmp_path, awp_cli):
    sweep = {
        "base": str(curb),
        "vary": {"speed": {"values": [1.0, 1.5]}, "parameters.tyre.k_t": {"range": [4e5, 6e5], "steps": 2}},
        "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7},
    }
    result = awp.sweep(sweep, threads=2)
    assert result["total_cases"] == 4
    assert result["status"] == ["ok"] * 4
    assert list(result["case"]) == [0, 1, 2, 3]
    fmax = result["figures"]["F_fl_max"]
    assert fmax.shape == (4,) and np.all(fmax > 1e4)
    path = tmp_path / "sweep.json"
    path.write_text(json.dumps(sweep))
    awp_cli("sweep", path, "--out", tmp_path / "s")
    header, columns = read_csv_sweep(tmp_path / "s" / "sweep.csv")
    assert set(result["figures"]) == set(header) - {"case", "status", "speed", "parameters.tyre.k_t"}
    for name, values in result["figures"].items():
        assert np.array_equal(values, np.array(columns[name])), name
    for name, values in result["parameters"].items():
        assert np.array_equal(values, np.array(columns[name])), name


def read_csv_sweep(path):
    """sweep.csv has a text column (status): numbers elsewhere."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    columns = {h: [] for h in header}
    for line in lines[1:]:
        for h, x in zip(header, line.split(",")):
            columns[h].append(x if h == "status" else float(x))
    return header, columns


def test_compare_a_run_with_itself_and_with_the_reference(curb, tmp_path, awp_cli):
    run = awp.simulate(curb)
    same = awp.compare(run, run, iso_rate=1000)
    assert same["F_fl"]["nrmse"] == 0.0
    assert same["F_fl"]["iso18571"]["rating"] == 1.0
    reference = MODELS / "medium_awp" / "reference" / "curb_timeseries.csv"
    got = awp.compare(run, reference, iso_rate=1000, channels=["F_fl", "M_f"])
    assert set(got) == {"F_fl", "M_f"}
    assert got["F_fl"]["nrmse"] < 1e-6
    awp_cli("simulate", curb, "--out", tmp_path / "r", "--no-plots")
    awp_cli("compare", tmp_path / "r", reference, "--iso-rate", "1000", "--channels", "F_fl,M_f",
            "--out", tmp_path / "c", "--no-plots")
    assert got == load_json(tmp_path / "c" / "compare.json")
    # A dict of arrays as the reference, scaled by a map.
    scaled = {"t": run.t, "force": run.channels["F_fl"] / 1000.0}
    got = awp.compare(run, scaled, map={"force": {"channel": "F_fl", "scale": 1000.0}}, iso_rate=1000)
    assert list(got) == ["F_fl"] and got["F_fl"]["nrmse"] < 1e-15


def test_bad_input_raises_awp_error_with_the_command_lines_message(curb, tmp_path):
    assert issubclass(awp.AwpError, ValueError)
    with pytest.raises(awp.AwpError, match="unknown model `nope`; the known models are"):
        awp.simulate({"model": "nope", "parameters": {}, "t_end": 1, "output_rate_hz": 10})
    with pytest.raises(awp.AwpError, match="cannot read .*missing.json"):
        awp.simulate(tmp_path / "missing.json")
    bad = json.loads(curb.read_text())
    bad["t_end"] = -1.0
    with pytest.raises(awp.AwpError, match="t_end"):
        awp.simulate(bad, base_dir=curb.parent)
    bad["t_end"] = math.nan
    with pytest.raises(awp.AwpError, match=r"<scenario>: at `t_end`: NaN is not a finite number"):
        awp.simulate(bad, base_dir=curb.parent)
    bad = json.loads(curb.read_text())
    bad["speed"] = "fast"
    with pytest.raises(awp.AwpError, match=r"<scenario>: at `speed`"):
        awp.simulate(bad, base_dir=curb.parent)
    with pytest.raises(TypeError, match="expected a path"):
        awp.simulate(42)
    with pytest.raises(awp.AwpError, match="expected 5 values"):
        awp.inspect(curb, 0.0, [0.0, 0.0])
    with pytest.raises(awp.AwpError, match="no `t`"):
        awp.compare({"x": [1.0, 2.0]}, {"x": [1.0, 2.0]})
    with pytest.raises(awp.AwpError, match="repeats the row before"):
        awp.compare({"t": [0.0, 0.0], "x": [1.0, 2.0]}, {"t": [0.0, 1.0], "x": [1.0, 2.0]})
    with pytest.raises(awp.AwpError, match="threads=0: expected a number of worker threads from 1 to 1024"):
        awp.sweep({"base": str(curb), "vary": {"speed": {"values": [1.0]}}}, threads=0)


def ticks_for(seconds):
    """How often this loop turns in `seconds` on its own."""
    end = time.perf_counter() + seconds
    ticks = 0
    while time.perf_counter() < end:
        ticks += 1
    return ticks / seconds


def test_long_runs_release_the_gil(curb):
    """While a simulation runs in one thread, Python goes on in another:
    a call that held the GIL would let the loop below turn for one switch
    interval (5 ms) of the whole run only."""
    scenario = json.loads(curb.read_text())
    scenario["t_end"] = 100.0
    done = threading.Event()
    result = {}

    def work():
        result["run"] = awp.simulate(scenario, base_dir=curb.parent)
        done.set()

    rate = ticks_for(0.05)
    worker = threading.Thread(target=work)
    ticks = 0
    started = time.perf_counter()
    worker.start()
    while not done.is_set():
        time.perf_counter()
        ticks += 1
    elapsed = time.perf_counter() - started
    worker.join()
    assert len(result["run"].t) == 100001
    assert elapsed > 0.05, "too short a run to tell"
    assert ticks > 0.25 * rate * elapsed, (ticks, rate, elapsed)


def test_to_pandas_indexes_by_time(curb):
    pandas = pytest.importorskip("pandas")
    run = awp.simulate(curb)
    frame = run.to_pandas()
    assert isinstance(frame, pandas.DataFrame)
    assert frame.index.name == "t" and len(frame) == 5001
    assert np.array_equal(frame["F_fl"].to_numpy(), run.channels["F_fl"])


def test_numpy_values_in_a_dict_are_numbers_and_bad_ones_are_named(curb):
    scenario = json.loads(curb.read_text())
    scenario.update(t_end=np.float32(0.5), output_rate_hz=np.int64(100), speed=np.float64(1.5))
    q = list(awp.equilibrium(curb)["q"].values())
    scenario["start"] = {"q": np.array(q), "q_dot": np.zeros(5)}
    run = awp.simulate(scenario, base_dir=curb.parent)
    assert len(run.t) == 51
    scenario["t_end"] = math.inf
    with pytest.raises(awp.AwpError, match=r"<scenario>: at `t_end`: inf is not a finite number"):
        awp.simulate(scenario, base_dir=curb.parent)
    scenario["t_end"] = 10**400
    with pytest.raises(awp.AwpError, match=r"at `t_end`: the integer .* is beyond 64 bits"):
        awp.simulate(scenario, base_dir=curb.parent)
    scenario["t_end"] = 1.0
    scenario["road"]["left"]["H"] = object()
    with pytest.raises(awp.AwpError, match=r"at `road.left.H`: a object is not a JSON value"):
        awp.simulate(scenario, base_dir=curb.parent)
    assert awp.simulate(str(curb).encode()).t[-1] == 5.0


def test_a_run_too_large_for_memory_is_refused_before_it_starts(curb):
    scenario = json.loads(curb.read_text())
    scenario.update(t_end=1.0, output_rate_hz=9.9e7)
    with pytest.raises(awp.AwpError, match=r"would take .* GB of memory, over the 4 GB"):
        awp.simulate(scenario, base_dir=curb.parent)


def test_ctrl_c_stops_a_long_run(curb):
    import os
    import signal

    scenario = json.loads(curb.read_text())
    scenario.update(t_end=10.0, integrator={"method": "rk4", "step": 1e-6})
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        awp.simulate(scenario, base_dir=curb.parent)
    timer.join()
    # 10⁷ steps would take half a minute: stopped within a second of the
    # interrupt.
    assert time.perf_counter() - started < 1.5


def test_a_runs_warnings_are_python_warnings(curb):
    scenario = json.loads(curb.read_text())
    scenario.update(t_end=0.5, integrator={"method": "dormand_prince", "rtol": 0.05, "atol": 1e-6})
    with pytest.warns(UserWarning, match="rtol"):
        awp.simulate(scenario, base_dir=curb.parent)


def test_a_loose_sweep_integrator_is_one_python_warning(curb):
    sweep = {
        "base": str(curb),
        "vary": {"speed": {"values": [1.0, 1.5]}},
        "integrator": {"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-4},
    }
    with pytest.warns(UserWarning, match="`atol` 1e-4 m or rad is loose") as caught:
        result = awp.sweep(sweep, threads=2)
    assert result["status"] == ["ok"] * 2
    assert len([w for w in caught if "is loose" in str(w.message)]) == 1


def test_sweep_and_compare_mistakes(curb):
    with pytest.raises(awp.AwpError, match=r"every case of the sweep failed; case 0: "):
        awp.sweep({"base": str(curb), "vary": {"t_end": {"values": [-1.0, -2.0]}}})
    with pytest.raises(awp.AwpError, match=r"threads=-1: expected"):
        awp.sweep({"base": str(curb), "vary": {"speed": {"values": [1.0]}}}, threads=-1)
    data = {"t": [0.0, 1.0, 2.0], "x": [1.0, 2.0, 3.0]}
    with pytest.raises(awp.AwpError, match=r"`x.channel`: `t` is the time's name"):
        awp.compare(data, data, map={"x": {"channel": "t"}})


def test_fatigue_is_the_command_lines(curb, tmp_path, awp_cli):
    run = awp.simulate(curb)
    got = awp.fatigue(run, channels=["pin_f_Fy", "F_fl"])
    awp_cli("simulate", curb, "--out", tmp_path / "r", "--no-plots")
    awp_cli("fatigue", tmp_path / "r", "--channels", "pin_f_Fy,F_fl", "--out", tmp_path / "f")
    assert got == load_json(tmp_path / "f" / "fatigue.json")
    history = {"t": list(range(9)), "load": [-2, 1, -3, 5, -1, 3, -4, 4, -2]}
    astm = awp.fatigue(history, m=[3.0], n_eq=10.0)["load"]
    assert astm["total_cycles"] == 4.0
    assert abs(astm["del"]["3"] - (1094 / 10) ** (1 / 3)) < 1e-12
    with pytest.raises(awp.AwpError, match="m: a Wöhler slope must be a positive number, found -1"):
        awp.fatigue(history, m=[-1.0])


def test_mass_properties_and_loadcases_are_the_command_lines(tmp_path, awp_cli):
    params = MODELS / "medium_awp" / "medium_awp.json"
    assert awp.mass_properties(params) == json.loads(awp_cli("mass-properties", params))
    cases = MODELS / "medium_awp" / "loadcases.json"
    got = awp.loadcases(cases, threads=2)
    awp_cli("loadcases", cases, "--out", tmp_path / "lc")
    assert got["envelope"] == load_json(tmp_path / "lc" / "envelope.json")
    assert [c["name"] for c in got["cases"]] == list(json.loads(cases.read_text())["cases"])
    assert all(c["status"] == "ok" for c in got["cases"])
    with pytest.raises(awp.AwpError, match="cannot read"):
        awp.loadcases(tmp_path / "missing.json")
