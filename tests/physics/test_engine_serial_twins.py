"""One-thread simulations of few bodies run the serial twins of the parallel kernels
(beetdem/_jit.py: ``serial``): no parallel code is compiled or launched for them, and
their results are bitwise those of the parallel kernels (that equality is
tests/property/test_scene_invariance.py's one-thread/two-thread test)."""

import subprocess
import sys

import pytest

from beetdem._jit import kernel, serial
from beetdem.engine import contacts, integrate, step
from beetdem.engine import integrate as _integrate_module
from beetdem.engine.simulation import TWIN_BODY_LIMIT, step_kernels

pytestmark = pytest.mark.physics


def test_one_thread_simulation_compiles_no_parallel_kernel():
    """In a fresh process a one-thread drop compiles (or loads) only the twins."""
    code = (
        "from beetdem.experiments import drop\n"
        "from beetdem.engine import contacts, step\n"
        "from beetdem._jit import serial\n"
        "drop.run_drop(drop.DropParams(height=0.05))\n"
        "print(len(contacts.pair_forces.signatures), len(step.advance.signatures),"
        " len(serial(step.advance).signatures))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["0", "0", "1"]


def test_twins_are_built_once_and_named_apart_from_the_parallel_kernels():
    twin = serial(step.advance)
    assert serial(step.advance) is twin
    assert twin is not step.advance
    assert twin.py_func.__qualname__ == "advance_serial"   # its own cache file
    assert not twin.targetoptions.get("parallel")


def test_the_twin_of_a_caller_calls_the_twins_of_its_parallel_callees():
    twin = serial(step.compute_forces)
    g = twin.py_func.__globals__
    assert g["pair_forces"] is serial(contacts.pair_forces)
    assert g["reduce_forces"] is serial(integrate.reduce_forces)
    assert step.compute_forces.py_func.__globals__["pair_forces"] is contacts.pair_forces


def test_a_kernel_without_parallel_loops_is_its_own_twin():
    assert serial(integrate._spherical_top_rotation) is integrate._spherical_top_rotation


def test_step_kernels_picks_twins_for_one_thread_scenes_of_few_bodies_only():
    assert step_kernels(1, TWIN_BODY_LIMIT - 1).advance is serial(step.advance)
    assert step_kernels(2, 1).advance is step.advance
    assert step_kernels(1, TWIN_BODY_LIMIT).advance is step.advance


@kernel
def _calls_a_parallel_kernel_as_attribute(dt, vel, angmom, quat, force, torque, roll, mass,
                                          inertia, omega, omega_dir):
    _integrate_module.kick(dt, vel, angmom, quat, force, torque, roll, mass, inertia, omega,
                           omega_dir)


def test_a_parallel_kernel_called_as_module_attribute_is_refused():
    with pytest.raises(TypeError, match="integrate.kick"):
        serial(_calls_a_parallel_kernel_as_attribute)
