"""jitcache.call (a compiled kernel called through its own compiled code) and the parallel
first-run compilation (simulate.precompile): the cache still hits in a new process, results and
exceptions come through, a caller compiled against a deferred kernel runs once the kernel is
there, and the precompile list types each kernel as the run calls it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

KERNEL = '''
from numba import njit

@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True)
def heavy(a, x, flag):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * x
    if flag:
        a[0] = s
    return s / a.shape[0]
'''

CALLER = '''
from numba import njit
from fastbowl.simulate.jitcache import call
from toy_kernel import heavy

@njit(cache=True)
def caller(a, x):
    t = 0.0
    for k in range(3):
        t += call(heavy, (a, x * k, k == 2))
    return t
'''

RUN = '''
import json, sys
import numpy as np
from fastbowl.simulate import jitcache
jitcache.RETURNS["toy_kernel.heavy"] = __import__("numba").types.float64
if sys.argv[1] == "defer":  # compile the caller only, into the cache, against a placeholder
    jitcache.defer({"toy_kernel.heavy"})
    from toy_caller import caller
    from numba import typeof
    caller.compile((typeof(np.zeros(1)), typeof(1.0)))
    from toy_kernel import heavy
    print(json.dumps({"heavy_compiled": len(heavy.overloads)}))
    sys.exit()
from toy_caller import caller
from toy_kernel import heavy
a = np.arange(5.0)
out = {"value": caller(a, 2.0), "a0": a[0]}
try:
    caller(np.zeros(0), 1.0)
    out["raised"] = None
except ZeroDivisionError as e:
    out["raised"] = "ZeroDivisionError"
out["caller_hits"] = sum(caller.stats.cache_hits.values())
out["caller_misses"] = sum(caller.stats.cache_misses.values())
out["heavy_hits"] = sum(heavy.stats.cache_hits.values())
print(json.dumps(out))
'''


def _run(tmp_path, mode="run"):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path)] + sys.path))
    r = subprocess.run([sys.executable, str(tmp_path / "run.py"), mode], env=env,
                       capture_output=True, text=True, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def _toys(tmp_path):
    (tmp_path / "toy_kernel.py").write_text(textwrap.dedent(KERNEL))
    (tmp_path / "toy_caller.py").write_text(textwrap.dedent(CALLER))
    (tmp_path / "run.py").write_text(textwrap.dedent(RUN))


def test_call_runs_the_kernel_and_the_cache_hits_in_a_new_process(tmp_path):
    _toys(tmp_path)
    first = _run(tmp_path)
    # a = 0..4, x = 2: k = 0 -> 0, k = 1 -> 20 / 5, k = 2 -> 40 / 5 and a[0] = 40
    assert first["value"] == 12.0 and first["a0"] == 40.0
    assert first["raised"] == "ZeroDivisionError"  # the kernel's exception, through the caller
    assert first["caller_misses"] == 1 and first["caller_hits"] == 0
    second = _run(tmp_path)
    assert second["value"] == 12.0 and second["raised"] == "ZeroDivisionError"
    # loaded from the cache in the new process, the kernel with it (the caller's reload hook)
    assert second["caller_misses"] == 0 and second["caller_hits"] == 1
    assert second["heavy_hits"] == 1


def test_a_caller_compiled_against_a_deferred_kernel_runs_once_loaded(tmp_path):
    _toys(tmp_path)
    assert _run(tmp_path, "defer") == {"heavy_compiled": 0}
    out = _run(tmp_path)
    assert out["value"] == 12.0 and out["a0"] == 40.0
    assert out["caller_misses"] == 0 and out["caller_hits"] == 1  # the deferred compile's entry


def test_precompile_types_each_kernel_as_the_run_calls_it(monkeypatch):
    """Every kernel of simulate.precompile.kernels, with the argument types listed there, is one
    the runs compiled or loaded (so the children's cache entries are the ones a run loads), and
    the parts name only listed kernels."""
    from fastbowl.simulate import jitcache, precompile, simulate
    from fastbowl.simulate.simulator import Simulator

    sim = Simulator("felton2014", "torque")
    sim.run(observe="summary")
    simulate("felton2014", "torque")
    ks = precompile.kernels(sim)
    for name, (disp, args) in ks.items():
        assert tuple(args) in disp.overloads, name
    for part in precompile.PARTS:
        assert set(part) <= set(ks)
    assert set(jitcache.RETURNS) <= set(ks)  # every kernel called through call() is listed
    monkeypatch.setenv("FASTBOWL_PARALLEL_JIT", "1")  # whatever the load
    monkeypatch.setattr(precompile, "_CHECKED", set())
    assert not precompile.wanted(sim)  # cached: no children
    assert not precompile.wanted(sim)  # and checked once per process and configuration
