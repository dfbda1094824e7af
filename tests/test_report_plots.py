"""Run figures and summaries (issue 5 part 5); the figure's content was checked by eye once."""
import math

import numpy as np
import pytest
from test_store_hdf5 import synthetic_run

from maglev_sym.report.plots import plot_runs
from maglev_sym.report.summary import summary
from maglev_sym.store import write_run

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def two_runs(tmp_path):
    ok = write_run(tmp_path / "case1_irregular.h5", synthetic_run(seed=1))
    failed = synthetic_run(seed=2, n_t=251, t_end=2.5, status="failed: lateral offset 10.2 mm > 10 mm at t = 2.5 s")
    failed.gaps["lateral"][-20:] *= 2.6           # the run drifting out before the stop condition fired
    bad = write_run(tmp_path / "case1_smooth.h5", failed)
    return ok, bad


def test_plot_two_files_one_failed(two_runs, tmp_path):
    out = plot_runs(two_runs, tmp_path / "fig" / "gaps.png", labels=["with irregularities", "without"])
    data = out.read_bytes()
    assert data[:8] == PNG and len(data) > 50_000
    # default labels (file stems), a magnet subset, one panel
    out2 = plot_runs(two_runs, tmp_path / "lat.png", magnets="bogie1/left/*", panels=["lateral"])
    assert out2.read_bytes()[:8] == PNG


def test_plot_many_magnets_and_no_car_body(tmp_path):
    # a 4-bogie car has too many magnets for a colour legend, and a bogie-only record has no car body
    car = write_run(tmp_path / "car.h5", synthetic_run(n_m=32, n_t=101, bodies=("car", "bogie1_left")))
    bogie = write_run(tmp_path / "bogie.h5", synthetic_run(n_t=101, bodies=("bogie1_left",)))
    out = plot_runs([car, bogie], tmp_path / "many.png", title="car and bogie")
    assert out.read_bytes()[:8] == PNG


def test_plot_errors(two_runs, tmp_path):
    with pytest.raises(ValueError, match="labels"):
        plot_runs(two_runs, tmp_path / "x.png", labels=["only one"])
    with pytest.raises(ValueError, match="unknown panel"):
        plot_runs(two_runs, tmp_path / "x.png", panels=["lateral", "pitch"])
    with pytest.raises(ValueError, match="matches no magnet"):
        plot_runs(two_runs, tmp_path / "x.png", magnets=["bogie9/*"])
    assert not (tmp_path / "x.png").exists()


def test_summary_against_numpy(tmp_path):
    run = synthetic_run(seed=11)
    s = summary(write_run(tmp_path / "r.h5", run))
    lat, vert, cur = run.gaps["lateral"], run.gaps["vertical"], run.magnets["current"]
    acc = run.bodies["car"]["specific_force"]
    assert s["peak_lateral_gap"] == np.abs(lat).max()
    assert s["min_vertical_gap"] == vert.min() and s["max_vertical_gap"] == vert.max()
    assert s["peak_current"] == np.abs(cur).max()
    assert s["peak_car_lateral_acceleration"] == np.abs(acc[:, 1]).max()
    assert s["peak_car_vertical_acceleration"] == np.abs(acc[:, 2] - 9.80665).max()
    assert s["status"] == "ok" and s["t_end"] == 4.0 and s["car_body"] == "car"


def test_summary_car_body_choice(tmp_path):
    run = synthetic_run(bodies=("bogie1_left", "car_body", "car_rear"))
    s = summary(write_run(tmp_path / "r.h5", run))
    assert s["car_body"] == "car_body"
    assert s["peak_car_lateral_acceleration"] == np.abs(run.bodies["car_body"]["specific_force"][:, 1]).max()
    s = summary(write_run(tmp_path / "n.h5", synthetic_run(bodies=("bogie1_left",))))
    assert s["car_body"] is None and math.isnan(s["peak_car_lateral_acceleration"])
