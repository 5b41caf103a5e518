"""Hostile and broken input is refused at load (one line, exit 2, nothing written); runs are
not lost to kills, double Ctrl-C or concurrent runs; scenarios import only allowed modules."""
import fcntl
import gzip
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from cosim.cli import main
from cosim.examples.oscillator import exact_solution
from cosim.results import load_results

DATA = Path(__file__).parent / "data"
BASE = yaml.safe_load((DATA / "oscillator.yaml").read_text())


def scenario_text(tmp_path, text: str) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(text) if isinstance(text, str) else path.write_bytes(text)
    return path


def base_yaml(tmp_path, **top) -> Path:
    return scenario_text(tmp_path, yaml.safe_dump({**BASE, **top}, sort_keys=False))


def refused(capsys, tmp_path, argv, *needles):
    """Exit 2, one short line on stderr naming ``needles``, nothing written."""
    out = tmp_path / "out"
    code = main(["run", *argv, "--out", str(out), "--quiet", "--no-plots"])
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and len(err) < 600, err[:2000]
    for n in needles:
        assert n in err, err
    assert not out.exists() and not (tmp_path / "out.partial").exists()
    return err


# ---- --set ---------------------------------------------------------------------------------
@pytest.mark.parametrize("override, key", [
    ("duration=[1 ms", "duration"),
    ("duration=\t1 s", "duration"),
    ("duration=!!python/object/apply:os.system ['echo pwned']", "duration"),
    ("duration.value=1 s", "duration.value"),
    ("connections.first.0=m1.x1", "connections.first"),
    ("connections.7.0=m1.x1", "connections.7"),
    ("=3", "--set"),
])
def test_a_malformed_override_is_one_line(tmp_path, capsys, override, key):
    refused(capsys, tmp_path, [str(DATA / "oscillator.yaml"), "--set", override], key)


def test_an_override_can_index_a_list(tmp_path):
    from cosim.scenario import read_scenario
    _, raw = read_scenario(DATA / "oscillator.yaml", ["outputs.1=m2.x2"])
    assert raw["outputs"] == ["m1.x1", "m2.x2", "m2.x2"]


# ---- files ---------------------------------------------------------------------------------
@pytest.mark.parametrize("content, needle", [
    (b"name: x\ndescription: \xff\xfe caf\xe9\n", "not UTF-8"),
    (gzip.compress(b"name: x\n"), "gzip"),
    (b"name: x\x00\n", "binary"),
    ("a: " + "[" * 100_000 + "]" * 100_000 + "\n", "nested deeper"),
], ids=["latin-1", "gzip", "nul", "100000-deep"])
def test_a_hostile_file_is_one_line(tmp_path, capsys, content, needle):
    refused(capsys, tmp_path, [str(scenario_text(tmp_path, content))], "scenario", needle)


LAUGHS = "".join(f"  l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 10)}]\n" for i in range(1, 10))


@pytest.mark.parametrize("where", ["components.m1.parameters.m1", "components.m1.parameters.profile",
                                   "summary.x1_final.of"])
def test_alias_expansion_is_bounded_wherever_it_is(tmp_path, capsys, where):
    text = (DATA / "oscillator.yaml").read_text()
    *parents, last = where.split(".")
    node = raw = yaml.safe_load(text)
    for p in parents:
        node = node[p]
    node[last] = "LAUGH"
    body = yaml.safe_dump(raw, sort_keys=False).replace("LAUGH", "*l9")
    path = scenario_text(tmp_path, "x-laughs:\n  l0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n"
                         + LAUGHS + body)
    refused(capsys, tmp_path, [str(path)], "expands to more than")


def test_a_duplicate_component_name_is_refused(tmp_path, capsys):
    text = (DATA / "oscillator.yaml").read_text().replace(
        "  m2:\n", "  m1:\n    type: cosim.examples.oscillator:MassOne\n  m2:\n", 1)
    refused(capsys, tmp_path, [str(scenario_text(tmp_path, text))], "duplicate key 'm1'")


def test_an_echoed_value_is_shortened(tmp_path, capsys):
    err = refused(capsys, tmp_path, [str(DATA / "oscillator.yaml"), "--set", "duration=" + "9" * 5000 + " parsecs"],
                  "duration")
    assert "(5008 characters)" in err


def test_a_message_over_several_lines_is_one_line():
    from cosim.errors import ScenarioError
    err = ScenarioError("components.chip", None, "no steady state (The iteration is not making good progress, as\n"
                        " measured by the \n improvement from the last ten iterations.)")
    assert "\n" not in str(err) and "progress, as measured by the improvement" in str(err)


