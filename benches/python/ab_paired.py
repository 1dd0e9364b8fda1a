#!/usr/bin/env python3
"""Two builds of homog in one process, timed call by call against each other (no peers).

`ab_builds.py` times two builds inside compare_peers.py's protocol, beside OpenCV and
PoseLib; on this shared host its medians move by a few percent between runs. This script
times only the two builds, alternating them call by call, which is less noisy: for each of
compare_peers.CONFIGS, 30 seeded problems (`compare_peers.make(seed, n, ratio, sigma=1.0)`)
× 5 calls per build, the order of the pair flipping with `(seed + rep) % 2`, and it prints
the median time of each build and the median of the per-call ratio B/A (each B call over the
A call of the same problem and repetition). A ratio above 1 means B is slower.

Usage (from the repository root, with the bench venv of compare_peers.py; DIR holds the two
builds unpacked as packages `homog_a` and `homog_b`, as ab_builds.py's docstring shows):

    .venv-bench/bin/python benches/python/ab_paired.py DIR
"""

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_peers as cp  # noqa: E402

SEEDS = 30
CALLS = 5


def main():
    where = sys.argv[1] if len(sys.argv) > 1 else "/tmp/ab"
    sys.path.insert(0, where)
    import homog_a  # noqa: PLC0415
    import homog_b  # noqa: PLC0415

    print(f"A = {os.path.dirname(homog_a.__file__)}, B = {os.path.dirname(homog_b.__file__)}")
    for n, r in cp.CONFIGS:
        ta, tb = [], []
        for s in range(SEEDS):
            src, dst, _, _ = cp.make(s, n, r, sigma=1.0)
            for rep in range(CALLS):
                pair = ((homog_a, ta), (homog_b, tb))
                for mod, acc in pair if (s + rep) % 2 == 0 else pair[::-1]:
                    t0 = time.perf_counter_ns()
                    mod.estimate_homography(src, dst)
                    acc.append(time.perf_counter_ns() - t0)
        ta, tb = np.array(ta), np.array(tb)
        print(f"N = {n}, {r:.0%}: A {np.median(ta) / 1e3:.1f} µs, B {np.median(tb) / 1e3:.1f} µs, "
              f"median paired B/A {np.median(tb / ta):.3f}")


if __name__ == "__main__":
    main()
