#!/usr/bin/env python3
"""Two kinds of evaluation_bench runs in alternating rounds, side by side (bench/numerics_cost.sh,
bench/ode_build.sh): reads DIR/BASE.R.csv and DIR/OTHER.R.csv (Google Benchmark's csv, R = 1 ..
ROUNDS) and prints per benchmark each round's CPU time (ms per evaluation) of both kinds and the
median ratio OTHER / BASE, with its range. The benchmarks' "hexapod:0/1" argument reads as the robot.

    bench_rounds.py DIR ROUNDS BASE OTHER
"""
import csv
import statistics
import sys

ROBOTS = {"hexapod:0": "quadruped", "hexapod:1": "hexapod"}


def cpu_times(folder, kind, rounds):
    """{benchmark: [cpu time of round 1, 2, ...]} of one kind."""
    times = {}
    for r in range(1, rounds + 1):
        with open(f"{folder}/{kind}.{r}.csv") as f:
            rows = [row for row in csv.reader(f) if row and row[0].startswith("BM_")]
        for row in rows:
            name = row[0]
            for arg, robot in ROBOTS.items():
                name = name.replace(arg, robot)
            times.setdefault(name.split("/min_time")[0], []).append(float(row[3]))  # cpu_time
    return times


def main():
    folder, rounds, base, other = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    a, b = cpu_times(folder, base, rounds), cpu_times(folder, other, rounds)
    for name in a:
        ratios = [y / x for x, y in zip(a[name], b[name])]
        print(f"{name:36s} {base} {' '.join(f'{x:8.3f}' for x in a[name])} | {other} "
              f"{' '.join(f'{x:8.3f}' for x in b[name])} | {other}/{base} median {statistics.median(ratios):.3f} "
              f"(range {min(ratios):.3f}-{max(ratios):.3f})")


if __name__ == "__main__":
    main()
