#!/usr/bin/env python3
"""Experiments on homogr_sift and homogr that need no change to homog: steps added after (or
measured beside) homog's default estimate, to learn whether they would be worth building.

Usage (repository root; a venv with homog, numpy, scipy, opencv-python-headless; data from
../shared/data):

    .venv-bench/bin/python benches/python/sift_posthoc.py retighten [T ...]
    .venv-bench/bin/python benches/python/sift_posthoc.py repolish max|fwd [ROUNDS]
    .venv-bench/bin/python benches/python/sift_posthoc.py bias [K] [Z]
    .venv-bench/bin/python benches/python/sift_posthoc.py locality [RATIO]
    .venv-bench/bin/python benches/python/sift_posthoc.py rank forward|symmetric|unscaled|backward

retighten  a second estimate on the default's inliers at the tighter thresholds T (default 2 1.5),
           the model kept being the one with the lowest MAGSAC++ cost (band 3 px) over all matches.
repolish   the default's model re-fitted by least squares (refine_homography) on its inliers under
           max(forward, backward) error < 3 px ('max') or forward error < 3 px ('fwd'), ROUNDS times.
bias       inliers whose K nearest neighbours' mean residual is Z·2 times its white-noise χ²₂
           expectation are dropped and the estimate is run again on the rest.
locality   how much likelier an all-inlier minimal sample is when its other three points are among
           the first one's K nearest neighbours (or within W positions of it in Morton order) in the
           source image, relative to a uniform sample; and how often such a sample, re-fitted on
           its 3 px inliers up to 8 times, grows into a model within 5 px of the truth.
rank       the default's results for seeds 0-5, the one kept being the lowest truncated cost (3 px)
           over all matches of: the forward error; the symmetric (‖e_f‖² + |det J|·‖e_b‖²)/2, the
           backward error brought to destination pixels by H's local area scale |det H|/w³; the
           unscaled (‖e_f‖² + ‖e_b‖²)/2; or the scaled backward error alone.
Each prints, per set, the default's median error and pairs within 5 px beside the variant's.
"""
import os
import sys

# real_data first: importing it makes numpy, BLAS and cv2 single-threaded
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import real_data as rd  # noqa: E402

import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402
from scipy.special import gamma, gammainc, gammaincc  # noqa: E402
from scipy.stats import chi2  # noqa: E402

import homog  # noqa: E402

load_homogr = rd.shared_loader("load_homogr")

THR = rd.THR                          # 3 px, as real_data.py
project = rd.project
K_SIGMA = float(np.sqrt(chi2.ppf(0.99, 4)))   # MAGSAC++'s k for ν = 4 (homog's SIGMA_QUANTILE)
KAPPA = K_SIGMA ** 2 / 2


def magsac_loss_unscaled(x):
    return gammainc(2.5, x) * gamma(2.5) + x * (gammaincc(1.5, x) - gammaincc(1.5, KAPPA)) * gamma(1.5)


def magsac_cost(H, x1, x2, t=THR):
    """Σ t²·loss(r²/t²), the MAGSAC++ quality homog's SigmaConsensusScorer uses (outlier = t²)."""
    s = np.minimum(((project(H, x1) - x2) ** 2).sum(1) / t / t, 1.0)
    return float((t * t * magsac_loss_unscaled(KAPPA * s) / magsac_loss_unscaled(KAPPA)).sum())


def sets():
    hg = load_homogr.load()
    return [("0.85", rd.homogr_sift_pairs(hg, 0.85)), ("0.95", rd.homogr_sift_pairs(hg, 0.95)),
            ("homogr", hg)]


def default(p):
    try:
        return homog.estimate_homography(p["x1"], p["x2"], threshold=THR)
    except homog.HomogError:
        return None


