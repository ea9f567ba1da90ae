"""Benchmark of the mechanics: elastica solve time and lumped-mode simulator step rate.

Run:  python benchmarks/bench_mechanics.py [--json]

Prints the time of one warm-started elastica solve at 64 nodes (the public
``solve_cantilever`` and the bare numba kernel) and the number of ``Simulator.step(0.1)``
calls per second in lumped mode (paper simulation 1, one core). With ``--json`` the last line
is a JSON object with the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from parachute_env.physics import kernels
from parachute_env.physics.elastica import solve_cantilever
from parachute_env.simulator import Simulator


def best_of(fn, repeats=5):
    return min(fn() for _ in range(repeats))


def bench_elastica(n_nodes=64, calls=2000):
    length, b, w = 20.0, 4.8e6, 1.8 * 9.8
    base = solve_cantilever(length, b, (-2000.0, -5000.0), weight_per_length=w, n_nodes=n_nodes)
    forces = np.column_stack([np.full(calls, -2000.0), -5000.0 + 10.0 * np.sin(np.arange(calls))])

    def public():
        t = time.perf_counter()
        for f in forces:
            solve_cantilever(length, b, f, weight_per_length=w, n_nodes=n_nodes, initial=base)
        return (time.perf_counter() - t) / calls

    theta0 = base.segment_angle
    q = np.zeros(n_nodes)
    d = length / (n_nodes - 1)

    def kernel():
        t = time.perf_counter()
        for f in forces:
            kernels.elastica_newton(theta0, 0.0, d, b, f[0], f[1], w, q, 1e-11, 60, 0.5)
        return (time.perf_counter() - t) / calls

    return best_of(public), best_of(kernel)


def bench_lumped_steps(steps=3000):
    sim = Simulator.paper(1)
    for _ in range(50):  # compile and warm up
        sim.step(0.1)

    def run():
        sim.reset()
        t = time.perf_counter()
        for _ in range(steps):
            sim.step(0.1)
        return (time.perf_counter() - t) / steps

    return 1.0 / best_of(run, 3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="end with a JSON line")
    args = parser.parse_args()
    public, kernel = bench_elastica()
    rate = bench_lumped_steps()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print(f"elastica solve, 64 nodes, warm start: {public * 1e6:8.1f} us (solve_cantilever), "
          f"{kernel * 1e6:6.1f} us (numba kernel)")
    print(f"lumped Simulator.step(0.1): {rate:8.0f} steps/s (paper simulation 1, 300 s run)")
    if args.json:
        print(json.dumps({"elastica_solve_us": public * 1e6, "elastica_kernel_us": kernel * 1e6,
                          "lumped_steps_per_second": rate}))


if __name__ == "__main__":
    main()
