"""Progress on stderr (tqdm): a bar on a terminal, one line per tenth of the run in a log."""
import sys

import numpy as np

from cosim.component import DiscreteComponent
from cosim.progress import Progress
from cosim.results import Recorder
from cosim.system import System
from cosim.variables import output


class Constant(DiscreteComponent):
    variables = (output("y", "1", 0.0, "a constant"),)

    def sample(self, t_k, u):
        pass


def test_a_log_gets_one_line_per_tenth_of_the_run(capsys):
    bar = Progress(2.0, "run", delay=0.0)
    for k in range(1, 1001):
        bar.update(2.0 * k / 1000)
    bar.close()
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 10 and "\r" not in "".join(lines)
    assert lines[0].startswith("run") and "10%" in lines[0] and "100%" in lines[-1]


def test_a_terminal_gets_a_tqdm_bar_and_disabled_means_silent(capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    bar = Progress(1.0, "run", delay=0.0)
    for k in range(1, 11):
        bar.update(k / 10)
    bar.close()
    err = capsys.readouterr().err
    assert "\r" in err and "100%" in err
    quiet = Progress(1.0, "run", enabled=False, delay=0.0)
    quiet.update(1.0)
    quiet.close()
    assert capsys.readouterr().err == ""


def test_a_recorder_shows_the_progress_in_steps_and_the_last_instant_at_finish(capsys):
    """``Recorder.progress`` (the run's bar, cosim.results): updated every 1/200 of the run while
    rows come, and at ``finish`` with the last instant reached, so a run that ends 2 ms after its
    last update still ends its log at 100 %, and a run stopped half-way ends at 50 %."""
    for end, last in ((2.0, "100%"), (1.0, "50%")):
        system = System({"s": Constant("s")}, [])
        rec = Recorder(system, ["s.y"])
        rec.progress = Progress(2.0, "run", delay=0.0)
        for t in [*np.arange(0.0, end - 0.001, 0.003), end]:
            rec(t)
        shown = rec.progress._tenth
        rec.finish()
        rec.progress.close()
        lines = capsys.readouterr().err.splitlines()
        assert shown == round(5 * end) - 1      # the last tenth of the 2 s only from ``finish``
        assert last in lines[-1] and len(lines) == round(5 * end)
