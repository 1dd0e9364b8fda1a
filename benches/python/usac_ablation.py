#!/usr/bin/env python3
"""Which part of OpenCV's USAC_MAGSAC makes its 2000 samples enough on homogr_sift: its MAGSAC
score (a 7.5 px band for homographies) or its σ-LO? findHomography with cv2.UsacParams variants
(score × local optimisation; threshold 3 px, confidence 0.995, 2000 iterations, uniform sampler),
random states 0-4: pairs within 5 px and the median validation error per state, median time.

Usage (repository root; the bench venv of compare_peers.py; data from ../shared/data):

    .venv-bench/bin/python benches/python/usac_ablation.py [max_ratio]    # default 0.95
"""
import os
import sys
import time

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "shared", "data"))
import load_homogr  # noqa: E402
import real_data as rd  # noqa: E402

ratio = float(sys.argv[1]) if len(sys.argv) > 1 else 0.95
pairs = rd.homogr_sift_pairs(load_homogr.load(), ratio)
def params(score, lo, state, iters=2000):
    p = cv2.UsacParams()
    p.threshold = 3.0; p.confidence = 0.995; p.maxIterations = iters
    p.score = score; p.loMethod = lo; p.randomGeneratorState = state
    p.sampler = cv2.SAMPLING_UNIFORM
    if lo == cv2.LOCAL_OPTIM_SIGMA:
        p.loSampleSize = 75; p.loIterations = 15
    else:
        p.loSampleSize = 14; p.loIterations = 5
    p.final_polisher = cv2.MAGSAC if score == cv2.SCORE_METHOD_MAGSAC else cv2.COV_POLISHER
    p.final_polisher_iterations = 3
    return p
variants = {
    "MAGSAC score + sigma LO": (cv2.SCORE_METHOD_MAGSAC, cv2.LOCAL_OPTIM_SIGMA),
    "MAGSAC score + inner LO": (cv2.SCORE_METHOD_MAGSAC, cv2.LOCAL_OPTIM_INNER_LO),
    "MAGSAC score, no LO": (cv2.SCORE_METHOD_MAGSAC, cv2.LOCAL_OPTIM_NULL),
    "MSAC score + sigma LO": (cv2.SCORE_METHOD_MSAC, cv2.LOCAL_OPTIM_SIGMA),
    "MSAC score + inner LO": (cv2.SCORE_METHOD_MSAC, cv2.LOCAL_OPTIM_INNER_LO),
}
for name, (score, lo) in variants.items():
    res = []
    for state in range(5):
        errs, ts = [], []
        for p in pairs:
            t0 = time.perf_counter()
            try:
                H, _ = cv2.findHomography(p["x1"], p["x2"], params(score, lo, state))
            except cv2.error:
                H = None
            ts.append(time.perf_counter() - t0)
            errs.append(rd.homogr_error(H, p))
        errs = np.array(errs)
        res.append(((errs < 5).sum(), np.median(errs), np.median(ts) * 1e6, [p["name"] for p, e in zip(pairs, errs) if e < 5]))
    ok = [int(r[0]) for r in res]
    med = [round(float(r[1]), 2) for r in res]
    print(f"{name:26s} within 5 px {ok}  median px {med}  median µs {round(np.median([r[2] for r in res]))}")
    print("   solved (state 0):", " ".join(res[0][3]))
