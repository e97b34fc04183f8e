#!/usr/bin/env python3
"""Call overhead of the Python bindings for the 8-branch inverse: one pose per call, and 10^4 poses in
one `inverse_batch` call, against the C++ time per pose (the fulcrum_bench_kinematics OpwInverse8
benchmark in the same session, when its binary is given).

    PYTHONPATH=build/python /usr/bin/python3 scripts/time_python_inverse.py \
        [--bench build/benchmarks/fulcrum_bench_kinematics] [--repeats 7]

Prints medians over the repeats and the ratio batch / C++ (the issue's target: <= 1.2).
"""
import argparse
import json
import statistics
import subprocess
import time

import numpy as np

from fulcrum import kinematics as k


def cpp_ns_per_pose(bench, repeats):
    out = subprocess.run([bench, "--benchmark_filter=BM_OpwInverse8Branches$", f"--benchmark_repetitions={repeats}",
                          "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    runs = json.loads(out)["benchmarks"]
    median = [r for r in runs if r.get("aggregate_name") == "median"][0]
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6}[median["time_unit"]]
    return median["real_time"] * scale


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bench", help="fulcrum_bench_kinematics, for the C++ figure in the same session")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--poses", type=int, default=10000)
    args = parser.parse_args()
    m = k.robot_model("rv6sl")
    rng = np.random.default_rng(1)
    qs = rng.uniform(m.limits.lower, m.limits.upper, size=(args.poses, 6))
    T = np.stack([k.forward(m.geometry, q) for q in qs])
    single, batch = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        for i in range(2000):
            k.inverse(m.geometry, T[i])
        single.append((time.perf_counter() - t0) / 2000 * 1e9)
        t0 = time.perf_counter()
        k.inverse_batch(m.geometry, T)
        batch.append((time.perf_counter() - t0) / args.poses * 1e9)
    s, b = statistics.median(single), statistics.median(batch)
    print(f"python, one pose per call (inverse):      {s:8.0f} ns per pose")
    print(f"python, {args.poses} poses in one call (inverse_batch): {b:8.0f} ns per pose")
    if args.bench:
        c = cpp_ns_per_pose(args.bench, args.repeats)
        print(f"C++ BM_OpwInverse8Branches (same session):        {c:8.0f} ns per pose")
        print(f"batch / C++ = {b / c:.2f}, one call / C++ = {s / c:.1f}")


if __name__ == "__main__":
    main()