# ---- time ----------------------------------------------------------------------------------
@pytest.mark.parametrize("override, needle", [
    ("duration=1e999 s", "duration = '1e999 s': must be finite"),
    ("master.step=1e-300 s", "master.step = '1e-300 s'"),
    ("master.step=2 s", "longer than the duration"),
])
def test_an_endless_or_empty_time_axis_is_refused(tmp_path, capsys, override, needle):
    refused(capsys, tmp_path, [str(DATA / "oscillator.yaml"), "--set", override], needle)


def test_a_master_step_longer_than_a_camera_frame_is_refused(tmp_path, capsys):
    scenario = Path(__file__).parents[1] / "scenarios" / "hold_and_ramp.yaml"
    refused(capsys, tmp_path, [str(scenario), "--set", "master={type: gauss_seidel, step: 50 ms}"],
            "master.step", "'camera'", "sample period 0.0166667 s")


# ---- names and output folders --------------------------------------------------------------
@pytest.mark.parametrize("name", ["../../x", "", "a\x00b", "n" * 300, ".hidden", "a/b"])
def test_a_name_that_is_not_a_folder_name_is_refused(tmp_path, capsys, name):
    refused(capsys, tmp_path, [str(base_yaml(tmp_path, name=name))], "name")


def test_an_out_that_is_a_file_is_refused_before_the_run(tmp_path, capsys):
    (tmp_path / "f").write_text("keep me")
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(tmp_path / "f"), "--quiet"]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    assert (tmp_path / "f").read_text() == "keep me"


@pytest.mark.parametrize("out", [".", "/", "home"])
def test_an_out_that_is_not_a_run_folder_is_refused_and_left_alone(tmp_path, capsys, monkeypatch, out):
    (tmp_path / "home").mkdir()
    (tmp_path / "home" / "thesis.tex").write_text("years of work")
    monkeypatch.chdir(tmp_path / "home" if out == "." else tmp_path)
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", out, "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "replaced as a whole" in err
    assert (tmp_path / "home" / "thesis.tex").read_text() == "years of work"


def test_an_out_that_cannot_be_created_is_refused_before_the_run(capsys):
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", "/proc/cosim-not-here/run", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--out = '/proc/cosim-not-here/run'" in err


# ---- the import allow-list -----------------------------------------------------------------
@pytest.mark.parametrize("key, value", [("components.m1.type", "this:s"), ("summary.hook", "this:s"),
                                        ("report", "this:s")])
def test_an_unregistered_module_is_not_imported(tmp_path, capsys, key, value):
    sys.modules.pop("this", None)
    err = refused(capsys, tmp_path, [str(DATA / "oscillator.yaml"), "--set", f"{key}={value}"], key,
                  "--allow-import this")
    assert "this" not in sys.modules and "Beautiful" not in err


