"""Where and when a benchmark ran: machine, load, code versions.

Plain standard library, so both ``python3`` and Yade's embedded interpreter can
import it (``bench/`` on ``sys.path``).  Every recorded figure carries this
record: these machines are shared and lose CPU time to their host, so a number
without its date, machine and load is not worth keeping.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import shutil
import subprocess

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS_DIR = os.path.join(REPO_ROOT, "bench", "results")


def utc_now() -> _dt.datetime:
    """The current time, UTC, to the second."""
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0)


def cpu_model() -> str:
    """The CPU model string from /proc/cpuinfo ('unknown' elsewhere)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def git_commit() -> str:
    """The repository's HEAD commit (with '+dirty' when bench/ or beetdem/ has changes)."""
    if shutil.which("git") is None:
        return "unknown (git not installed)"
    try:
        head = subprocess.run(["git", "-C", REPO_ROOT, "rev-parse", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", REPO_ROOT, "status", "--porcelain", "--",
                                "bench", "beetdem"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def machine_info() -> dict:
    """Host name, CPU model, logical CPU count, usable CPUs, load averages, Python."""
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        usable = os.cpu_count()
    return {
        "host": platform.node(),
        "cpu_model": cpu_model(),
        "logical_cpus": os.cpu_count(),
        "usable_cpus": usable,
        "loadavg_1_5_15": list(os.getloadavg()),
        "platform": platform.platform(),
        "python": platform.python_version(),
    }


def debian_package_version(name: str) -> str | None:
    """Installed version of a Debian package (``dpkg-query``), or None."""
    if shutil.which("dpkg-query") is None:
        return None
    proc = subprocess.run(["dpkg-query", "-W", "-f=${Version}", name],
                          capture_output=True, text=True)
    return proc.stdout.strip() or None if proc.returncode == 0 else None


def result_path(stem: str, when: _dt.datetime | None = None) -> str:
    """``bench/results/<stem>_<YYYY-MM-DD>.json``; a second run on one day gets ``_HHMMSS``."""
    when = when or utc_now()
    os.makedirs(RESULTS_DIR, exist_ok=True)
    path = os.path.join(RESULTS_DIR, f"{stem}_{when:%Y-%m-%d}.json")
    if os.path.exists(path):
        path = os.path.join(RESULTS_DIR, f"{stem}_{when:%Y-%m-%d_%H%M%S}.json")
    return path


def rerun_with_fresh_cache(script: str, argv: list, flag: str, workdir: str | None, prefix: str,
                           extra_env: dict | None = None) -> int:
    """Run ``script`` again as a child process with an empty ``NUMBA_CACHE_DIR`` (so that Numba
    compiles afresh and its code can be mapped for ``perf``), the environment variable ``flag``
    set to "1" (the child runs the work itself) and ``--workdir`` added when none was given;
    the cache is removed afterwards.  Returns the child's exit code."""
    import sys
    import tempfile

    cache = tempfile.mkdtemp(prefix=f"{prefix}-cache-")
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, **{flag: "1"}, **(extra_env or {}))
    argv = list(argv)
    if workdir is None:
        argv += ["--workdir", tempfile.mkdtemp(prefix=f"{prefix}-")]
    try:
        return subprocess.call([sys.executable, os.path.abspath(script), *argv], env=env)
    finally:
        shutil.rmtree(cache, ignore_errors=True)