def report(name, e_def, e_var, notes):
    e_def, e_var = np.array(e_def), np.array(e_var)
    print(f"[{name}] default {np.median(e_def):.3f} px {np.sum(e_def < 5)}/{len(e_def)} | "
          f"variant {np.median(e_var):.3f} px {np.sum(e_var < 5)}/{len(e_var)}")
    print("   " + " ".join(notes))


def run_variant(variant):
    """variant(p, result) -> H or None; per set, the default's errors beside the variant's."""
    for name, pairs in sets():
        e_def, e_var, notes = [], [], []
        for p in pairs:
            r = default(p)
            if r is None:
                e_def.append(np.inf)
                e_var.append(np.inf)
                continue
            H = variant(p, r)
            a, b = rd.homogr_error(np.asarray(r.H), p), rd.homogr_error(H, p)
            e_def.append(a)
            e_var.append(b)
            notes.append(f"{p['name'][:9]}:{a:.2f}->{b:.2f}")
        report(name, e_def, e_var, notes)


def retighten(args):
    ts = [float(a) for a in args] or [2.0, 1.5]

    def variant(p, r):
        x1, x2 = p["x1"], p["x2"]
        cands = [np.asarray(r.H)]
        for t in ts:
            try:
                cands.append(np.asarray(homog.estimate_homography(x1[r.inliers], x2[r.inliers], threshold=t).H))
            except homog.HomogError:
                pass
        return cands[int(np.argmin([magsac_cost(H, x1, x2) for H in cands]))]
    run_variant(variant)


def repolish(args):
    mode = args[0] if args else "max"
    rounds = int(args[1]) if len(args) > 1 else 3

    def variant(p, r):
        x1, x2 = p["x1"], p["x2"]
        H = np.asarray(r.H)
        for _ in range(rounds):
            ef = np.linalg.norm(project(H, x1) - x2, axis=1)
            eb = np.linalg.norm(project(np.linalg.inv(H), x2) - x1, axis=1)
            inl = np.maximum(ef, eb) < THR if mode == "max" else ef < THR
            if inl.sum() < 8:
                break
            try:
                H = np.asarray(homog.refine_homography(x1[inl], x2[inl], H).H)
            except homog.HomogError:
                break
        return H
    run_variant(variant)


def bias(args):
    k = int(args[0]) if args else 10
    z_cut = 2.0 * (float(args[1]) if len(args) > 1 else 3.0)

    def variant(p, r):
        x1, x2 = p["x1"], p["x2"]
        H = np.asarray(r.H)
        res = project(H, x1) - x2
        inl = np.where((res ** 2).sum(1) < THR * THR)[0]
        if len(inl) < 2 * k:
            return H
        _, idx = cKDTree(x1[inl]).query(x1[inl], k=k)
        local = res[inl][idx].mean(1)
        var = (res[inl] ** 2).sum(1).mean() / 2
        z = (local ** 2).sum(1) / (var / k)            # ≈ χ²₂ for white residuals
        keep = np.ones(len(x1), bool)
        keep[inl[z > z_cut]] = False
        try:
            return np.asarray(homog.estimate_homography(x1[keep], x2[keep], threshold=THR).H)
        except homog.HomogError:
            return None
    run_variant(variant)