def test_allow_import_admits_a_module_the_user_trusts(tmp_path, capsys, monkeypatch):
    (tmp_path / "my_hooks.py").write_text("def summary(arrays, raw):\n    return {'n_rows': len(arrays['time'])}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr("cosim.registry._allowed_by_user", set())
    args = [str(DATA / "oscillator.yaml"), "--set", "summary.hook=my_hooks:summary"]
    refused(capsys, tmp_path, args, "summary.hook", "not in a registered component package")
    assert "my_hooks" not in sys.modules
    assert main(["run", *args, "--out", str(tmp_path / "out"), "--quiet", "--no-plots",
                 "--allow-import", "my_hooks"]) == 0
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["n_rows"] == 501


# ---- runs are not lost ---------------------------------------------------------------------
def _cosim(*args):
    """``cosim run`` in a subprocess that takes Ctrl-C (SIGINT) as a user's terminal would send it,
    also when the test session itself was started in the background with SIGINT ignored (an
    ignored signal is inherited through exec, and Python then installs no KeyboardInterrupt)."""
    return subprocess.Popen([sys.executable, "-m", "cosim.cli", "run", *args, "--quiet", "--no-plots"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_for_rows(path: Path, proc, timeout=120.0) -> int:
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        try:
            rows = int(load_results(path).attrs["rows"])
            if rows > 0:
                return rows
        except Exception:  # noqa: BLE001 - the writer may be inside a flush; poll again
            pass
        time.sleep(0.2)
    raise AssertionError("the run streamed nothing")


def test_a_killed_run_keeps_its_streamed_data_and_the_next_run_cleans_up(tmp_path):
    out = tmp_path / "run"
    proc = _cosim(str(DATA / "oscillator.yaml"), "--out", str(out), "--set", "duration=200 s")
    try:
        _wait_for_rows(out.with_name("run.partial") / "results.h5", proc)
        time.sleep(1.5)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(30)
    res = load_results(out.with_name("run.partial") / "results.h5")
    assert not res.attrs["complete"] and len(res.frame) > 100
    t = res.frame.index.values
    assert np.all(np.diff(t) > 0) and t[-1] < 200
    # the streamed rows are the true trajectory (Gauss-Seidel at 1 ms: first-order accurate,
    # its phase error grows with t, so compare the first 20 s whatever the machine's speed)
    early = t <= 20.0
    assert np.max(np.abs(res.frame["m1.x1"].values[early] - exact_solution(t[early])[:, 0])) < 0.5
    assert not out.exists()
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(out), "--quiet", "--no-plots"]) == 0
    assert not out.with_name("run.partial").exists() and load_results(out / "results.h5").attrs["complete"]


def test_a_second_run_into_a_locked_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "run"
    proc = _cosim(str(DATA / "oscillator.yaml"), "--out", str(out), "--set", "duration=200 s")
    try:
        _wait_for_rows(out.with_name("run.partial") / "results.h5", proc)
        code = main(["run", str(DATA / "oscillator.yaml"), "--out", str(out), "--quiet"])
        err = capsys.readouterr().err.strip()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=60)
    assert code == 2 and len(err.splitlines()) == 1 and f"another run (pid {proc.pid})" in err
    # the interrupted first run moved into place, complete = False, its own summary
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["error"] == "interrupted by the user"
    assert load_results(out / "results.h5").frame.index[-1] == pytest.approx(summary["device_time_s"])


def test_a_double_ctrl_c_during_the_write_keeps_the_run(tmp_path, monkeypatch):
    from cosim import run as run_module
    from cosim.examples.oscillator import MassOne
    original_step, original_json = MassOne._do_step, run_module._jsonable

    def first_ctrl_c(self, t, dt):
        if t > 0.25:
            raise KeyboardInterrupt
        return original_step(self, t, dt)

    def second_ctrl_c_while_writing(obj):
        os.kill(os.getpid(), signal.SIGINT)
        return original_json(obj)

    monkeypatch.setattr(MassOne, "_do_step", first_ctrl_c)
    monkeypatch.setattr(run_module, "_jsonable", second_ctrl_c_while_writing)
    out = tmp_path / "run"
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(out), "--quiet"]) == 130
    summary = json.loads((out / "summary.json").read_text())
    res = load_results(out / "results.h5")
    assert summary["complete"] is False and not res.attrs["complete"]
    assert res.attrs["wall_time_s"] == pytest.approx(summary["wall_time_s"])
    assert 0.24 < res.frame.index[-1] < 0.26 and (out / "plots" / "m1.png").exists()


def test_a_rerun_that_fails_while_writing_leaves_the_earlier_run_whole(tmp_path, monkeypatch):
    out = tmp_path / "run"
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(out), "--quiet", "--no-plots"]) == 0
    first = json.loads((out / "summary.json").read_text())
    (out / "tmpabcd.h5.part").write_text("left by a killed write of an older version")

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("cosim.plotting.plot_components", full_disk)
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(out), "--quiet", "--set", "duration=0.3 s"]) == 1
    assert json.loads((out / "summary.json").read_text()) == first
    assert load_results(out / "results.h5").attrs["wall_time_s"] == pytest.approx(first["wall_time_s"])
    assert load_results(out.with_name("run.partial") / "results.h5").frame.index[-1] == pytest.approx(0.3)
    monkeypatch.undo()
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(out), "--quiet", "--no-plots"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["results.h5", "summary.json"]
    assert not out.with_name("run.partial").exists()


def test_a_lock_held_elsewhere_refuses_the_run(tmp_path, capsys):
    lock = tmp_path / ".run.lock"
    with open(lock, "w") as f:
        f.write("4242\n")
        f.flush()
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(tmp_path / "run"), "--quiet"]) == 2
    assert "another run (pid 4242)" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


