#!/usr/bin/env python3
"""Whole-process wall time of commands, run alternately (the machine is noisy).

    /usr/bin/python3 bench/startup.py N 'CMD 1' 'CMD 2' ...

Runs every command once per round, N rounds, and prints each command's median
wall time in ms (subprocess start to exit, output discarded). Compare binaries
by giving the same command line with each binary.
"""
import shlex
import statistics
import subprocess
import sys
import time


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    n = int(sys.argv[1])
    cmds = [shlex.split(c) for c in sys.argv[2:]]
    times = [[] for _ in cmds]
    for _ in range(n):
        for j, c in enumerate(cmds):
            t = time.perf_counter()
            subprocess.run(c, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            times[j].append((time.perf_counter() - t) * 1e3)
    for c, t in zip(sys.argv[2:], times):
        print(f"{statistics.median(t):8.2f} ms  {c}")


if __name__ == "__main__":
    main()
