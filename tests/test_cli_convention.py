"""The command line's one convention (cli/): -o/--output everywhere (--out a warning alias), help on
every argument, --version, -q, ``config``, --dry-run, --cases/--seeds, and Ctrl-C as one line.

References: the argparse parser itself (every action, walked), the package's __version__, the
resolved configuration that load_config builds (``config`` must print it, read back with tomllib),
the study file's own point and run counts (a selection must give the product of what it names), and
a real subprocess interrupted with SIGINT sent to its whole process group, as a terminal's Ctrl-C is.
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from maglev_sym import __version__
from maglev_sym.batch.study import load_study
from maglev_sym.cli import build_parser, main
from maglev_sym.cli.selection import parse_seeds
from maglev_sym.vehicle.config import load_config

REPO = Path(__file__).resolve().parents[1]
STUDIES = REPO / "studies"
WRITERS = ("run", "plot", "batch", "tolerance", "check-spec", "modes", "frf", "asbuilt", "survey", "reliability",
           "sensitivity", "allocate")


def _commands():
    ap = build_parser()
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    return ap, sub.choices


def test_every_argument_has_help_and_every_writer_takes_o_output_and_quiet():
    ap, commands = _commands()
    assert set(WRITERS) | {"config"} == set(commands)
    for name, p in commands.items():
        options = {s: a for a in p._actions for s in a.option_strings}
        for a in p._actions:
            if not isinstance(a, argparse._HelpAction):
                assert a.help and a.help != argparse.SUPPRESS, (name, a.dest)
        assert {"-q", "--quiet"} <= set(options), name
        if name in WRITERS:
            assert options["-o"] is options["--output"] and options["-o"].dest == "output", name
    assert set(commands["frf"]._option_string_actions) >= {"--signals", "--input"}


def test_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0 and capsys.readouterr().out.strip() == f"maglev-sym {__version__}"


@pytest.fixture
def study_dir(tmp_path):
    shutil.copy(STUDIES / "paper_case1.toml", tmp_path / "case.toml")
    shutil.copy(STUDIES / "paper_case1_guideway.toml", tmp_path / "paper_case1_guideway.toml")
    (tmp_path / "study.toml").write_text('base = "case.toml"\n[set]\n"run.duration" = 0.5\n'
                                         '[sweep]\nseeds = {range = [0, 4]}\n'
                                         '[[cases]]\nlabel = "slow"\n"run.speed_kmh" = 20\n'
                                         '[[cases]]\n"run.speed_kmh" = 30\n'
                                         '[[cases]]\nlabel = "fast"\n"run.speed_kmh" = 40\n')
    return tmp_path


def test_out_is_an_alias_of_o_that_warns_and_dry_run_writes_nothing(study_dir, capsys):
    out = study_dir / "o"
    assert main(["batch", str(study_dir / "study.toml"), "--out", str(out), "--dry-run"]) == 0
    cap = capsys.readouterr()
    assert cap.err.splitlines()[0] == "maglev-sym: warning: --out is deprecated; use -o/--output"
    assert all(ln.startswith("maglev-sym: warning: ") for ln in cap.err.splitlines())   # and the 40 km/h curving one
    assert cap.out.strip() == f"study: 12 runs into {out}: valid (--dry-run: nothing run, nothing written)"
    assert not out.exists()
    assert main(["batch", str(study_dir / "study.toml"), "-o", str(study_dir / "earlier.toml"), "--dry-run"]) == 0
    (study_dir / "afile").write_text("x")
    assert main(["batch", str(study_dir / "study.toml"), "-o", str(study_dir / "afile"), "--dry-run"]) == 2
    assert capsys.readouterr().err.splitlines()[-1].startswith("maglev-sym: error: -o: ")


def test_run_dry_run_and_quiet(tmp_path, capsys):
    """--dry-run validates and writes nothing; -q leaves the result line only, even with a warning."""
    out = tmp_path / "r.h5"
    args = ["run", str(STUDIES / "paper_case1.toml"), "-o", str(out), "--set", "run.duration=0.05",
            "--set", "vehicle.frame_mass=3000"]
    assert main(args + ["--dry-run"]) == 0 and not out.exists()
    assert "valid (--dry-run" in capsys.readouterr().out
    assert main(args + ["-q"]) == 0 and out.is_file()
    cap = capsys.readouterr()
    assert cap.err == "" and len(cap.out.splitlines()) == 1 and cap.out.startswith(f"{out}: ok;"), cap


def test_config_prints_the_resolved_configuration_with_units(capsys):
    path = STUDIES / "paper_case1.toml"
    assert main(["config", str(path), "--set", "run.speed_kmh=40", "--set", "magnet.c0=0.01"]) == 0
    text = capsys.readouterr().out
    cfg = load_config(path, {"run.speed_kmh": 40, "magnet.c0": 0.01})
    assert tomllib.loads(text) == cfg.resolved
    lines = text.splitlines()
    assert any(line.startswith("speed_kmh = 40 ") and line.endswith("# km/h") for line in lines), lines
    assert any(line.startswith("c0 = 0.01 ") and line.endswith("# m") for line in lines), lines
    assert any(line.startswith("car_box = [13.5, 2.85, 3.5] ") and line.endswith("# m") for line in lines), lines
    assert f"this run's bound is {cfg.max_step_size:.4g} s" in text


def test_cases_and_seeds_select_what_the_file_names(study_dir, capsys):
    """A selection gives exactly the named cases x seeds, labels kept; it is validated as file values are."""
    study = study_dir / "study.toml"
    full = load_study(study)
    assert len(full.runs) == 12
    assert main(["batch", str(study), "--cases", "fast,case1", "--seeds", "2-3", "--dry-run", "-o",
                 str(study_dir / "o")]) == 0
    assert capsys.readouterr().out.startswith("study: 4 runs into ")
    from maglev_sym.cli.selection import select
    from maglev_sym.toml_files import parse_toml
    a = argparse.Namespace(cases="fast,case1", seeds="2-3")
    picked = load_study(study, parsed=select(a, parse_toml(study, "study"), "sweep"))
    assert sorted({p.label for p in picked.points}) == ["case1", "fast"]
    assert sorted({round(r.cfg.run.speed_kmh, 9) for r in picked.runs}) == [30.0, 40.0]
    full_ids = {(p.label, p.params["seeds"]): r.run_id for p, r in zip(full.points, full.runs)}
    assert all(full_ids[(p.label, p.params["seeds"])] == r.run_id for p, r in zip(picked.points, picked.runs))
    assert picked.text.endswith("# selected on the command line: --cases fast,case1 --seeds 2-3\n")
    for argv, start in ((["--cases", "medium"], "maglev-sym: error: --cases: no case 'medium' in the file"),
                        (["--seeds", "3-1"], "maglev-sym: error: --seeds: '3-1'"),
                        (["--seeds", "1,1"], "maglev-sym: error: --seeds: '1,1' names a realisation more than once")):
        assert main(["batch", str(study), "--dry-run"] + argv) == 2
        assert capsys.readouterr().err.startswith(start)
    spec = STUDIES / "paper_guideway_spec_quick.toml"
    assert main(["check-spec", str(spec), "--seeds", "1,3", "--dry-run"]) == 2
    assert "--seeds: a spec's realisations are one range" in capsys.readouterr().err
    assert main(["check-spec", str(spec), "--seeds", "0-100000", "--dry-run"]) == 2
    assert capsys.readouterr().err.startswith("maglev-sym: error: realisations.count: ")


def test_parse_seeds():
    assert parse_seeds("1-3,7,9-10") == [1, 2, 3, 7, 9, 10]
    assert parse_seeds("0") == [0]


def _interrupt(argv, ready, cwd):
    """Start ``maglev-sym argv`` in its own process group, wait until ``ready()``, then SIGINT the
    whole group (what a terminal's Ctrl-C does) and return (exit status, stderr)."""
    env = dict(os.environ, PYTHONPATH=str(REPO), OPENBLAS_NUM_THREADS="1")
    # SIGINT back to its default in the child: a test run started in the background of a shell without
    # job control inherits SIGINT ignored, and Python then installs no KeyboardInterrupt handler
    proc = subprocess.Popen([sys.executable, "-m", "maglev_sym.cli", *argv], cwd=cwd, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    t0 = time.monotonic()
    while not ready() and proc.poll() is None and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=180)
    return proc.returncode, err


@pytest.mark.parametrize("command, when", [("batch", "cluster start-up"), ("batch", "runs"), ("tolerance", "runs")])
def test_ctrl_c_is_one_line_and_the_rerun_finishes(study_dir, command, when):
    """Ctrl-C while the cluster starts or while runs are going: exit 130, no traceback (of the client
    or of a worker), one line saying how to resume; then the same command (a batch) finishes."""
    (study_dir / "long.toml").write_text('base = "case.toml"\n[set]\n"run.duration" = 3.0\n'
                                         + ('[sweep]\n"run.speed_kmh" = [20, 25, 30, 35]\n' if command == "batch"
                                            else '[tolerance]\nseeds = [0, 1]\n'))
    out = study_dir / "o"
    ready = (lambda: out.exists()) if when == "cluster start-up" else (lambda: any((out / "runs").glob("*.h5")))
    argv = [command, str(study_dir / "long.toml"), "-o", str(out), "--workers", "1", "--no-progress"]
    code, err = _interrupt(argv, ready, study_dir)
    assert code == 130, err
    assert "Traceback" not in err and "Exception" not in err, err
    assert err.splitlines()[-1] == (f"long: interrupted; the finished runs are in {out / 'runs'}: run the same "
                                    "command again to resume (they are not recomputed)"), err
    assert [line for line in err.splitlines() if "interrupted" in line] == err.splitlines()[-1:], err
    if command == "batch":
        assert main(argv + ["-q"]) == 0 and len(list((out / "runs").glob("*.h5"))) == 4
