#!/usr/bin/env python3
"""homog vs OpenCV and PoseLib on real correspondences with ground truth (homogr, HPatches v_dogman).

How to run (from the repository root; the data live in ../shared/data relative to it):

    python3 -m venv .venv-bench && .venv-bench/bin/pip install . numpy scipy opencv-python-headless poselib \
        && .venv-bench/bin/python benches/python/real_data.py

Options: ``--reps R`` (timed calls per method and pair, default 10), ``--data DIR`` (default ../shared/data),
``--only-sift`` (only the homogr_sift sections).

homogr_sift (tests/data/homogr_sift: the homogr pairs matched with OpenCV SIFT and a ratio test), at ratio < 0.85
and < 0.95: homog (defaults), homog+prosac (quality = -ratio) and homog magsac against the peers, scored like
homogr; targets: homog as many pairs within 5 px as USAC_MAGSAC, a median no higher, and a median time
<= 0.2x USAC_MAGSAC's at < 0.85 and <= 0.5x at < 0.95 (the PROSAC and magsac rows are printed as info).

Set HOMOG_BENCH_BUILD (free text, e.g. the commit the wheel was built from) to have it printed in the header.
Each section also prints how many CPUs OTHER processes kept busy meanwhile (from /proc/stat), to judge noise.

Data (loaders of the shared folder, imported by adding it to sys.path):
- homogr (16 pairs, Lebeda–Matas–Chum 2012): error = mean over the 8 hand-annotated validation points of
  ‖π(Ĥ v1) − v2‖ (px in image B).
- HPatches v_dogman (5 pairs 1→k, SIFT ratio-test matches sorted by ratio): error = mean over a 20×20 grid spanning
  image 1 of ‖π(Ĥ g) − π(H_gt g)‖. A second homog row, "homog+prosac", passes quality = −ratio.

Methods, threshold 3 px for everyone: homog.estimate_homography (defaults), cv2.findHomography RANSAC and
USAC_MAGSAC, poselib.estimate_homography({'max_reproj_error': 3}), and the oracle = least-squares
cv2.findHomography(x1[in], x2[in], 0) on the loader's inliers (symmetric transfer error under the ground truth
< 3 px; where that leaves < 4 matches the oracle uses the forward-error inliers instead, marked '*').
Single thread (cv2.setNumThreads(1), OMP/OPENBLAS = 1). Calls are interleaved round-robin per call with a rotating
order; time = median of the calls (µs). A method that returns no H or raises gets error = inf.

Targets (printed PASS/MISS, never a non-zero exit): every pair within 5 px (homog); homog's median error ≤
USAC_MAGSAC's median in the same run (each dataset); homogr median error ≤ 1.2 px.
"""

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS",
           "VECLIB_MAXIMUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import importlib  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import cv2  # noqa: E402
import poselib  # noqa: E402
import homog  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_peers as cp  # noqa: E402  (the shared provenance header)

cv2.setNumThreads(1)

def cpu_snapshot():
    """(busy CPU-seconds of the whole machine, CPU-seconds of this process) — to measure others' load."""
    try:
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:]]
        busy = (v[0] + v[1] + v[2] + v[5] + v[6] + (v[7] if len(v) > 7 else 0)) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        busy = float("nan")
    t = os.times()
    return busy, t.user + t.system


def others_load(a, b, wall_s):
    """Average number of CPUs that OTHER processes kept busy between two snapshots."""
    return ((b[0] - a[0]) - (b[1] - a[1])) / wall_s if wall_s > 0 else float("nan")


REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(REPO, "..", "shared", "data")
THR = 3.0
OK_PX = 5.0
HOMOGR_MEDIAN_TARGET = 1.2


def shared_loader(name, data=DATA):
    """The loader module `name` (load_homogr, ...) of the shared data folder `data`."""
    if data not in sys.path:
        sys.path.insert(0, data)
    return importlib.import_module(name)


def project(H, p):
    q = np.c_[p, np.ones(len(p))] @ np.asarray(H, float).T
    return q[:, :2] / q[:, 2:3]


def homogr_error(H, p):
    """The homogr validation error of H on pair p: the mean over its validation points of
    ‖π(H v1) − v2‖ (px in image B); inf when there is no H."""
    if H is None:
        return np.inf
    return float(np.linalg.norm(project(H, p["v1"]) - p["v2"], axis=1).mean())


