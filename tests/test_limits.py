"""One source for every limit: the core's headers, exported by the binding, used by Python,
the page and the messages alike (issue 17's first cases)."""
import numpy as np
import pytest

import snapff
from snapff import _core
from snapff.cli import main


def test_one_delay_limit_everywhere(axis, controller):
    assert _core.MAX_DELAY == 62
    n = _core.MAX_DELAY
    snapff.SnapFeedforward(10.0, 0.0, 0.25e-3, measurement_delay=n)
    snapff.simulate(axis, controller, np.zeros(100), delay=n)
    for call in (lambda: snapff.SnapFeedforward(10.0, 0.0, 0.25e-3, measurement_delay=n + 1),
                 lambda: snapff.simulate(axis, controller, np.zeros(100), delay=n + 1)):
        with pytest.raises(snapff.InputError, match=f"= {n + 1} is out of range: must be >= 0 and <= {n}"):
            call()


def test_a_delay_above_the_limit_is_blamed_on_the_axis_files_key(tmp_path, capsys):
    path = tmp_path / "a.toml"
    path.write_text(open("examples/xy_table.toml").read().replace("delay = 0 ", "delay = 63 "))
    assert main(["simulate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "simulation.delay = 63 is out of range: must be >= 0 and <= 62" in err
    assert "measurement_delay" not in err


def test_the_page_holds_the_modes_its_shim_holds():
    from snapff import page

    assert page.PAGE_MAX_MODES == _core.PAGE_MAX_MODES == 8
    assert page.PAGE_MAX_DELAY == _core.MAX_DELAY


def test_the_status_codes_and_their_names_are_the_cores():
    assert (_core.E_ARG, _core.E_LIMITS, _core.E_NUMERIC) == (-1, -2, -3)
    with pytest.raises(snapff.CoreError, match=r"\(SF_E_NUMERIC\)"):   # the core's own name in the message
        blocks = np.array([[1.0, 1e-3, 0, 1.0, np.nan, 0.0, 1.0, 0.0]])
        _core.plant_process(blocks, np.zeros(4), np.zeros(4))
