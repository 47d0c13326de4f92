"""Timings of the Python package for docs/performance.md (not a test).

    python crates/neurotrack-py/bench/bench_run.py            # both measurements
    python crates/neurotrack-py/bench/bench_run.py run        # neurotrack.run per controller
    python crates/neurotrack-py/bench/bench_run.py threads [n] # 1 vs 2 threads, n runs (32)
    python crates/neurotrack-py/bench/bench_run.py faults     # page faults and system time
    python crates/neurotrack-py/bench/bench_run.py count dnn-ism 2   # for callgrind

`run`: the median (and min) of `neurotrack.run(paper, controller)` over 10 repeats with timeit,
series kept, to compare with criterion's `run/<controller>/series` of
`cargo bench -p neurotrack --bench steps`. `threads`: n (default 32) paper runs of dnn-ism, one after the
other and on a ThreadPoolExecutor with 2 workers; the speed-up is the ratio of the wall times.
`faults`: minor page faults and system time per dnn-ism run (getrusage), on the main thread, on
one worker thread and on two, with and without the series.
`count <controller> <n>`: nothing but `n` runs, for instruction counts under callgrind against
the Rust example `run_series` (the per-run count is the difference of n = 2 and n = 1).
"""

import resource
import statistics
import sys
import time
import timeit
from concurrent.futures import ThreadPoolExecutor

import neurotrack as nt

scn = nt.Scenario.preset("paper")
what = sys.argv[1:] or ["run", "threads"]

if what[0] == "count":
    for _ in range(int(what[2])):
        nt.run(scn, controller=what[1])
    sys.exit(0)

if "faults" in what:
    n = 6
    for workers in (0, 1, 2):
        for series in (True, False):
            def one(_, series=series):
                return nt.run(scn, controller="dnn-ism", series=series)
            one(0)
            r0 = resource.getrusage(resource.RUSAGE_SELF)
            if workers == 0:
                for i in range(n):
                    one(i)
            else:
                with ThreadPoolExecutor(max_workers=workers) as pool:
                    list(pool.map(one, range(n)))
            r1 = resource.getrusage(resource.RUSAGE_SELF)
            where = "main thread" if workers == 0 else f"{workers} worker(s)"
            print(f"{where}, series={series}: "
                  f"{(r1.ru_minflt - r0.ru_minflt) / n:.0f} minor faults/run, "
                  f"system {(r1.ru_stime - r0.ru_stime) / n * 1e3:.1f} ms/run, "
                  f"user {(r1.ru_utime - r0.ru_utime) / n * 1e3:.1f} ms/run")

if "run" in what:
    for c in ("dnn-ism", "c30"):
        nt.run(scn, controller=c)  # warm-up (and the reference scan)
        ts = timeit.repeat(lambda: nt.run(scn, controller=c), number=1, repeat=10)
        print(f"run/{c}/series: median {statistics.median(ts) * 1e3:.1f} ms, "
              f"min {min(ts) * 1e3:.1f} ms (10 runs)")

if "threads" in what:
    # 32 runs a phase (about 4 s on one thread): with 8 (about 1 s) the ratio of two short wall
    # times scattered from 1.3x to 2.2x on an idle machine (docs/performance.md).
    i = what.index("threads")
    n = int(what[i + 1]) if len(what) > i + 1 and what[i + 1].isdigit() else 32
    nt.run(scn, controller="dnn-ism")
    for rep in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            nt.run(scn, controller="dnn-ism")
        t1 = time.perf_counter() - t0
        with ThreadPoolExecutor(max_workers=2) as pool:
            t0 = time.perf_counter()
            list(pool.map(lambda _: nt.run(scn, controller="dnn-ism"), range(n)))
            t2 = time.perf_counter() - t0
        print(f"{n} runs: 1 thread {t1:.2f} s, 2 threads {t2:.2f} s, speed-up {t1 / t2:.2f}x")
