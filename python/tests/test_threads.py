"""Long calls release the GIL (other Python threads run, two calls run in parallel) and honour
Ctrl-C (KeyboardInterrupt; the next call runs normally)."""

from __future__ import annotations

import json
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
    ratios = []
    # The best of three rounds: another process on the machine may take a core for a while.
    for _ in range(3):
        t0 = time.perf_counter()
        seq = [work(s), work(s)]
        one = time.perf_counter() - t0
        t0 = time.perf_counter()
        with ThreadPoolExecutor(2) as pool:
            par = list(pool.map(work, [s, s]))
        two = time.perf_counter() - t0
        assert par == seq
        ratios.append(two / one)
    assert min(ratios) < 0.8, f"two threads / one thread: {ratios}"


CHILD = textwrap.dedent(
    """
    import os, signal, sys, threading, time
    import cavoid
    # Python leaves SIGINT alone when it starts with SIGINT ignored (a background job of a
    # non-interactive shell): install the KeyboardInterrupt handler a terminal would give.
    signal.signal(signal.SIGINT, signal.default_int_handler)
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


CHILD_THREADS = textwrap.dedent(
    """
    import os, signal, sys, threading, time
    from concurrent.futures import ThreadPoolExecutor
    import cavoid
    signal.signal(signal.SIGINT, signal.default_int_handler)  # as in CHILD
    outcomes = []
    stop = threading.Event()

    def side():
        # Short calls, one after the other, while the main thread's call is interrupted.
        while not stop.is_set():
            try:
                r = cavoid.falsify("example-a", budget=4, method="random", threads=1, horizon=20.0)
                outcomes.append(r["outcome"]["stopped_by"])
            except KeyboardInterrupt:
                outcomes.append("KeyboardInterrupt")
            except Exception as e:
                outcomes.append(f"{type(e).__name__}: {e}")

    t = threading.Thread(target=side)
    t.start()
    time.sleep(0.5)
    threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    try:
        cavoid.falsify("example-a", budget=1_000_000, method="random", threads=1)
    except KeyboardInterrupt:
        pass
    time.sleep(1.0)
    stop.set()
    t.join()
    # A pool whose main thread waits on futures: cavoid.interrupt() from its handler.
    t0 = time.perf_counter()
    threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    with ThreadPoolExecutor(2) as pool:
        futures = [pool.submit(cavoid.falsify, "example-a", budget=1_000_000, method="random", threads=1) for _ in range(2)]
        try:
            [f.result() for f in futures]
        except KeyboardInterrupt:
            cavoid.interrupt()
        errors = [type(f.exception()).__name__ for f in futures]
    import json
    print(json.dumps({"outcomes": outcomes, "errors": errors, "seconds": time.perf_counter() - t0}))
    """
)


def test_an_interrupt_never_passes_a_partial_result_to_another_thread():
    r = subprocess.run(
        [sys.executable, "-c", CHILD_THREADS], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stdout + r.stderr
    out = json.loads(r.stdout)
    outcomes = out["outcomes"]
    assert outcomes, "the side thread ran no call"
    # Each call either completed (stopped by its budget) or raised KeyboardInterrupt.
    assert set(outcomes) <= {"budget", "KeyboardInterrupt"}, outcomes
    assert "KeyboardInterrupt" in outcomes, outcomes
    # The pool's calls stopped within seconds of cavoid.interrupt().
    assert out["errors"] == ["KeyboardInterrupt"] * 2 and out["seconds"] < 5.0, out
