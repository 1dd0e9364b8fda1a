#!/usr/bin/env python3
"""How much a homog call slows down when another estimator ran just before it in the process.

compare_peers.py interleaves the peers call by call, so every homog call follows an OpenCV or
PoseLib call, which evicts homog's code and data from the caches and retrains the branch
predictors. This script times homog alone and right after each neighbour, on the same problems
(40 seeds × 3 calls, medians), and counts page faults during the homog calls:

    .venv-bench/bin/python benches/python/neighbour_effect.py [N] [outlier_ratio]
"""
import os
import resource
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_peers as cp  # noqa: E402
import cv2  # noqa: E402
import homog  # noqa: E402
import poselib  # noqa: E402


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    ratio = float(sys.argv[2]) if len(sys.argv) > 2 else 0.3
    cv2.setNumThreads(1)
    probs = [cp.make(s, n, ratio, sigma=1.0)[:2] for s in range(40)]
    neighbours = {
        "alone": lambda s, d: None,
        "after cv2 USAC_MAGSAC": lambda s, d: cv2.findHomography(s, d, cv2.USAC_MAGSAC, 3.0),
        "after cv2 RANSAC": lambda s, d: cv2.findHomography(s, d, cv2.RANSAC, 3.0),
        "after PoseLib": lambda s, d: poselib.estimate_homography(s, d, {"max_reproj_error": 3.0}, {}),
    }
    print(f"N = {n}, {ratio:.0%} outliers; homog {homog.__version__}")
    for name, before in neighbours.items():
        ts, faults = [], []
        for src, dst in probs:
            for _ in range(3):
                before(src, dst)
                f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
                t0 = time.perf_counter_ns()
                homog.estimate_homography(src, dst)
                ts.append(time.perf_counter_ns() - t0)
                faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
        print(f"{name:24s} median {np.median(ts) / 1e3:7.1f} µs   page faults per call {np.mean(faults):.2f}")


if __name__ == "__main__":
    main()
