"""Where the JIT time of a first simulation goes: per-function numba compile CPU.

    python bench/jit_profile.py [--mode angle|torque] [--top 25]

Run it with the numba cache empty (delete src/fastbowl/**/__pycache__/*.nbi, *.nbc and
src/fastbowl/simulate/__pycache__/fastbowl-kernel.stamp) to see the compile; with a warm cache
it shows the loading. Listens to numba's "numba:compile" events and prints, per compiled
function, the process CPU inside its compilation exclusive of the callees compiled meanwhile
(inclusive in brackets) and the number of signatures; then the split import / set-up / first
simulate (compile + run) / second simulate. The compile is profiled in this process:
``FASTBOWL_PARALLEL_JIT=0`` is set, so a first Simulator does not compile in child processes
(fastbowl.simulate.precompile).
"""

from __future__ import annotations

import argparse
import collections
import os
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--mode", default="angle", choices=("angle", "torque"))
    ap.add_argument("--top", type=int, default=25)
    args = ap.parse_args()
    os.environ["FASTBOWL_PARALLEL_JIT"] = "0"
    c0 = time.process_time()
    from numba.core import event

    records = []

    class Listener(event.Listener):
        def __init__(self):
            self.stack = []

        def on_start(self, ev):
            self.stack.append([time.process_time(), 0.0])

        def on_end(self, ev):
            t0, child = self.stack.pop()
            dt = time.process_time() - t0
            if self.stack:
                self.stack[-1][1] += dt
            f = getattr((ev.data or {}).get("dispatcher"), "py_func", None)
            name = f"{f.__module__.rsplit('.', 1)[-1]}.{f.__qualname__}" if f else "?"
            records.append((name, dt, dt - child))

    event.register("numba:compile", Listener())
    from fastbowl.bowler import load_bowler
    from fastbowl.model import build_model
    from fastbowl.simulate import simulate

    c_import = time.process_time() - c0
    c0 = time.process_time()
    b = load_bowler("felton2014")
    build_model(b, args.mode)
    c_setup = time.process_time() - c0
    c0, w0 = time.process_time(), time.perf_counter()
    simulate(b, args.mode)
    c_first, w_first = time.process_time() - c0, time.perf_counter() - w0
    c0 = time.process_time()
    simulate(b, args.mode)
    c_second = time.process_time() - c0
    agg = collections.defaultdict(lambda: [0, 0.0, 0.0])
    for name, dt, ex in records:
        a = agg[name]
        a[0] += 1
        a[1] += dt
        a[2] += ex
    print(f"CPU s: import {c_import:.2f}, load + build_model {c_setup:.2f}, first simulate "
          f"{c_first:.2f} ({w_first:.2f} wall; compile {sum(r[2] for r in records):.2f}), "
          f"second simulate {c_second:.2f}")
    for name, (n, inc, ex) in sorted(agg.items(), key=lambda x: -x[1][2])[:args.top]:
        print(f"{ex:7.2f} ({inc:6.2f}) x{n} {name}")


if __name__ == "__main__":
    main()