def locality(args):
    ratio = float(args[0]) if args else 0.95
    rng = np.random.default_rng(0)
    hg = load_homogr.load()

    def spread(v):
        v = v & 0xFFFF
        v = (v | (v << 8)) & 0x00FF00FF
        v = (v | (v << 4)) & 0x0F0F0F0F
        v = (v | (v << 2)) & 0x33333333
        return (v | (v << 1)) & 0x55555555

    print(f"ratio < {ratio}: P(all-inlier local sample) / P(all-inlier uniform sample); grown = local "
          "all-inlier samples (k = 100) that 8 DLT rounds at 3 px take within 5 px")
    for p in rd.homogr_sift_pairs(hg, ratio):
        x1, x2, inl = p["x1"], p["x2"], p["inliers"]
        n, pu = len(x1), inl.mean() ** 4
        tree = cKDTree(x1)
        q = ((x1 - x1.min(0)) / np.ptp(x1, 0) * 65535).astype(np.int64)
        order = np.argsort(spread(q[:, 0]) | (spread(q[:, 1]) << 1), kind="stable")
        pos = np.empty(n, int)
        pos[order] = np.arange(n)
        out, trials, neighbours = [], 20000, {}
        for k in (10, 100):
            kk = min(k, n - 1)
            _, idx = neighbours[k] = tree.query(x1, k=kk + 1)
            first = rng.integers(0, n, trials)
            hits = sum(inl[f] and inl[idx[f, 1:][rng.choice(kk, 3, replace=False)]].all() for f in first)
            out.append(f"kNN{k} {hits / trials / pu:6.1f}x")
        for w in (100, 300):
            if n <= w + 1:
                out.append(f"Z{w}      -")
                continue
            hits = 0
            for f in rng.integers(0, n, trials):
                lo = min(max(pos[f] - w // 2, 0), n - w - 1)
                c = order[lo + rng.choice(w + 1, 3, replace=False)]
                hits += bool(f not in c and inl[f] and inl[c].all())
            out.append(f"Z{w} {hits / trials / pu:6.1f}x")
        grown = tries = 0
        idx = neighbours[100][1]
        ii = np.where(inl)[0]
        for _ in range(400):
            if tries == 40 or len(ii) < 8:
                break
            f = rng.choice(ii)
            nb = idx[f, 1:][inl[idx[f, 1:]]]
            if len(nb) < 3:
                continue
            s = np.r_[f, rng.choice(nb, 3, replace=False)]
            try:
                H = np.asarray(homog.homography_4pt(x1[s], x2[s]))
            except homog.HomogError:
                continue
            tries += 1
            m = np.linalg.norm(project(H, x1) - x2, axis=1) < THR
            for _ in range(8):
                if m.sum() < 8:
                    break
                try:
                    H = np.asarray(homog.homography_dlt(x1[m], x2[m]))
                except homog.HomogError:
                    break
                m2 = np.linalg.norm(project(H, x1) - x2, axis=1) < THR
                if (m2 == m).all():
                    break
                m = m2
            grown += rd.homogr_error(H, p) < 5
        print(f"{p['name'][:12]:12} n={n:5d} eps={inl.mean():.3f} " + " ".join(out)
              + f"  grown {grown}/{tries}")


def truncated_cost(H, x1, x2, kind):
    q = np.c_[x1, np.ones(len(x1))] @ H.T
    ef2 = ((q[:, :2] / q[:, 2:] - x2) ** 2).sum(1)
    eb2 = ((project(np.linalg.inv(H), x2) - x1) ** 2).sum(1)
    area = np.abs(np.linalg.det(H) / q[:, 2] ** 3)
    r2 = {"forward": ef2, "symmetric": 0.5 * (ef2 + area * eb2), "unscaled": 0.5 * (ef2 + eb2),
          "backward": area * eb2}[kind]
    return float(np.minimum(r2, THR * THR).sum())


def rank(args):
    kind = args[0] if args else "symmetric"

    def variant(p, r):
        cands = [np.asarray(r.H)]
        for seed in range(1, 6):
            try:
                cands.append(np.asarray(homog.estimate_homography(p["x1"], p["x2"], threshold=THR, seed=seed).H))
            except homog.HomogError:
                pass
        return cands[int(np.argmin([truncated_cost(H, p["x1"], p["x2"], kind) for H in cands]))]
    run_variant(variant)


def main():
    commands = {"retighten": retighten, "repolish": repolish, "bias": bias, "locality": locality,
                "rank": rank}
    if len(sys.argv) < 2 or sys.argv[1] not in commands:
        sys.exit(__doc__)
    commands[sys.argv[1]](sys.argv[2:])


if __name__ == "__main__":
    main()
