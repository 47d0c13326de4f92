"""The per-step cost of a Python controller in nt.run beyond the Python call itself, measured
side by side in one process: a run of a trivial controller (it returns the reference's
feed-forward) against the same number of bare calls of its `update`, each the median of 7.

    python crates/neurotrack-py/benches/user_controller_overhead.py
"""

import statistics
import time

import neurotrack as nt

STEPS = 10_001  # 10 s at dt = 1 ms: the samples of the run


class Feedforward:
    def update(self, t, pose, ref):
        return ref[3], ref[4]


def main():
    scn = nt.Scenario.preset("paper")
    ctl = Feedforward()
    runs, calls = [], []
    for _ in range(7):
        t0 = time.perf_counter()
        nt.run(scn, controller=ctl, duration=10, series=False)
        runs.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for k in range(STEPS):
            ctl.update(k * 1e-3, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.4, 0.1))
        calls.append(time.perf_counter() - t0)
    run_us = statistics.median(runs) * 1e6 / STEPS
    call_us = statistics.median(calls) * 1e6 / STEPS
    print(f"run {run_us:.2f} us/step, bare calls {call_us:.2f} us/step, beyond the call {run_us - call_us:.2f} us/step")


if __name__ == "__main__":
    main()