def norm_h(H):
    if H is None:
        return None
    H = np.asarray(H, float)
    if H.shape != (3, 3) or not np.all(np.isfinite(H)) or H[2, 2] == 0:
        return None
    return H / H[2, 2]


def methods(with_prosac, with_magsac=False):
    m = [
        ("homog", lambda p: homog.estimate_homography(p["x1"], p["x2"], threshold=THR),
         lambda out: (out.H, f"{out.num_inliers} inl, {out.iterations} it, {out.stop_reason}")),
    ]
    if with_prosac:
        m.append(("homog+prosac",
                  lambda p: homog.estimate_homography(p["x1"], p["x2"], threshold=THR, quality=-p["ratio"]),
                  lambda out: (out.H, f"{out.num_inliers} inl, {out.iterations} it, {out.stop_reason}")))
    if with_magsac:
        m.append(("homog magsac",
                  lambda p: homog.estimate_homography(p["x1"], p["x2"], threshold=THR, method="magsac"),
                  lambda out: (out.H, f"{out.num_inliers} inl, {out.iterations} it, {out.stop_reason}")))
    m += [
        ("cv2 RANSAC", lambda p: cv2.findHomography(p["x1"], p["x2"], cv2.RANSAC, THR),
         lambda out: (out[0], None if out[1] is None else f"{int(out[1].sum())} inl")),
        ("cv2 USAC_MAGSAC", lambda p: cv2.findHomography(p["x1"], p["x2"], cv2.USAC_MAGSAC, THR),
         lambda out: (out[0], None if out[1] is None else f"{int(out[1].sum())} inl")),
        ("PoseLib", lambda p: poselib.estimate_homography(p["x1"], p["x2"], {"max_reproj_error": THR}, {}),
         lambda out: (out[0], f"{out[1]['num_inliers']} inl, {out[1]['iterations']} it")),
    ]
    return m


def oracle(p):
    inl = p["inliers"]
    mark = ""
    if inl.sum() < 4:
        inl = p["err_fwd_inl"]
        mark = "*"
    if inl.sum() < 4:
        return None, "n/a"
    H, _ = cv2.findHomography(p["x1"][inl], p["x2"][inl], 0)
    return norm_h(H), f"{int(inl.sum())}{mark}"


def run_pair(p, meths, reps, err_fn):
    k = len(meths)
    times = {nm: [] for nm, _, _ in meths}
    errs, notes = {}, {}
    for nm, call, post in meths:          # warm-up call, also the one whose result is scored
        try:
            H, note = post(call(p))
            H = norm_h(H)
        except Exception as e:  # noqa: BLE001
            H, note = None, f"{type(e).__name__}: {str(e)[:60]}"
        errs[nm] = err_fn(H) if H is not None else np.inf
        notes[nm] = note if H is not None or note else "no H"
    for r in range(reps):
        for i in range(k):
            nm, call, _ = meths[(i + r) % k]
            t0 = time.perf_counter_ns()
            try:
                call(p)
            except Exception:  # noqa: BLE001
                pass
            times[nm].append(time.perf_counter_ns() - t0)
    H_or, n_or = oracle(p)
    errs["oracle (LSQ)"] = err_fn(H_or) if H_or is not None else np.inf
    notes["oracle (LSQ)"] = f"{n_or} inl"
    return errs, {nm: float(np.median(t)) for nm, t in times.items()}, notes


def fmt_e(e):
    return f"{e:8.3f}" if np.isfinite(e) else "     inf"


