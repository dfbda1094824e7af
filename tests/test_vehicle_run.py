"""One vehicle run end to end (issue 5, part 4): config validation, the HDF5 schema of a real run,
the stop condition, and a run killed part-way.

The references are the issue's schema (every dataset with its unit, every root attribute), the
config file itself (the stored resolved config must reproduce the same configuration), and the
stop rule (the data end at the first output where the gap is below the skid clearance)."""
import json
import math
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import sigkill
from maglev_sym.cli import main
from maglev_sym.store import read_run, run_status
from maglev_sym.vehicle.config import config_from_dict, load_config
from maglev_sym.vehicle.run import run

REPO = Path(__file__).resolve().parents[1]
CASE1 = REPO / "studies" / "paper_case1.toml"
SCHEMA = {
    "time": "s", "gaps/vertical": "m", "gaps/lateral": "m", "gaps/vertical_rate": "m/s", "gaps/lateral_rate": "m/s",
    "magnets/current": "A", "magnets/voltage": "V", "magnets/lift": "N", "magnets/guidance": "N",
    "magnets/names": "1",
}
BODY = {"position": ("m", 3), "euler": ("1", 4), "velocity": ("m/s", 3), "angular_velocity": ("rad/s", 3),
        "acceleration": ("m/s^2", 3), "specific_force": ("m/s^2", 3)}
ATTRS = ("status", "config", "generated_hash", "package_version", "wall_time_s", "solver_stats",
         "max_constraint_drift")


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """1.5 s of paper case 1 on the irregular guideway (the fade-in starts at the front magnet)."""
    cfg = load_config(CASE1, {"run.duration": 1.5})
    path, res = run(cfg, tmp_path_factory.mktemp("run") / "case1.h5", log=lambda *_: None)
    return cfg, path, res


def test_schema_of_a_real_run(short_run):
    cfg, path, res = short_run
    assert res.ok, res.status
    n_t = len(res.t)
    with h5py.File(path, "r") as f:
        for name, unit in SCHEMA.items():
            assert f[name].attrs["unit"] == unit, name
            assert f[name].shape[0] == (4 if name == "magnets/names" else n_t)
        assert f["gaps/vertical"].shape == (n_t, 4)
        names = [n.decode() if isinstance(n, bytes) else n for n in f["magnets/names"][()]]
        assert names == ["bogie1/left/front", "bogie1/left/rear", "bogie1/right/front", "bogie1/right/rear"]
        assert set(f["bodies"]) == {"car", "bogie1_left", "bogie1_right"}
        for body in f["bodies"]:
            for key, (unit, width) in BODY.items():
                ds = f[f"bodies/{body}/{key}"]
                assert ds.shape == (n_t, width) and ds.attrs["unit"] == unit
        for key in ("s", "alignment/x", "alignment/curvature", "irregularity/fy_left", "irregularity/fz_right"):
            assert "unit" in f[f"guideway/{key}"].attrs
        for a in ATTRS:
            assert a in f.attrs, a
        assert f.attrs["status"] == "ok"
        stats = json.loads(f.attrs["solver_stats"])
        assert stats["n_steps"] > 0
        # the options the run used, the default max step and the BDF options among them (the resolved
        # config omits them)
        assert {k: stats[k] for k in ("reltol", "abstol", "max_step_size", "max_multistep_order",
                                      "nonlin_conv_coeff")} == cfg.integrator_options
        assert stats["max_step_size"] == pytest.approx(0.125 / cfg.run.speed) and "max_step" not in cfg.resolved["run"]
        assert 0 <= f.attrs["max_constraint_drift"] < 1e-6
        assert f.attrs["wall_time_s"] > 0
    # the stored config is complete: parsed back it is the same configuration
    again = config_from_dict(tomllib.loads(read_run(path).config))
    assert again.resolved == cfg.resolved
    # started in equilibrium: the irregularities fade in ahead of the vehicle, so the first outputs
    # sit at the nominal gap (an unfaded start closed the gap at t = 0.01 s)
    c = read_run(path).gaps["vertical"]
    assert np.abs(c[:5] - cfg.magnet.c0).max() < 1e-6
    assert np.abs(c - cfg.magnet.c0).max() > 1e-5      # and the irregularities do arrive


