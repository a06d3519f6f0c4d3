# Heavy calls release the GIL (other Python threads run meanwhile, several calls run at once) and
# stop on Ctrl-C with KeyboardInterrupt.
import os
import select
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np

import qsphere


def test_other_python_threads_run_while_a_call_computes(reference):
    d = np.random.default_rng(1).normal(size=(2_000_000, 3))
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    start = time.monotonic()
    qsphere.rho(reference, d, threads=1)
    end = time.monotonic()
    stop.set()
    t.join()
    # Had the call held the GIL, the counter could not have ticked between its start and end (at
    # most one tick races the boundaries); released, it ticks about once a millisecond.
    inside = [x for x in ticks if start < x < end]
    assert len(inside) >= 10, (len(inside), end - start)


def test_concurrent_calls_from_two_threads_give_the_serial_results(reference):
    d = np.random.default_rng(2).normal(size=(300_000, 3))
    serial = qsphere.rho(reference, d)
    results = [None, None]

    def run(i):
        results[i] = qsphere.rho(reference, d, threads=1)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(r, serial) for r in results)


def interrupt(code, data):
    """Starts `code` in a fresh interpreter, sends SIGINT half a second after it prints 'started',
    and returns (returncode, stdout, stderr). The child is killed if it does not start within
    60 s or end within 120 s after the signal (a failure, never a hang)."""
    env = dict(os.environ, QSPHERE_DATA=data)
    p = subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=env)
    try:
        ready, _, _ = select.select([p.stdout], [], [], 60)
        assert ready, "the child did not start"
        assert p.stdout.readline().strip() == "started"
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
        return p.returncode, out, err
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()


def test_ctrl_c_interrupts_an_impact_ensemble(data):
    # 10⁶ impacts take minutes here; the interrupt ends the call within one chunk of 2048.
    code, out, err = interrupt(
        """
        import os, qsphere
        scene = qsphere.Scene.load(os.path.join(os.environ["QSPHERE_DATA"], "scenes", "paper.toml"))
        print("started", flush=True)
        try:
            qsphere.impacts(scene, impacts=1_000_000)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted")
        """,
        data,
    )
    assert out.strip().endswith("interrupted"), (out, err)


def test_ctrl_c_interrupts_rho(data):
    # One call of 4·10⁷ directions (about 5 s here); the child first measures its rate on 10⁶, so
    # "stopped early" is judged against this machine's own speed: a call that ignored the signal
    # would run to its end, one that stops does so within a chunk of 2¹⁸ directions.
    code, out, err = interrupt(
        """
        import os, time, numpy as np, qsphere
        p = qsphere.Particle(os.path.join(os.environ["QSPHERE_DATA"], "particles", "reference.json"))
        d = np.random.default_rng(0).normal(size=(40_000_000, 3))
        t = time.monotonic(); qsphere.rho(p, d[:1_000_000]); rate = 1_000_000 / (time.monotonic() - t)
        print("started", flush=True)
        t = time.monotonic()
        try:
            qsphere.rho(p, d)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", time.monotonic() - t, len(d) / rate)
        """,
        data,
    )
    words = out.split()
    assert words[-3] == "interrupted", (out, err)
    elapsed, whole = float(words[-2]), float(words[-1])
    assert elapsed < 0.6 * whole, (elapsed, whole)


def test_ctrl_c_interrupts_the_optimiser_and_keeps_its_best_particle(data):
    # "started" once the progress shows evaluations done (a progress-based cue, not a time): the
    # KeyboardInterrupt then carries the best particle so far, marked interrupted.
    code, out, err = interrupt(
        """
        import os, qsphere
        p = qsphere.Particle(os.path.join(os.environ["QSPHERE_DATA"], "particles", "reference.json"))
        said = []
        def progress(f):
            if f > 0 and not said:
                said.append(1)
                print("started", flush=True)
        try:
            qsphere.optimize(p, n=40, max_seconds=600, progress=progress)
            print("finished")
        except KeyboardInterrupt as e:
            q = e.particle
            print("interrupted", len(q.spheres), q.meta["interrupted"], q.meta["evaluations"] > 0)
        """,
        data,
    )
    assert out.strip().endswith("interrupted 40 True True"), (out, err)