def dataset(title, pairs, meths, err_fn_of, reps, targets, is_homogr, short=None, time_target=None):
    names = [m[0] for m in meths] + ["oracle (LSQ)"]
    print(f"## {title}: {len(pairs)} pairs; error in px, then time in µs (median of {reps} calls); "
          f"'inl' = inlier count the method returned")
    w = 17
    print(f"{'error px':<14} {'N':>4} {'gt_in':>5} " + "".join(f"{nm:>{w}}" for nm in names))
    E = {nm: [] for nm in names}
    T = {nm: [] for nm in names[:-1]}
    detail = []
    for p in pairs:
        errs, times, notes = run_pair(p, meths, reps, err_fn_of(p))
        for nm in names:
            E[nm].append(errs[nm])
        for nm in T:
            T[nm].append(times[nm])
        print(f"{p['name']:<14} {len(p['x1']):>4} {int(p['inliers'].sum()):>5}  "
              + "".join(f"{fmt_e(errs[nm]):>{w}}" for nm in names))
        detail.append((p["name"], notes))
    print(f"{'median':<26}" + "".join(f"{fmt_e(np.median(E[nm])):>{w}}" for nm in names))
    print(f"{'mean':<26}" + "".join(f"{fmt_e(np.mean(E[nm])):>{w}}" for nm in names))
    print(f"{'within 5 px':<26}" + "".join(
        f"{str(int(np.sum(np.array(E[nm]) <= OK_PX))) + '/' + str(len(pairs)):>{w}}" for nm in names))
    print()
    tn = names[:-1]
    print(f"{'time µs':<26}" + "".join(f"{nm:>{w}}" for nm in tn))
    for i, p in enumerate(pairs):
        print(f"{p['name']:<26}" + "".join(f"{T[nm][i] / 1e3:>{w}.1f}" for nm in tn))
    print(f"{'median':<26}" + "".join(f"{np.median(T[nm]) / 1e3:>{w}.1f}" for nm in tn))
    ref = np.array(T["cv2 USAC_MAGSAC"])
    print(f"{'median of × USAC_MAGSAC':<26}" + "".join(f"{np.median(np.array(T[nm]) / ref):>{w}.3f}" for nm in tn))
    print()
    print("per-pair details (what each method returned):")
    for name, notes in detail:
        print(f"  {name:<14} " + "; ".join(f"{nm}: {notes[nm]}" for nm in names if notes.get(nm)))
    print()
    hom = np.array(E["homog"])
    bad = [p["name"] for p, e in zip(pairs, hom) if not e <= OK_PX]
    orc_bad = [p["name"] for p, e in zip(pairs, E["oracle (LSQ)"]) if not e <= OK_PX]
    if time_target is not None:
        # homogr_sift: as many pairs within 5 px as USAC_MAGSAC, median no higher, time ≤ target ×
        mm = np.median(E["cv2 USAC_MAGSAC"])
        km = int(np.sum(np.array(E["cv2 USAC_MAGSAC"]) <= OK_PX))
        for nm in [nm for nm in ("homog", "homog+prosac", "homog magsac") if nm in E]:
            e = np.array(E[nm])
            k = int(np.sum(e <= OK_PX))
            info = "" if nm == "homog" else "(info) "
            targets.append((f"{short}: {info}{nm} pairs within {OK_PX:g} px ≥ USAC_MAGSAC's", k >= km,
                            f"{k} vs {km} of {len(pairs)}"))
            targets.append((f"{short}: {info}{nm} median error ≤ USAC_MAGSAC's", np.median(e) <= mm,
                            f"{np.median(e):.3f} vs {mm:.3f} px"))
            tr = float(np.median(np.array(T[nm]) / ref))
            targets.append((f"{short}: {info}{nm} median time ≤ {time_target:g}× USAC_MAGSAC's", tr <= time_target,
                            f"{tr:.3f}×"))
        return
    short = "homogr" if is_homogr else "hpatches v_dogman"
    targets.append((f"{short}: homog every pair within {OK_PX:g} px", not bad,
                    f"{len(pairs) - len(bad)}/{len(pairs)}" + (f" (over: {', '.join(bad)})" if bad else "")
                    + (f"; the oracle itself is over {OK_PX:g} px on {', '.join(orc_bad)}" if orc_bad else "")))
    mh, mm = np.median(hom), np.median(E["cv2 USAC_MAGSAC"])
    targets.append((f"{short}: homog median error ≤ USAC_MAGSAC's", mh <= mm, f"{mh:.3f} vs {mm:.3f} px"))
    if "homog+prosac" in E:
        hp = np.array(E["homog+prosac"])
        targets.append((f"{short}: (info) homog+prosac every pair within {OK_PX:g} px, median ≤ USAC_MAGSAC's",
                        bool(np.all(hp <= OK_PX) and np.median(hp) <= mm),
                        f"{int(np.sum(hp <= OK_PX))}/{len(pairs)}, median {np.median(hp):.3f} px"))
    if is_homogr:
        targets.append((f"homogr: homog median error ≤ {HOMOGR_MEDIAN_TARGET} px", mh <= HOMOGR_MEDIAN_TARGET,
                        f"{mh:.3f} px (oracle {np.median(E['oracle (LSQ)']):.3f})"))


