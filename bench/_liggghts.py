"""Run the shared LIGGGHTS sphere-pile decks and read their logs.

The inputs live in ``bench/liggghts/`` (verbatim copies of the project's shared
benchmark inputs, each with a one-line provenance header, plus our own variant
deck ``in.s1_export``).  Every run happens in a scratch directory that receives
a copy of those inputs, exactly as the shared README prescribes ("from a scratch
copy of this folder").

Figures read from LIGGGHTS's own output:

* throughput = atoms × steps / loop time [particle-steps/s], from each
  ``Loop time of T on P procs for S steps with N atoms`` line;
* mean particle–particle contacts per particle, the ``cavg`` thermo column
  (``compute contact/atom`` reduced by ``ave``: each contact counted once for
  each of its two particles, i.e. the coordination number; wall contacts are
  not included).
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass

import numpy as np

INPUT_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "liggghts")
SHARED_FILES = ("README.md", "common_liggghts.in", "gen_pack.py",
                "in.s1_settle", "in.s1_time", "params.py")
VARIANT_FILES = ("in.s1_export",)
SKIP_MESSAGE = "skipped: liggghts not installed (apt-get install liggghts)"
BOX_SIDE = 1.5  # [m], the plane walls x, y in {0, 1.5} of common_liggghts.in

_LOOP_RE = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_PROVENANCE_RE = re.compile(r"sha256 ([0-9a-f]{64})")


class LiggghtsError(RuntimeError):
    """LIGGGHTS exited with an error, or its log lacks what we parse."""


@dataclass(frozen=True)
class LoopTime:
    """One ``run`` of LIGGGHTS: wall time [s], MPI processes, steps, atoms."""

    seconds: float
    procs: int
    steps: int
    atoms: int

    @property
    def particle_steps_per_s(self) -> float:
        """atoms × steps / loop time [1/s]."""
        return self.atoms * self.steps / self.seconds


def find_liggghts() -> str | None:
    """Path of the ``liggghts`` binary (Debian package ``liggghts``), or None."""
    return shutil.which("liggghts")


def liggghts_version(binary: str) -> str:
    """The version banner LIGGGHTS prints on start (first log line)."""
    proc = subprocess.run([binary, "-echo", "none", "-log", "none"], input="",
                          capture_output=True, text=True, timeout=60)
    for line in proc.stdout.splitlines():
        if line.startswith("LIGGGHTS"):
            return line.strip()
    return "unknown"


def verify_inputs() -> list[str]:
    """Check every copied shared input against the sha256 in its provenance line.

    Returns a list of problems (empty when all copies are intact).  A copy whose
    body differs from the recorded hash was edited and must not be used to
    compare with the shared yardstick figures.
    """
    problems = []
    for name in SHARED_FILES:
        path = os.path.join(INPUT_DIR, name)
        with open(path, "rb") as fh:
            header, body = fh.read().split(b"\n", 1)
        match = _PROVENANCE_RE.search(header.decode("utf-8"))
        if match is None:
            problems.append(f"{name}: no provenance header")
        elif hashlib.sha256(body).hexdigest() != match.group(1):
            problems.append(f"{name}: body differs from the shared original (sha256 mismatch)")
    return problems


def prepare_workdir(workdir: str) -> None:
    """Copy the decks, generator and parameters into ``workdir``."""
    os.makedirs(workdir, exist_ok=True)
    for name in SHARED_FILES + VARIANT_FILES:
        dest = os.path.join(workdir, name)
        shutil.copyfile(os.path.join(INPUT_DIR, name), dest)


def generate_pack(workdir: str, n: int, seed: int) -> str:
    """Run the shared ``gen_pack.py N seed`` in ``workdir``; returns the path of pack_N.txt."""
    if n <= 0:
        raise ValueError(f"number of spheres must be positive, got {n}")
    subprocess.run([sys.executable, "gen_pack.py", str(n), str(seed)], cwd=workdir,
                   check=True, capture_output=True, text=True)
    return os.path.join(workdir, f"pack_{n}.txt")


def run_deck(binary: str, workdir: str, deck: str, variables: dict[str, object],
             log_name: str, np_procs: int = 1, timeout: float = 3600.0) -> str:
    """Run one deck in ``workdir``; returns the text of its log file.

    ``np_procs`` > 1 runs it under ``mpirun -np``.  Raises LiggghtsError on a
    non-zero exit or an ``ERROR`` line.
    """
    cmd = [binary, "-echo", "none", "-screen", "none", "-log", log_name, "-in", deck]
    for key, value in variables.items():
        cmd[1:1] = ["-var", key, str(value)]
    if np_procs > 1:
        mpirun = shutil.which("mpirun")
        if mpirun is None:
            raise LiggghtsError("mpirun not found: cannot run LIGGGHTS on more than one process")
        cmd = [mpirun, "--oversubscribe", "-np", str(np_procs)] + cmd
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout)
    log_path = os.path.join(workdir, log_name)
    log = open(log_path, encoding="utf-8", errors="replace").read() if os.path.exists(log_path) else ""
    errors = [ln for ln in (log + proc.stdout + proc.stderr).splitlines() if ln.startswith("ERROR")]
    if proc.returncode != 0 or errors:
        detail = errors[0] if errors else (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise LiggghtsError(f"{deck} failed in {workdir} (exit {proc.returncode}): {detail}")
    return log


def parse_loop_times(log: str) -> list[LoopTime]:
    """Every ``Loop time of ...`` line of a log, in order."""
    out = []
    for line in log.splitlines():
        m = _LOOP_RE.match(line.strip())
        if m:
            out.append(LoopTime(float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))))
    return out


def parse_thermo_runs(log: str) -> list[list[dict[str, float]]]:
    """Thermo rows of each ``run`` (list per run of {column: value}), in order."""
    runs, header, rows = [], None, []
    for line in log.splitlines():
        words = line.split()
        if words[:1] == ["Step"]:
            header, rows = words, []
            continue
        if header is not None:
            if _LOOP_RE.match(line.strip()):
                runs.append(rows)
                header = None
                continue
            if len(words) == len(header):
                try:
                    rows.append(dict(zip(header, map(float, words))))
                except ValueError:
                    pass
    return runs


def dangerous_builds(log: str) -> int:
    """Sum of the ``Dangerous builds = k`` counts (neighbour lists rebuilt too late)."""
    return sum(int(m) for m in re.findall(r"Dangerous builds = (\d+)", log))


def read_settled_dump(path: str) -> np.ndarray:
    """The export dump as an array (n, 11): id x y z radius vx vy vz wx wy wz, sorted by id."""
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")) + 1
    data = np.loadtxt(lines[start:], ndmin=2)
    if data.shape[1] != 11:
        raise LiggghtsError(f"{path}: expected 11 columns, found {data.shape[1]}")
    return data[np.argsort(data[:, 0])]


def write_xyzr(path: str, xyzr: np.ndarray) -> None:
    """Write rows ``x y z r`` in metres (the format of gen_pack.py's pack_N.txt)."""
    np.savetxt(path, xyzr, fmt="%.9f")


def count_contacts(xyzr: np.ndarray, box_side: float = BOX_SIDE) -> dict[str, float]:
    """Contacts counted geometrically from positions (overlap > 0).

    Returns mean particle–particle contacts per particle (each pair counted for
    both particles: 2 × pairs / N, the quantity ``compute contact/atom`` gives)
    and mean wall contacts per particle (floor z = 0 and the four side planes).
    An independent check of the ``cavg`` LIGGGHTS prints.
    """
    from scipy.spatial import cKDTree

    pos, rad = xyzr[:, :3], xyzr[:, 3]
    n = len(rad)
    pairs = cKDTree(pos).query_pairs(2.0 * rad.max(), output_type="ndarray")
    gap = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1) - rad[pairs[:, 0]] - rad[pairs[:, 1]]
    n_pairs = int(np.count_nonzero(gap < 0.0))
    lo, hi = pos - rad[:, None], pos + rad[:, None]
    n_wall = int(np.count_nonzero(lo[:, 2] < 0.0) + np.count_nonzero(lo[:, :2] < 0.0)
                 + np.count_nonzero(hi[:, :2] > box_side))
    return {"pair_contacts_per_particle": 2.0 * n_pairs / n,
            "wall_contacts_per_particle": n_wall / n,
            "pairs": n_pairs, "wall_contacts": n_wall}
