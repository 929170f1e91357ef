#!/usr/bin/env python3
"""Hot instructions of one step kernel: ``perf`` IP samples mapped onto its machine code.

``perf_kernels.py`` says which kernel the time goes to; this says which instructions.
The script re-executes itself with an empty ``NUMBA_CACHE_DIR`` (a kernel loaded from
the cache has no LLVM module to name its functions), builds the settled pile, calls the
kernel (the engine's, or a variant of ``_ab_variants.py``) ``--calls`` times on the
same state under ``perf record -F 8000``, prints the share of samples per function of
the kernel's code library, and writes the disassembly (``objdump`` of the code bytes
read from memory, at most 64 KiB) of the hottest one with the sample count of every
instruction to ``/tmp/hot_<kernel>.txt``.  A stalled load shows as the samples of the
instruction after it (skid).  Samples outside the library (libm's sincos, NRT) are
counted against the preceding function.

Usage::

    python3 bench/hot_instructions.py /tmp/bench-pile/settled_10000.txt wall_forces
"""

from __future__ import annotations

import argparse
import collections
import ctypes
import os
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _machine import rerun_with_fresh_cache  # noqa: E402


def _library_functions(dispatcher) -> list[tuple[int, str]]:
    """(address, name) of every function defined in the kernel's compiled libraries."""
    out = []
    for cres in dispatcher.overloads.values():
        lib = cres.library
        for fn in lib._final_module.functions:
            if not fn.is_declaration:
                a = lib.get_pointer_to_function(fn.name)
                if a:
                    out.append((a, fn.name))
    return sorted(out)


def run(a) -> int:
    sys.path.insert(0, HERE)
    import numba

    import _ab_variants as V
    import _beetdem_pile as bp
    import ab_kernels as ab
    from beetdem.engine import contacts, integrate
    from beetdem.engine.simulation import Simulation
    numba.set_num_threads(1)
    sim = Simulation(bp.pile_scene(bp.read_xyzr(a.pile)), dt=bp.DT, skin=bp.SKIN, threads=1)
    sim.advance(1 + a.settle)
    name = a.variant or a.kernel
    f = (getattr(V, name, None) if a.variant else None) or getattr(contacts, name, None) \
        or getattr(integrate, name)
    args = ab._args(sim, a.kernel)
    f(*args)
    funcs = _library_functions(f)
    data = os.path.join(a.workdir, "perf.data")
    perf = subprocess.Popen(["perf", "record", "-F", "8000", "-o", data, "-p", str(os.getpid())],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    for _ in range(a.calls):
        f(*args)
    perf.send_signal(signal.SIGINT)
    perf.wait()
    script = subprocess.run(["perf", "script", "-i", data, "-F", "ip"], capture_output=True,
                            text=True).stdout
    ips = collections.Counter(int(x, 16) for x in script.split())
    total = sum(ips.values()) or 1
    ends = [b for b, _ in funcs[1:]] + [funcs[-1][0] + 0x10000]
    share = []
    for (start, fn), end in zip(funcs, ends):
        n = sum(c for ip, c in ips.items() if start <= ip < end)
        share.append((n, start, end, fn))
        if n:
            print(f"{100 * n / total:6.2f} %  {fn[:100]}")
    n, start, end, _ = max(share)
    end = min(end, start + 0x10000)
    path = os.path.join(a.workdir, "code.bin")
    with open(path, "wb") as fh:
        fh.write(ctypes.string_at(start, end - start))
    dis = subprocess.run(["objdump", "-D", "-b", "binary", "-m", "i386:x86-64",
                          f"--adjust-vma={start}", path], capture_output=True, text=True).stdout
    out = f"/tmp/hot_{name}.txt"
    with open(out, "w") as fh:
        for line in dis.splitlines():
            head = line.split(":")[0].strip()
            count = ips.get(int(head, 16), 0) if head and all(c in "0123456789abcdef" for c in head) else 0
            fh.write(f"{count:6d} {line}\n")
    print(f"{total} samples; disassembly with per-instruction samples: {out}")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("pile")
    p.add_argument("kernel", help="wall_forces, reduce_forces, pair_forces, kick_drift or kick")
    p.add_argument("--variant", default=None, help="a kernel of _ab_variants.py instead")
    p.add_argument("--settle", type=int, default=200)
    p.add_argument("--calls", type=int, default=1000)
    p.add_argument("--workdir", default=None)
    a = p.parse_args(argv)
    if shutil.which("perf") is None or shutil.which("objdump") is None:
        print("skipped: needs perf and objdump")
        return 0
    if os.environ.get("_BEETDEM_HOT_CHILD") != "1":
        return rerun_with_fresh_cache(__file__, argv if argv is not None else sys.argv[1:],
                                      "_BEETDEM_HOT_CHILD", a.workdir, "beetdem-hot")
    return run(a)


if __name__ == "__main__":
    sys.exit(main())