def header(argv, data):
    cp.provenance(argv)
    print(f"# cv2 threads {cv2.getNumThreads()}; data: {data}")
    print(f"# threshold {THR:g} px for every method; load average at start: "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=10)
    ap.add_argument("--data", default=DATA)
    ap.add_argument("--only-sift", action="store_true", help="only the homogr_sift section")
    a = ap.parse_args()
    data = os.path.normpath(a.data)
    if not os.path.isdir(data):
        print(f"data folder {data} not found; nothing to do")
        return 0
    load_homogr = shared_loader("load_homogr", data)
    load_hpatches_v_dogman = shared_loader("load_hpatches_v_dogman", data)

    header([os.path.relpath(sys.executable)] + sys.argv, data)
    targets = []
    t_all, c_all = time.perf_counter(), cpu_snapshot()

    hg = load_homogr.load()
    for p in hg:
        p["err_fwd_inl"] = p["err_fwd"] < load_homogr.INLIER_PX

    def err_homogr(p):
        return lambda H: homogr_error(H, p)

    for ratio, tt in SIFT_TIME_TARGET.items():
        sift = homogr_sift_pairs(hg, ratio)
        dataset(f"homogr_sift, ratio < {ratio} (tests/data/homogr_sift; error as for homogr)", sift,
                methods(True, True), err_homogr, a.reps, targets, True, short=f"homogr_sift < {ratio}",
                time_target=tt)
    if a.only_sift:
        report(targets, t_all, c_all)
        return 0

    dataset("homogr (error = mean over the 8 validation points of |H v1 - v2|)", hg, methods(False),
            err_homogr, a.reps, targets, True)

    hp = load_hpatches_v_dogman.load()
    for p in hp:
        p["err_fwd_inl"] = np.linalg.norm(project(p["H"], p["x1"]) - p["x2"], axis=1) < THR

    def err_hpatches(p):
        w, h = p["size1"]
        gx, gy = np.meshgrid(np.linspace(0, w - 1, 20), np.linspace(0, h - 1, 20))
        g = np.c_[gx.ravel(), gy.ravel()]
        ref = project(p["H"], g)
        return lambda H: float(np.linalg.norm(project(H, g) - ref, axis=1).mean())

    dataset("HPatches v_dogman (error = mean over a 20x20 grid on image 1 of |H g - H_gt g|)", hp,
            methods(True), err_hpatches, a.reps, targets, False)

    report(targets, t_all, c_all)
    return 0


def report(targets, t_all, c_all):
    print("## Targets")
    for what, ok, val in targets:
        print(f"{'PASS' if ok else 'MISS'}  {what}: {val}")
    dt = time.perf_counter() - t_all
    print(f"\n# total {dt:.0f} s; other processes kept {others_load(c_all, cpu_snapshot(), dt):.2f} CPUs busy "
          f"on average; load average at end: "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")


SIFT_TIME_TARGET = {0.85: 0.2, 0.95: 0.5}


def homogr_sift_pairs(homogr_pairs, max_ratio):
    """The homogr_sift matches of tests/data/homogr_sift below `max_ratio`, with the homogr pair's
    validation points; 'inliers' = forward error under the ground truth < 3 px (the oracle's set)."""
    out = []
    for hp in homogr_pairs:
        m = np.loadtxt(os.path.join(REPO, "tests", "data", "homogr_sift", f"{hp['name']}_matches.csv"),
                       delimiter=",", skiprows=1, ndmin=2)
        m = m[m[:, 4] < max_ratio]
        x1, x2 = np.ascontiguousarray(m[:, 0:2]), np.ascontiguousarray(m[:, 2:4])
        gt = np.asarray(hp["H"], float)
        fwd = np.linalg.norm(project(gt, x1) - x2, axis=1)
        inl = fwd < THR
        out.append({"name": hp["name"], "x1": x1, "x2": x2, "ratio": m[:, 4], "inliers": inl,
                    "err_fwd_inl": inl, "v1": hp["v1"], "v2": hp["v2"]})
    return out


if __name__ == "__main__":
    sys.exit(main())
