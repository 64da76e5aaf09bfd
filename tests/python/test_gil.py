"""Long calls release the GIL.

1. While one Python thread is inside a map call, another Python thread keeps running Python
   code (it could not while the call held the GIL). Independent of the machine's load.
2. Two Python threads computing a map at once (threads=1 each) take clearly less wall time
   than the same two calls one after the other. That needs a second core that is free: the
   library's own two-thread map shows whether there is one (ctest runs this alone,
   RUN_SERIAL, but the machine may be shared); without one the timing is skipped, not
   passed."""

import os
import threading
import time

import pytest

import vergence
from conftest import PAPER_RIG


@pytest.fixture(scope="module")
def work():
    est = vergence.Rig.load(PAPER_RIG)
    truth = est.perturb("inward=5")

    def make(n):
        def run(threads=1):
            vergence.stability_map(truth, est, x=f"-0.3:0.6:{n}", y=f"-0.4:0.4:{n}", z=0,
                                   reduction="full", eigenvalues=True, threads=threads)
        return run

    # A call long enough to measure on this machine, however fast: at least 0.15 s (400 x 400
    # points took 0.08 s on a quiet 2-core machine, 0.25 s on a loaded one).
    n = 400
    run = make(n)
    run()  # warm up
    while n < 4000:
        # The best of three, so that a moment of load does not pick a size that is too small
        # once the machine is quiet again (two calls must then still take over 0.2 s).
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            run()
            best = min(best, time.perf_counter() - t0)
        if best >= 0.15:
            break
        n = int(n * 1.5)
        run = make(n)
    return run


def test_python_runs_during_a_map(work):
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=count)
    t.start()
    try:
        time.sleep(0.05)
        # The counter's rate with the GIL free (this thread asleep).
        a, t0 = ticks[0], time.perf_counter()
        time.sleep(0.2)
        rate = (ticks[0] - a) / (time.perf_counter() - t0)
        before, t0 = ticks[0], time.perf_counter()
        work()
        during, seconds = ticks[0] - before, time.perf_counter() - t0
    finally:
        stop.set()
        t.join()
    # Holding the GIL, the counter would run only in the few switch intervals (5 ms) of the
    # call's Python parts; released, for most of the call (it may share its core).
    assert seconds > 0.1
    assert during > 0.3 * rate * seconds, (during, rate * seconds)


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores")
def test_two_threads_map_at_once(work):
    best_serial, best_parallel, best_library = float("inf"), float("inf"), float("inf")
    for _ in range(5):  # the best of five: the machine may be shared
        t0 = time.perf_counter()
        work()
        work()
        best_serial = min(best_serial, time.perf_counter() - t0)
        t0 = time.perf_counter()
        work(2)
        work(2)
        best_library = min(best_library, time.perf_counter() - t0)
        threads = [threading.Thread(target=work) for _ in range(2)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        best_parallel = min(best_parallel, time.perf_counter() - t0)
    assert best_serial > 0.2  # long enough to measure
    if best_library > 0.8 * best_serial:
        pytest.skip(f"no free second core: the library's two-thread map took {best_library:.3f}"
                    f" s against {best_serial:.3f} s on one")
    assert best_parallel < 0.85 * best_serial, (best_parallel, best_serial, best_library)
