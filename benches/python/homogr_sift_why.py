#!/usr/bin/env python3
"""Why does MAGSAC++ land closer? Per homogr_sift pair: the validation error of homog (default
options), of cv2.USAC_MAGSAC, and of homog's own inlier set refitted three ways — plain least
squares (cv2.findHomography(..., 0)), σ-consensus++-weighted least squares (the MAGSAC++ weights,
a few IRLS rounds from homog's model, computed here in numpy independently of the Rust code), and
least squares on the TRUE inliers (the oracle) — plus the same for homog with 10× the iterations.

If the refits of homog's inlier set land where MAGSAC++ does, the difference is the polish; if
they do not, it is the inlier set (the model the loop found), and more iterations tell whether
the loop stopped too early.

Usage (repository root, a venv with homog, numpy, scipy and opencv-python-headless):

    .venv/bin/python benches/python/homogr_sift_why.py [--ratio 0.95] [--prosac] [--method M]
"""

import argparse
import os

import cv2
import numpy as np
from scipy.special import gammaincc, gamma

import homog

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(REPO, "tests", "data")
THR = 3.0
NU = 4.0  # degrees of freedom of MAGSAC++ for homographies
K = np.sqrt(13.276704135987622)  # √(χ²₄ quantile at 0.99)


def load_homogr(name):
    pts = np.loadtxt(os.path.join(DATA, "homogr", f"{name}_pts.txt"))
    a = pts[:, 0:2] / pts[:, 2:3]
    b = pts[:, 3:5] / pts[:, 5:6]
    val = pts[:, 6] != 0
    model = np.loadtxt(os.path.join(DATA, "homogr", f"{name}_model.txt")).reshape(3, 3)
    return a[val], b[val], np.linalg.inv(model)


def project(H, p):
    q = np.c_[p, np.ones(len(p))] @ np.asarray(H, float).T
    return q[:, :2] / q[:, 2:3]


def val_err(H, v1, v2):
    if H is None or not np.all(np.isfinite(H)):
        return np.inf
    return float(np.mean(np.linalg.norm(project(H, v1) - v2, axis=1)))


def sigma_weights(r, t):
    """σ-consensus++ weights of residuals r (threshold t = k·σ_max), by scipy's gamma functions."""
    smax = t / K
    a = (NU - 1) / 2
    x = r**2 / (2 * smax**2)
    up = lambda z: gammaincc(a, z) * gamma(a)  # noqa: E731  upper incomplete Γ
    w = np.where(r < t, up(x) - up(K**2 / 2), 0.0)
    return w / (up(0.0) - up(K**2 / 2))


def weighted_dlt(x1, x2, w):
    """Hartley-normalised weighted DLT (numpy SVD)."""
    def norm(p):
        c = p.mean(0)
        s = np.sqrt(2) / max(np.mean(np.linalg.norm(p - c, axis=1)), 1e-12)
        return np.array([[s, 0, -s * c[0]], [0, s, -s * c[1]], [0, 0, 1]])
    T1, T2 = norm(x1), norm(x2)
    p = (np.c_[x1, np.ones(len(x1))] @ T1.T)
    q = (np.c_[x2, np.ones(len(x2))] @ T2.T)
    z = np.zeros((len(p), 3))
    A1 = np.c_[z, -p, q[:, 1:2] * p]
    A2 = np.c_[p, z, -q[:, 0:1] * p]
    sw = np.sqrt(w)[:, None]
    A = np.r_[A1 * sw, A2 * sw]
    H = np.linalg.svd(A)[2][-1].reshape(3, 3)
    H = np.linalg.inv(T2) @ H @ T1
    return H / H[2, 2]


def sigma_irls(x1, x2, H, rounds=5):
    for _ in range(rounds):
        r = np.linalg.norm(project(H, x1) - x2, axis=1)
        w = sigma_weights(r, THR)
        if (w > 0).sum() < 4:
            break
        H = weighted_dlt(x1[w > 0], x2[w > 0], w[w > 0])
    return H


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ratio", type=float, default=0.95)
    ap.add_argument("--prosac", action="store_true")
    ap.add_argument("--method", default="lo-ransac")
    args = ap.parse_args()
    names = sorted(f[:-len("_pts.txt")] for f in os.listdir(os.path.join(DATA, "homogr"))
                   if f.endswith("_pts.txt"))
    cols = ["homog", "MAGSAC++", "LS(homog inl)", "σ-IRLS(homog)", "homog×10 it", "oracle"]
    print(f"ratio < {args.ratio}, {'PROSAC' if args.prosac else 'uniform'}, method {args.method}")
    print(f"{'pair':>14} {'N':>5} {'true':>5} {'h-inl':>5} {'m-inl':>5} {'both':>5} " +
          " ".join(f"{c:>13}" for c in cols))
    table = {c: [] for c in cols}
    for name in names:
        v1, v2, Hgt = load_homogr(name)
        m = np.loadtxt(os.path.join(DATA, "homogr_sift", f"{name}_matches.csv"), delimiter=",",
                       skiprows=1)
        m = m[m[:, 4] < args.ratio]
        x1, x2, q = m[:, 0:2].copy(), m[:, 2:4].copy(), 1 - m[:, 4]
        true_in = np.linalg.norm(project(Hgt, x1) - x2, axis=1) < THR
        kw = dict(method=args.method, quality=q if args.prosac else None)
        row = {}
        try:
            r = homog.estimate_homography(x1, x2, **kw)
            H, inl = np.asarray(r.H), np.asarray(r.inliers, bool)
        except homog.HomogError:
            H, inl = None, np.zeros(len(x1), bool)
        row["homog"] = val_err(H, v1, v2)
        Hm, mm = cv2.findHomography(x1, x2, cv2.USAC_MAGSAC, THR)
        row["MAGSAC++"] = val_err(Hm, v1, v2)
        mm = np.zeros(len(x1), bool) if mm is None else mm.ravel().astype(bool)
        if inl.sum() >= 4:
            row["LS(homog inl)"] = val_err(cv2.findHomography(x1[inl], x2[inl], 0)[0], v1, v2)
            try:
                row["σ-IRLS(homog)"] = val_err(sigma_irls(x1, x2, H), v1, v2)
            except np.linalg.LinAlgError:  # a degenerate weighted set (LePoint2/3)
                row["σ-IRLS(homog)"] = np.inf
        else:
            row["LS(homog inl)"] = row["σ-IRLS(homog)"] = np.inf
        try:
            r10 = homog.estimate_homography(x1, x2, max_iterations=100000, min_iterations=10000, **kw)
            row["homog×10 it"] = val_err(r10.H, v1, v2)
        except homog.HomogError:
            row["homog×10 it"] = np.inf
        row["oracle"] = (val_err(cv2.findHomography(x1[true_in], x2[true_in], 0)[0], v1, v2)
                         if true_in.sum() >= 4 else np.inf)
        for c in cols:
            table[c].append(row[c])
        print(f"{name:>14} {len(x1):5d} {int(true_in.sum()):5d} {int(inl.sum()):5d} {int(mm.sum()):5d} "
              f"{int((inl & mm).sum()):5d} " + " ".join(f"{row[c]:13.3f}" for c in cols))
    print(f"{'within 5 px':>38} " + " ".join(f"{sum(e <= 5 for e in table[c]):>10}/16" for c in cols))
    print(f"{'median':>38} " + " ".join(f"{np.median(table[c]):13.3f}" for c in cols))


if __name__ == "__main__":
    main()