# ---- a full disk ---------------------------------------------------------------------------
@pytest.fixture
def small_disk(tmp_path):
    """A tmpfs of 400 kB (root only), unmounted afterwards."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=400k", "tmpfs", str(mnt)],
                                           capture_output=True).returncode != 0:
        pytest.skip("needs root to mount a small tmpfs")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=True)


def _check_partial(out: Path) -> None:
    res = load_results(out.with_name("run.partial") / "results.h5")
    t = res.frame.index.values
    assert not res.attrs["complete"] and len(t) > 1000 and np.all(np.diff(t) > 0)
    assert np.max(np.abs(res.frame["m1.x1"].values - exact_solution(t)[:, 0])) < 0.5
    assert not out.exists()


@pytest.mark.parametrize("flush_interval", [0.05, 1e9])
def test_a_disk_that_fills_during_the_run_stops_it_with_one_line_and_keeps_the_data(small_disk, capsys, monkeypatch,
                                                                                     flush_interval):
    """Flushed every 0.05 s, or once for the whole run (a loaded machine's long flush interval
    taken to the limit): the rows that fit are written before the stream stops."""
    from cosim.results import ResultsStream
    monkeypatch.setattr(ResultsStream, "FLUSH_INTERVAL", flush_interval)
    monkeypatch.setattr(ResultsStream, "FREE_MARGIN", 64_000)
    out = small_disk / "run"
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(out), "--quiet", "--set", "duration=100 s"]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "disk full" in err and "is kept in" in err
    _check_partial(out)
    assert json.loads((out.with_name("run.partial") / "summary.json").read_text())["complete"] is False


def test_enospc_inside_hdf5_is_one_line_and_no_crash(small_disk):
    """The free-space check disabled: HDF5 itself hits ENOSPC (another process filled the disk)."""
    code = ("import sys\nfrom cosim.results import ResultsStream as R\n"
            "R._check_room = lambda self, n: None\nR.FLUSH_INTERVAL = 0.05\nfrom cosim.cli import main\n"
            f"sys.argv = ['cosim', 'run', {str(DATA / 'oscillator.yaml')!r}, '--out', {str(small_disk / 'run')!r}, "
            "'--quiet', '--no-plots', '--set', 'duration=100 s']\nsys.exit(main())\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stderr[-2000:]
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr[-2000:]
    _check_partial(small_disk / "run")


def test_a_disk_too_full_to_start_is_refused_before_the_run(small_disk, capsys):
    (small_disk / "filler").write_bytes(b"\0" * 300_000)
    out = small_disk / "run"
    assert main(["run", str(DATA / "oscillator.yaml"), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "disk full" in err
    assert not out.exists() and not out.with_name("run.partial").exists()


# ---- physical bounds -----------------------------------------------------------------------
def _component_classes():
    import importlib
    import inspect
    import pkgutil

    from cosim.component import Component
    from cosim.registry import registered_packages
    classes = {}
    for root in sorted(registered_packages()):
        pkg = importlib.import_module(root)
        for info in pkgutil.walk_packages(pkg.__path__, root + "."):
            for _, cls in inspect.getmembers(importlib.import_module(info.name), inspect.isclass):
                if issubclass(cls, Component) and not inspect.isabstract(cls) and cls.variables:
                    classes[f"{cls.__module__}:{cls.__name__}"] = cls
    return classes


def test_every_numeric_parameter_declares_physical_bounds_around_its_default():
    classes = _component_classes()
    assert "components.fluidics.chip:ChipNetwork" in classes and "components.valve.valves:MembraneValve" in classes
    unbounded, outside = [], []
    for ref, cls in classes.items():
        for v in cls.variables:
            if v.causality.value != "parameter" or v.type not in ("real", "integer"):
                continue
            if v.min is None or v.max is None or not (np.isfinite(v.min) and np.isfinite(v.max)):
                unbounded.append(f"{ref}.{v.name}")
            elif np.isfinite(float(v.start)) and not v.min <= v.start <= v.max:
                outside.append(f"{ref}.{v.name}")
    assert not unbounded, unbounded
    assert not outside, outside


@pytest.mark.parametrize("override, key, bound", [
    ("components.valve_left.parameters.gap_open=1 m", "components.valve_left.parameters.gap_open", "<= 0.001 m"),
    ("components.chip.parameters.gap_left_default=1 m", "components.chip.parameters.gap_left_default", "<= 0.001 m"),
    ("parameters.viscosity=0 Pa*s", "components.chip.parameters.viscosity", ">= 0.0001 Pa*s"),
])
def test_a_physically_impossible_value_is_refused_with_its_key(tmp_path, capsys, override, key, bound):
    scenario = Path(__file__).parents[1] / "scenarios" / "hold_and_ramp.yaml"
    refused(capsys, tmp_path, [str(scenario), "--set", override], f"{key} = ", f"must be {bound}")
