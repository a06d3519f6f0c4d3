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
    # Progress-based, no clock: the call's progress callable runs on the calling thread every
    # 50 ms of the call; had the call held the GIL, the counting thread could not have counted
    # between two of them. Released, it counts between every two.
    ticks = [0]
    seen = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    try:
        qsphere.profile(reference, rays=8_000_000, threads=1, progress=lambda f: seen.append((f, ticks[0])))
    finally:
        stop.set()
        t.join()
    during = [c for f, c in seen if f < 1.0]  # the calls while rays were being cast
    assert len(during) >= 2, seen  # 8·10⁶ rays on one thread take many 50 ms intervals
    # Each callback hands the counter the GIL once (about one tick); released between them for
    # 50 ms, it counts dozens of 1 ms ticks.
    assert max(b - a for a, b in zip(during, during[1:])) >= 10, seen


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
    # One call of 4·10⁷ directions (about 5 s here), interrupted half a second in: the
    # KeyboardInterrupt says how far the work got (completed_fraction, by chunks of 2¹⁸
    # directions); a call that ignored the signal would have run to its end (1.0).
    code, out, err = interrupt(
        """
        import os, numpy as np, qsphere
        p = qsphere.Particle(os.path.join(os.environ["QSPHERE_DATA"], "particles", "reference.json"))
        d = np.random.default_rng(0).normal(size=(40_000_000, 3))
        print("started", flush=True)
        try:
            qsphere.rho(p, d)
            print("finished")
        except KeyboardInterrupt as e:
            print("interrupted", e.completed_fraction)
        """,
        data,
    )
    words = out.split()
    assert words[-2] == "interrupted", (out, err)
    assert float(words[-1]) < 1.0, out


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
            print("interrupted", len(q.spheres), q.meta["interrupted"], q.meta["evaluations"] > 0,
                  0 < e.completed_fraction < 1)
        """,
        data,
    )
    # completed_fraction: a part of the 600 s budget, not the whole.
    assert out.strip().endswith("interrupted 40 True True True"), (out, err)
