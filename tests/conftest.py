import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


def random_unit(rng, n=4):
    v = rng.standard_normal(n)
    return v / np.linalg.norm(v)


@pytest.fixture(autouse=True, scope="session")
def _equilibrium_cache(tmp_path_factory):
    """The suite's equilibria go to a fresh cache (vehicle/equilibrium_cache.py), not the user's: a
    test's "fresh" solve is fresh, and the suite leaves nothing in ~/.cache. Subprocesses (the CLI,
    Dask workers) inherit it."""
    import os
    old = os.environ.get("MAGLEV_SYM_CACHE")
    os.environ["MAGLEV_SYM_CACHE"] = str(tmp_path_factory.mktemp("maglev_cache"))
    yield
    if old is None:
        os.environ.pop("MAGLEV_SYM_CACHE", None)
    else:
        os.environ["MAGLEV_SYM_CACHE"] = old


#: a spec's one case: paper case 1 (DIR/base.toml, paper_case1_inline) at 30 km/h, 1.5 s over its
#: first joint
CASE1_SHORT = ('[[cases]]\nlabel = "c1"\nbase = "base.toml"\nspeeds_kmh = [30.0]\n'
               'set = {"run.duration" = 1.5, "run.fade_in" = 4.0}\n')


def paper_asbuilt_tables() -> str:
    """The [asbuilt] tables of studies/paper_guideway_asbuilt.toml (up to its [survey])."""
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "studies" / "paper_guideway_asbuilt.toml").read_text()
    return text[text.index("[asbuilt]"):text.index("[survey]")]


def spec_beside_case1(directory, text: str, name: str = "spec.toml"):
    """DIR/base.toml (paper_case1_inline) and ``text`` as DIR/``name``; returns the spec's path."""
    from pathlib import Path
    paper_case1_inline(directory)
    path = Path(directory) / name
    path.write_text(text)
    return path


def paper_case1_inline(directory, period: float = 256.0):
    """DIR/base.toml: paper case 1 with its guideway inline and a ``period`` m roughness period
    (fewer cosines to evaluate than the file's: faster runs, same physics); returns the path."""
    import tomllib
    from pathlib import Path

    import tomli_w
    studies = Path(__file__).resolve().parents[1] / "studies"
    doc = tomllib.loads((studies / "paper_case1.toml").read_text())
    gw = tomllib.loads((studies / "paper_case1_guideway.toml").read_text())["guideway"]
    gw["irregularities"]["period"] = period
    del doc["run"]["guideway"]
    doc["guideway"] = gw
    path = Path(directory) / "base.toml"
    path.write_text(tomli_w.dumps(doc))
    return path


@pytest.fixture(scope="module")
def engine():
    """A local Dask cluster of 2 workers shared by a test module's batch runs."""
    from maglev_sym.batch.engine import Engine
    with Engine(2, progress=False, log=lambda *_: None) as e:
        yield e


@pytest.fixture(scope="module")
def on_cluster(engine):
    """A command line's engine options that run it on the module's cluster (``engine``) rather than
    on a cluster of its own: a LocalCluster costs about 4 CPU-s to start and stop."""
    return ["--scheduler", engine.cluster.scheduler_address]


def sigkill(proc, ready=lambda: True, timeout: float = 60.0, group: bool = False) -> str:
    """Poll ``ready()`` every 20 ms, then SIGKILL ``proc`` (with ``group``, its whole process group:
    a CLI client and its local cluster) and return what it printed on its piped stream.

    The process must still be running when it is killed, and ``ready`` must hold within ``timeout`` s:
    otherwise the test fails (after the process is killed), with the process's output."""
    import os
    import signal
    import time
    stream = proc.stdout or proc.stderr
    late = None
    try:
        deadline = time.monotonic() + timeout
        while not ready():
            if proc.poll() is not None:
                late = "the process ended before it could be killed"
                break
            if time.monotonic() > deadline:
                late = f"not ready within {timeout} s"
                break
            time.sleep(0.02)
        if late is None and proc.poll() is not None:
            late = "the process ended before it could be killed"
        if late is None:
            (os.killpg if group else os.kill)(proc.pid, signal.SIGKILL)
            proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        log = stream.read().decode() if stream else ""
        if stream:
            stream.close()
    assert late is None, f"{late}:\n{log}"
    return log
