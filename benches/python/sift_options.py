#!/usr/bin/env python3
"""homog with given options on homogr_sift (ratio < 0.85, < 0.95) and homogr: one summary line per
set (median validation error, pairs within 5 px, median time and the ratio of that median to
cv2.USAC_MAGSAC's, timed in the same loop) and the per-pair errors with homog's iteration count — a quick way to try an
option or a build against the targets of real_data.py, which runs every peer.

Usage (repository root; a venv with homog, numpy, opencv-python-headless; data from ../shared/data):

    .venv-bench/bin/python benches/python/sift_options.py [KEY=VALUE ...] [sets=0.85,0.95,homogr] [reps=3]

KEY=VALUE are keywords of homog.estimate_homography (VALUE parsed as JSON, e.g. method='"magsac"'
max_sample_draws=2000); prosac=true passes quality = -ratio.
"""
import json
import os
import sys
import time

# real_data first: importing it makes numpy, BLAS and cv2 single-threaded
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import real_data as rd  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

import homog  # noqa: E402

load_homogr = rd.shared_loader("load_homogr")


def main():
    kw, sets, reps = {}, ["0.85", "0.95", "homogr"], 3
    for a in sys.argv[1:]:
        k, v = a.split("=", 1)
        if k == "sets":
            sets = v.split(",")
        elif k == "reps":
            reps = int(v)
        else:
            try:
                kw[k] = json.loads(v)
            except json.JSONDecodeError:
                kw[k] = v
    prosac = kw.pop("prosac", False)
    hg = load_homogr.load()
    for s in sets:
        pairs = hg if s == "homogr" else rd.homogr_sift_pairs(hg, float(s))
        es, th, tc, line = [], [], [], []
        for p in pairs:
            q = {"quality": -p["ratio"]} if prosac and "ratio" in p else {}
            a, b = [], []
            H, it = None, "-"
            for _ in range(reps):
                t0 = time.perf_counter()
                try:
                    r = homog.estimate_homography(p["x1"], p["x2"], **kw, **q)
                    H, it = np.asarray(r.H), r.iterations
                except homog.HomogError:
                    H = None
                a.append(time.perf_counter() - t0)
                if s != "homogr":
                    t0 = time.perf_counter()
                    cv2.findHomography(p["x1"], p["x2"], cv2.USAC_MAGSAC, 3.0)
                    b.append(time.perf_counter() - t0)
            e = rd.homogr_error(H, p)
            es.append(e)
            th.append(np.median(a))
            tc.append(np.median(b) if b else np.nan)
            line.append(f"{p['name'][:9]}:{e:.2f}/{it}")
        es = np.array(es)
        head = f"[{s}] median {np.median(es):.3f} within5 {np.sum(es < 5)}/{len(es)} time med {np.median(th) * 1e6:.0f}us"
        if s != "homogr":
            head += f" x{np.median(th) / np.median(tc):.3f} USAC"
        print(head)
        print("   " + " ".join(line))


if __name__ == "__main__":
    main()
