#!/usr/bin/env python3
"""How long this host withholds a CPU from a real-time thread (docs/timing.md, "Host stalls").

One process per CPU, pinned to it, at SCHED_FIFO priority 70 when permitted, wakes every 1 ms
and records how late it woke. Nothing of visforce runs: what it sees is the machine (hypervisor,
kernel), not the emulator. With --busy N, N busy processes (like `yes > /dev/null`) run beside it.

Usage:
    host_stall_probe.py [--seconds 60] [--busy 2] [--report-ms 5]

Prints per CPU the wake-ups, the lateness p99 and max, the counts beyond 1, 5 and 20 ms, and every
stall beyond --report-ms with its time, so one sees whether the CPUs stall together (the whole
machine) or one at a time (a virtual CPU descheduled).
"""

import argparse
import multiprocessing as mp
import os
import time


def probe(cpu, seconds, report_ms, out):
    os.sched_setaffinity(0, {cpu})
    policy = 'SCHED_FIFO 70'
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(70))
    except PermissionError:
        policy = 'SCHED_OTHER (no right to SCHED_FIFO)'
    period = 1_000_000  # ns
    t0 = time.monotonic_ns()
    release = t0
    late_us, stalls = [], []
    while release - t0 < seconds * 1e9:
        release += period
        delay = release - time.monotonic_ns()
        if delay > 0:
            time.sleep(delay * 1e-9)
        woke = time.monotonic_ns()
        late = (woke - release) // 1000
        late_us.append(late)
        if late > report_ms * 1000:
            stalls.append(((release - t0) * 1e-9, late / 1000))
        if late > period // 1000:
            release = woke  # do not run the missed releases back to back
    out.put((cpu, policy, late_us, stalls))


def busy():
    while True:
        pass


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--seconds', type=float, default=60.0)
    ap.add_argument('--busy', type=int, default=0, help='busy processes beside the probe')
    ap.add_argument('--report-ms', type=float, default=5.0)
    a = ap.parse_args()
    if a.seconds <= 0 or a.busy < 0 or a.report_ms <= 0:
        ap.error('--seconds and --report-ms must be positive, --busy not negative')
    hogs = [mp.Process(target=busy, daemon=True) for _ in range(a.busy)]
    for h in hogs:
        h.start()
    q = mp.Queue()
    cpus = sorted(os.sched_getaffinity(0))
    procs = [mp.Process(target=probe, args=(c, a.seconds, a.report_ms, q)) for c in cpus]
    for p in procs:
        p.start()
    results = sorted(q.get() for _ in procs)
    for p in procs:
        p.join()
    for h in hogs:
        h.terminate()
    print(f'{a.seconds:g} s, {a.busy} busy process(es) beside the probe')
    for cpu, policy, late, stalls in results:
        s = sorted(late)
        p99 = s[min(len(s) - 1, int(0.99 * len(s)))]
        beyond = {ms: sum(1 for x in late if x > ms * 1000) for ms in (1, 5, 20)}
        print(f'CPU {cpu} ({policy}): {len(late)} wake-ups, lateness p99 {p99} us, max {s[-1] / 1000:.1f} ms; '
              f'beyond 1 ms: {beyond[1]}, 5 ms: {beyond[5]}, 20 ms: {beyond[20]}')
        for at, ms in stalls:
            print(f'    stall {ms:7.1f} ms at {at:8.3f} s')


if __name__ == '__main__':
    main()
