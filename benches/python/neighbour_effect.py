#!/usr/bin/env python3
"""How much a homog call slows down when another estimator ran just before it in the process.

compare_peers.py interleaves the peers call by call, so every homog call follows an OpenCV or
PoseLib call, which evicts homog's code and data from the caches and retrains the branch
predictors. This script times homog alone and right after each neighbour, on the same problems
(40 seeds × 3 calls, medians), and counts page faults during the homog calls; then it times
a few calls that do almost no work (a 4-point projection by homog and by OpenCV, a numpy add)
alone and right after all four OpenCV/PoseLib calls, to show the part of the slow-down that
any extension call pays (the interpreter, numpy and the binding evicted too):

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

    def all_peers(s, d):
        for f in list(neighbours.values())[1:]:
            f(s, d)

    H, p4 = np.eye(3), np.random.default_rng(0).uniform(0, 100, (4, 2))
    trivial = {
        "homog.estimate_homography": lambda: homog.estimate_homography(*probs[0]),
        "homog.project (4 points)": lambda: homog.project(H, p4),
        "cv2.perspectiveTransform (4)": lambda: cv2.perspectiveTransform(p4.reshape(-1, 1, 2), H),
        "np.add (4×2)": lambda: np.add(p4, 1.0),
    }
    print("call                         alone µs   after the 4 peers µs")
    for name, f in trivial.items():
        alone, after = [], []
        for src, dst in probs[:20]:
            for _ in range(3):
                f()
                t0 = time.perf_counter_ns()
                f()
                alone.append(time.perf_counter_ns() - t0)
                all_peers(src, dst)
                t0 = time.perf_counter_ns()
                f()
                after.append(time.perf_counter_ns() - t0)
        print(f"{name:28s} {np.median(alone) / 1e3:8.2f}   {np.median(after) / 1e3:8.2f}")


if __name__ == "__main__":
    main()
