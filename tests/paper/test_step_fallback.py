"""A pile run that the stability guard stops is re-run once at half the time step, never
dropped from a design (beetdem.calibrate.beet_beet.with_step_fallback)."""

import pytest

from beetdem.calibrate import beet_beet as bb
from beetdem.engine.simulation import UnstableStepError
from beetdem.experiments.repose import repose_params

pytestmark = pytest.mark.paper


def test_a_run_the_guard_stops_is_rerun_at_half_the_step():
    tried = []

    def run(p):
        tried.append(p.dt_fraction)
        if p.dt_fraction > 0.15:
            raise UnstableStepError("stable step below 0.67 of the time step")
        return "pile"

    out, used = bb.with_step_fallback(run, repose_params("quick"))
    assert out == "pile" and tried == [0.2, 0.1] and used.dt_fraction == 0.1


def test_a_run_the_guard_stops_twice_is_reported_not_dropped():
    def run(p):
        raise UnstableStepError("still unstable")

    with pytest.raises(UnstableStepError, match="still unstable"):
        bb.with_step_fallback(run, repose_params("quick"))


def test_other_errors_are_not_retried():
    tried = []

    def run(p):
        tried.append(p.dt_fraction)
        raise FloatingPointError("non-finite position")

    with pytest.raises(FloatingPointError):
        bb.with_step_fallback(run, repose_params("quick"))
    assert tried == [0.2]


def test_the_guard_raises_its_own_error_type():
    assert issubclass(UnstableStepError, RuntimeError)   # callers catching RuntimeError still do
