"""Long calls release the GIL (other Python threads run, two calls run in parallel) and honour
Ctrl-C (KeyboardInterrupt; the next call runs normally)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import cavoid


def work(s):
    # About 0.05 s each (Example A, continuous loop, 120 s).
    return [cavoid.simulate(s, record_every=None).summary["min_distance"] for _ in range(12)]


def test_other_python_threads_run_during_a_call():
    s = cavoid.Scenario.example_a()
    ticks = 0
    stop = threading.Event()

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1

    t = threading.Thread(target=count)
    t.start()
    before = ticks
    cavoid.falsify(s, budget=16, method="random", threads=1)
    during = ticks - before
    stop.set()
    t.join()
    # With the GIL held for the whole call the counter would hardly move (only at the 5 ms
    # switch interval while the call starts and ends).
    assert during > 10_000, during


def test_two_threads_are_faster_than_one_and_agree():
    s = cavoid.Scenario.example_a()
    work(s)  # warm up
    t0 = time.perf_counter()
    seq = [work(s), work(s)]
    one = time.perf_counter() - t0
    t0 = time.perf_counter()
    with ThreadPoolExecutor(2) as pool:
        par = list(pool.map(work, [s, s]))
    two = time.perf_counter() - t0
    assert par == seq
    assert two < 0.8 * one, f"two threads {two:.3f} s, one thread {one:.3f} s"


CHILD = textwrap.dedent(
    """
    import os, signal, sys, threading, time
    import cavoid
    t0 = time.perf_counter()
    threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    try:
        cavoid.falsify("example-a", budget=1_000_000, method="random")
    except KeyboardInterrupt:
        late = time.perf_counter() - t0 - 1.0
        # The interrupt request is cleared: the next call runs to its end.
        run = cavoid.simulate("example-a", mode="sampled", horizon=5.0)
        print(f"interrupted {late:.3f} {run.holds}")
        sys.exit(0)
    print("not interrupted")
    sys.exit(1)
    """
)


def test_ctrl_c_interrupts_a_long_call_promptly():
    r = subprocess.run(
        [sys.executable, "-c", CHILD], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stdout + r.stderr
    _, late, holds = r.stdout.split()
    assert float(late) < 2.0, r.stdout
    assert holds == "True"
