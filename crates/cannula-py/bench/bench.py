"""Speed of the Python package, measured in one process (not a timed test):

1. the per-call overhead of ``robot.solve`` over the Rust solve alone (the hidden helper
   ``cannula._cannula._rust_solve_loop`` runs the library's ``cannula::solve`` n times with
   no Python in the loop) on the paper pair (examples/paper-pair.toml's configuration);
2. the speed-up of ``robot.solve_many`` on 10^5 configurations of the paper pair with two
   threads over one.

    python crates/cannula-py/bench/bench.py [--calls N] [--configs M] [--rounds R]

Each figure is the best of R rounds (the machine may be shared); the load average is printed.
"""

import argparse
import math
import os
import time

import numpy as np

import cannula
from cannula._cannula import _rust_solve_loop


def paper_pair():
    tube = cannula.Tube(length=0.30, curvature=12.0, bending_stiffness=1.0,
                        torsional_stiffness=1.0 / 1.3)
    return cannula.Robot([tube, tube])


def python_loop(robot, ext, rot, n):
    solve = robot.solve
    start = time.perf_counter()
    for _ in range(n):
        solve(ext, rot)
    return time.perf_counter() - start


def overhead(robot, calls, rounds):
    ext_list, rot_list = [0.10, 0.10], [0.0, math.radians(160.0)]
    ext_arr, rot_arr = np.array(ext_list), np.array(rot_list)
    _rust_solve_loop(robot, ext_list, rot_list, calls // 10)  # warm up
    python_loop(robot, ext_list, rot_list, calls // 10)
    rust, py_list, py_arr = [], [], []
    for _ in range(rounds):  # interleaved, so a change of load hits all three
        rust.append(_rust_solve_loop(robot, ext_list, rot_list, calls) / calls)
        py_list.append(python_loop(robot, ext_list, rot_list, calls) / calls)
        py_arr.append(python_loop(robot, ext_arr, rot_arr, calls) / calls)
    r, pl, pa = min(rust), min(py_list), min(py_arr)
    print(f"robot.solve, paper pair, {calls} calls, best of {rounds}:")
    print(f"  Rust cannula::solve alone     {r * 1e6:8.2f} µs/call")
    print(f"  robot.solve(list, list)       {pl * 1e6:8.2f} µs/call   overhead {(pl - r) * 1e6:6.2f} µs"
          f" ({pl / r:.3f}×)")
    print(f"  robot.solve(ndarray, ndarray) {pa * 1e6:8.2f} µs/call   overhead {(pa - r) * 1e6:6.2f} µs"
          f" ({pa / r:.3f}×)")


def batch(m):
    """m configurations along a path: the angle between the tubes sweeps 0..180° at each of
    m/1000 extensions (consecutive rows are neighbours, as warm starts want)."""
    per = 1000
    rows = m // per
    angles = np.radians(np.linspace(0.0, 180.0, per))
    ext = np.repeat(np.linspace(0.02, 0.12, rows), per)
    rot = np.column_stack([np.zeros(rows * per), np.tile(angles, rows)])
    return np.column_stack([ext, ext]), rot


def speedup(robot, configs, rounds):
    ext, rot = batch(configs)
    robot.solve_many(ext[:2000], rot[:2000])  # warm up
    t1, t2 = [], []
    for _ in range(rounds):
        start = time.perf_counter()
        a = robot.solve_many(ext, rot, threads=1)
        t1.append(time.perf_counter() - start)
        start = time.perf_counter()
        b = robot.solve_many(ext, rot, threads=2)
        t2.append(time.perf_counter() - start)
        assert np.array_equal(a, b)
    one, two = min(t1), min(t2)
    print(f"robot.solve_many, {len(ext)} configurations of the paper pair, best of {rounds}:")
    print(f"  1 thread   {one:7.3f} s   ({one / len(ext) * 1e6:.2f} µs/configuration)")
    print(f"  2 threads  {two:7.3f} s   speed-up {one / two:.2f}×")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--calls", type=int, default=20000)
    p.add_argument("--configs", type=int, default=100_000)
    p.add_argument("--rounds", type=int, default=5)
    args = p.parse_args()
    print(f"cannula {cannula.__version__}, {os.cpu_count()} cores, load average "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    robot = paper_pair()
    overhead(robot, args.calls, args.rounds)
    speedup(robot, args.configs, max(1, args.rounds // 2))


if __name__ == "__main__":
    main()