def test_specific_force_is_gravity_at_rest(short_run):
    # at t = 0 the car is in equilibrium: an accelerometer reads +g along its (level) z axis
    sf = read_run(short_run[1]).bodies["car"]["specific_force"][0]
    np.testing.assert_allclose(sf, [0, 0, 9.80665], atol=1e-6)


def test_stop_condition_keeps_the_data(tmp_path):
    skid = 0.00799          # 10 um below c0: the irregularities take the gap below it within the run
    cfg = load_config(CASE1, {"run.duration": 3.0, "stop.skid_clearance": skid})
    path, res = run(cfg, tmp_path / "stopped.h5", log=lambda *_: None)
    status = run_status(path)
    assert status.startswith("failed: vertical gap") and "skid clearance" in status
    rec = read_run(path)
    c = rec.gaps["vertical"].min(axis=1)
    assert rec.time[-1] < 3.0
    assert c[-1] < skid and (c[:-1] >= skid).all()     # stopped at the first violating output, data kept


def _cli(args, capsys):
    code = main([str(a) for a in args])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("overrides, field", [
    ({"run.speed_kmh": -30.0}, "run.speed_kmh"),
    ({"run.speed_kmh": math.nan}, "run.speed_kmh"),
    ({"run.sped_kmh": 30.0}, "run.sped_kmh"),
    ({"run.model": "train"}, "run.model"),
    ({"run.n_bogies": 9, "run.model": "car"}, "run.n_bogies"),
    ({"magnet.c0": -0.01}, "magnet.c0"),
    ({"vehicle.car_mas": 1.0}, "vehicle.car_mas"),
    ({"run.duration": 1e4}, "run.duration"),
    ({"stop.skid_clearance": 0.009}, "stop.skid_clearance"),
])
def test_config_errors_name_the_field(overrides, field):
    with pytest.raises(ValueError) as err:
        load_config(CASE1, overrides)
    assert str(err.value).startswith(field), str(err.value)


def test_config_error_from_the_guideway_and_missing_fields(tmp_path):
    gw = tomllib.loads((REPO / "studies" / "paper_case1_guideway.toml").read_text())
    gw["guideway"]["sections"][2]["radius"] = -180.0
    doc = {"run": {"speed_kmh": 30.0, "irregularities": False}, "guideway": gw["guideway"]}
    with pytest.raises(ValueError, match=r"^guideway\.sections\[2\]\.radius.*range"):
        config_from_dict(doc)
    with pytest.raises(ValueError, match=r"^run\.speed_kmh: is required"):
        config_from_dict({"run": {"guideway": str(REPO / "studies" / "paper_case1_guideway.toml")}})
    with pytest.raises(ValueError, match=r"^run\.guideway: file .* not found"):
        config_from_dict({"run": {"speed_kmh": 30.0, "guideway": "nowhere.toml"}}, base_dir=tmp_path)


def test_cli_bad_input_is_a_message_and_keeps_earlier_results(tmp_path, capsys):
    out = tmp_path / "earlier.h5"
    out.write_bytes(b"an earlier result")
    code, err = _cli(["run", CASE1, "-o", out, "--set", "run.speed_kmh=-1"], capsys)
    assert code == 2 and err.startswith("maglev-sym: error: run.speed_kmh") and "Traceback" not in err
    code, err = _cli(["run", CASE1, "-o", out, "--set", "nonsense"], capsys)
    assert code == 2 and "--set" in err
    code, err = _cli(["run", tmp_path / "missing.toml", "-o", out], capsys)
    assert code == 2 and "not found" in err
    assert out.read_bytes() == b"an earlier result"


def test_killed_run_leaves_the_earlier_file(tmp_path, short_run):
    """SIGKILL of `maglev-sym run` part-way: the earlier complete file under the name survives."""
    target = tmp_path / "case1.h5"
    target.write_bytes(short_run[1].read_bytes())
    before = target.read_bytes()
    proc = subprocess.Popen([sys.executable, "-m", "maglev_sym.cli", "run", str(CASE1), "-o", str(target),
                             "--set", "run.duration=36", "--set", "run.reltol=1e-10", "--set", "run.abstol=1e-12"],
                            cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT)
    # loading and the equilibrium take ~1 s; the run ~9 s at these tolerances on a quiet machine
    # (30 s at 1e-9 took 5 s): 2.5 s is part-way however fast the machine
    t0 = time.monotonic()
    sigkill(proc, lambda: time.monotonic() > t0 + 2.5)
    assert target.read_bytes() == before
    assert read_run(target).status == "ok"
