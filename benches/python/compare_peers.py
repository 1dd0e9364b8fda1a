#!/usr/bin/env python3
"""homog vs OpenCV and PoseLib on synthetic data: speed, accuracy, failures, batch speed-up.

How to run (from the repository root; builds homog in release mode, takes several minutes):

    python3 -m venv .venv-bench && .venv-bench/bin/pip install . numpy scipy opencv-python-headless poselib \
        && .venv-bench/bin/python benches/python/compare_peers.py

Options: ``--quick`` (smoke run: 4 seeds, 1 call, 1000-problem batch; seconds, plus up to ~1 min waiting for a
quiet host), ``--seeds K`` (seeds per config, default 20), ``--seeds-hard K`` (seeds at 80 % outliers, default 40),
``--reps R`` (calls per problem, default 3), ``--batch-n K`` (problems in the batch section, default 10000),
``--batch-rounds Q`` / ``--batch-max-rounds M`` / ``--batch-budget S`` (batch section: stop after Q quiet
loop/batch pairs, default 5, or M pairs, default 25, or S seconds, default 240). A full run takes 1–5 min.

Set HOMOG_BENCH_BUILD (free text, e.g. the commit the wheel was built from) to have it printed in the header.
Each section also prints how many CPUs OTHER processes kept busy meanwhile (from /proc/stat), to judge noise.

Data: the generator of /work/shared/PEERS.md §3, reproduced exactly (``make(seed, n, outlier_ratio, sigma=1.0)``:
a perspective H over a 1280×720 image with corners displaced by ±150 px, σ = 1 px Gaussian noise on the inliers,
uniform outliers over the image plus a 100 px margin). Configs (N, outlier ratio): (200, 0.3), (1000, 0.5),
(1000, 0.8), (5000, 0.5); seeds 0..K-1.

Protocol: one process, single thread for every peer (cv2.setNumThreads(1); OMP/OPENBLAS/MKL threads = 1 set
below, before numpy is imported). Calls are interleaved per call: for every problem and every repetition all
peers are called once, in a random order (seeded by problem and repetition), so slow phases of the (shared, noisy)
host hit every peer alike and every peer follows every other about equally often. (A call runs slower right after
another library's call, which evicts its code and data from the caches and retrains the branch predictors: see
neighbour_effect.py. The order used to be a rotation of the fixed peer list, in which homog always followed
PoseLib — the costliest neighbour — and USAC_MAGSAC always followed cv2 RANSAC, from its own library.) For homog
the median time is also printed by the peer called just before it. Each call is timed alone with time.perf_counter_ns (argument conversion inside the peer
included; result post-processing and freeing excluded). Times are medians over all calls of a config; ratios are to
USAC_MAGSAC's median in the same config ("paired" = median over calls of the per-call ratio to the USAC_MAGSAC
call on the same problem and repetition, less sensitive to slow phases).

Accuracy: e_gt = mean over the TRUE inliers of ‖π(Ĥx) − π(H_gt x)‖ (distance to the noise-free truth), from the
first call of each problem (every peer here is deterministic; a result that changes between calls is reported).
Oracle = least-squares DLT + LM on the true inliers, cv2.findHomography(src[in], dst[in], 0). "fail" = no H
(None / exception / non-finite) or e_gt > 5 px; mean e_gt and e_gt/oracle are over the problems the peer did not
fail (the oracle averaged over the same problems).

Targets (printed PASS/MISS; a miss does not make the script fail): homog median time ≤ 0.1× USAC_MAGSAC's at
(200, 30 %), (1000, 50 %), (5000, 50 %) and ≤ 0.4× at (1000, 80 %); homog e_gt ≤ 1.05× oracle at every config;
0 homog failures at (1000, 80 %); estimate_homography_batch ≥ 1.8× faster than a Python loop of single calls
(10⁴ problems, N = 500, 30 % outliers) with identical results.
"""

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS",
           "VECLIB_MAXIMUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import datetime  # noqa: E402
import platform  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import cv2  # noqa: E402
import poselib  # noqa: E402
import homog  # noqa: E402

cv2.setNumThreads(1)

# --------------------------------------------------------------------------------------------
# Generator: /work/shared/PEERS.md §3, verbatim.
W, Hh = 1280.0, 720.0


def h_from_4(src, dst):                      # exact 4-point H (h33 = 1), float64
    A, b = [], []
    for (x, y), (u, v) in zip(src, dst):
        A.append([x, y, 1, 0, 0, 0, -u*x, -u*y]); b.append(u)  # noqa: E702
        A.append([0, 0, 0, x, y, 1, -v*x, -v*y]); b.append(v)  # noqa: E702
    return np.append(np.linalg.solve(np.array(A), np.array(b)), 1.0).reshape(3, 3)


def project(H, p):
    q = np.c_[p, np.ones(len(p))] @ H.T
    return q[:, :2] / q[:, 2:3]


def make(seed, n=1000, outlier_ratio=0.5, sigma=1.0, disp=150.0):
    rng = np.random.default_rng(seed)
    corners = np.array([[0, 0], [W, 0], [W, Hh], [0, Hh]], float)
    Hgt = h_from_4(corners, corners + rng.uniform(-disp, disp, (4, 2)))   # real perspective
    src = rng.uniform([0, 0], [W, Hh], (n, 2))
    dst = project(Hgt, src)
    is_in = np.ones(n, bool); is_in[rng.permutation(n)[:int(round(outlier_ratio*n))]] = False  # noqa: E702
    dst[is_in] += rng.normal(0, sigma, (is_in.sum(), 2))                  # 1 px Gaussian noise per coordinate
    dst[~is_in] = rng.uniform([-100, -100], [W+100, Hh+100], ((~is_in).sum(), 2))  # gross outliers
    return src, dst, Hgt, is_in

# --------------------------------------------------------------------------------------------
# Peers. Each returns (H normalised to h33 = 1 or None, info string or None). Only the call is timed.


THR = 3.0
CONFIGS = [(200, 0.3), (1000, 0.5), (1000, 0.8), (5000, 0.5)]
TIME_TARGET = {(200, 0.3): 0.1, (1000, 0.5): 0.1, (1000, 0.8): 0.4, (5000, 0.5): 0.1}
ACC_TARGET = 1.05
FAIL_PX = 5.0
BATCH_TARGET = 1.8
QUIET_CPU = 0.25          # batch section: a round is "quiet" if other processes used < this many CPUs


def call_homog(src, dst):
    return homog.estimate_homography(src, dst)


def call_cv(flag):
    def f(src, dst):
        return cv2.findHomography(src, dst, flag, THR)
    return f


def call_poselib(src, dst):
    return poselib.estimate_homography(src, dst, {"max_reproj_error": THR}, {})


def post_homog(out):
    return out.H, out


def post_cv(out):
    H = out[0]
    return H, None


def post_poselib(out):
    H, info = out
    return H / H[2, 2], info


PEERS = [
    ("homog", call_homog, post_homog),
    ("cv2 RANSAC", call_cv(cv2.RANSAC), post_cv),
    ("cv2 USAC_MAGSAC", call_cv(cv2.USAC_MAGSAC), post_cv),
    ("cv2 USAC_FAST", call_cv(cv2.USAC_FAST), post_cv),
    ("PoseLib", call_poselib, post_poselib),
]
REF = "cv2 USAC_MAGSAC"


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


def wait_for_quiet(max_s, window_s=0.5):
    """Sleep until a window of window_s in which other processes used < QUIET_CPU CPUs; return seconds waited."""
    t0 = time.perf_counter()
    while True:
        a = cpu_snapshot()
        time.sleep(window_s)
        if others_load(a, cpu_snapshot(), window_s) < QUIET_CPU or time.perf_counter() - t0 >= max_s:
            return time.perf_counter() - t0


def e_gt(H, Hgt, src, is_in):
    if H is None:
        return np.inf
    H = np.asarray(H, float)
    if H.shape != (3, 3) or not np.all(np.isfinite(H)):
        return np.inf
    with np.errstate(all="ignore"):
        d = np.linalg.norm(project(H, src[is_in]) - project(Hgt, src[is_in]), axis=1).mean()
    return float(d) if np.isfinite(d) else np.inf


def oracle(src, dst, is_in):
    H, _ = cv2.findHomography(src[is_in], dst[is_in], 0)
    return H


# --------------------------------------------------------------------------------------------


def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""


def provenance(argv):
    """The header lines every benchmark script prints: command, date, versions, which homog
    build ran, CPU."""
    cpu = sh("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2-").strip() or platform.processor()
    fam = sh("grep -m1 'cpu family' /proc/cpuinfo | cut -d: -f2-").strip()
    mod = sh("grep -m1 '^model\\s*:' /proc/cpuinfo | cut -d: -f2-").strip()
    avx2 = sh("grep -m1 -o avx2 /proc/cpuinfo")
    fma = sh("grep -m1 -o -w fma /proc/cpuinfo")
    print(f"# {' '.join(argv)}")
    print(f"# date: {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}")
    print(f"# versions: homog {homog.__version__} ({os.path.dirname(homog.__file__)}), cv2 {cv2.__version__}, "
          f"poselib {getattr(poselib, '__version__', '?')}, numpy {np.__version__}, "
          f"python {platform.python_version()}")
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    rev = sh(f"git -C '{repo}' rev-parse --short HEAD")
    dirty = sh(f"git -C '{repo}' status --porcelain -- crates python Cargo.toml Cargo.lock pyproject.toml | wc -l")
    so = os.path.join(os.path.dirname(homog.__file__), "_homog.abi3.so")
    built = (datetime.datetime.fromtimestamp(os.path.getmtime(so)).astimezone().isoformat(timespec="seconds")
             if os.path.exists(so) else "?")
    print(f"# homog extension installed {built}; repo now at HEAD {rev or '?'}"
          f"{f' with {dirty} uncommitted paths under crates/ python/' if dirty not in ('', '0') else ' (clean)'}")
    if os.environ.get("HOMOG_BENCH_BUILD"):
        print(f"# homog build (HOMOG_BENCH_BUILD): {os.environ['HOMOG_BENCH_BUILD']}")
    print(f"# cpu: {cpu} (family {fam}, model {mod}), {os.cpu_count()} logical CPUs; "
          f"avx2: {'yes' if avx2 == 'avx2' else 'NO'}; fma: {'yes' if fma == 'fma' else 'NO'}")


def header(argv):
    provenance(argv)
    print(f"# threads: cv2.getNumThreads()={cv2.getNumThreads()}, OMP/OPENBLAS/MKL=1; "
          f"load average at start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print()


def fmt_us(ns):
    return f"{ns / 1e3:9.1f}"


def run_config(n, ratio, seeds, reps):
    names = [p[0] for p in PEERS]
    times = {nm: [] for nm in names}            # all calls
    paired = {nm: [] for nm in names}           # per-call ratio to REF, same problem and rep
    err = {nm: [] for nm in names}              # per seed (first call)
    nondet = {nm: 0 for nm in names}
    excs = {nm: {} for nm in names}
    hinfo = {"iterations": [], "sample_draws": [], "lo_runs": [], "stop": {}, "num_inliers": []}
    pl_iters = []
    after = {}                                  # homog's call times by the peer called just before
    orc = []
    k = len(PEERS)
    for s in seeds:
        src, dst, Hgt, is_in = make(s, n, ratio, sigma=1.0)
        orc.append(e_gt(oracle(src, dst, is_in), Hgt, src, is_in))
        first = {}
        for r in range(reps):
            order = [PEERS[i] for i in np.random.default_rng([s, r]).permutation(k)]
            t_this = {}
            prev = "(none)"
            for nm, call, post in order:
                t0 = time.perf_counter_ns()
                try:
                    out = call(src, dst)
                    exc = None
                except Exception as e:  # noqa: BLE001  (homog.HomogError, cv2.error, ...)
                    out, exc = None, e
                t1 = time.perf_counter_ns()
                t_this[nm] = t1 - t0
                times[nm].append(t1 - t0)
                if nm == "homog":
                    after.setdefault(prev, []).append(t1 - t0)
                prev = nm
                if exc is not None:
                    H, info = None, None
                    if r == 0:
                        key = type(exc).__name__
                        excs[nm][key] = excs[nm].get(key, 0) + 1
                else:
                    H, info = post(out)
                if r == 0:
                    first[nm] = None if H is None else np.array(H, float)
                    err[nm].append(e_gt(H, Hgt, src, is_in))
                    if nm == "homog" and info is not None:
                        hinfo["iterations"].append(info.iterations)
                        hinfo["sample_draws"].append(info.sample_draws)
                        hinfo["lo_runs"].append(info.lo_runs)
                        hinfo["num_inliers"].append(info.num_inliers)
                        hinfo["stop"][info.stop_reason] = hinfo["stop"].get(info.stop_reason, 0) + 1
                    if nm == "PoseLib" and info is not None:
                        pl_iters.append(info["iterations"])
                else:
                    a, b = first[nm], (None if H is None else np.asarray(H, float))
                    if (a is None) != (b is None) or (a is not None and not np.array_equal(a, b)):
                        nondet[nm] += 1
                # Free this call's result here, outside every timed window: otherwise the next
                # peer's `out = call(...)` would free it (an OpenCV tuple and mask, a PoseLib
                # dict…) inside its own measurement.
                out = H = info = a = b = exc = None
            for nm in names:
                paired[nm].append(t_this[nm] / t_this[REF])
    return dict(times=times, paired=paired, err=err, orc=np.array(orc), nondet=nondet, excs=excs,
                hinfo=hinfo, pl_iters=pl_iters, after=after)


def summarize(n, ratio, res, nseeds, reps, targets):
    names = [p[0] for p in PEERS]
    ref_med = np.median(res["times"][REF])
    orc = res["orc"]
    print(f"## N = {n}, {int(round(ratio * 100))} % outliers — {nseeds} seeds × {reps} calls per peer; "
          f"oracle mean e_gt {orc.mean():.4f} px (median {np.median(orc):.4f})")
    print(f"{'peer':<16} {'median µs':>10} {'p90 µs':>9} {'× MAGSAC':>9} {'paired ×':>9} "
          f"{'mean e_gt':>10} {'med e_gt':>9} {'oracle':>8} {'e/oracle':>9} {'fails':>7}  notes")
    rows = {}
    for nm in names:
        t = np.array(res["times"][nm], float)
        med, p90 = np.median(t), np.percentile(t, 90)
        e = np.array(res["err"][nm])
        ok = np.isfinite(e) & (e <= FAIL_PX)
        fails = int((~ok).sum())
        if ok.any():
            me, mde, mo = e[ok].mean(), np.median(e[ok]), orc[ok].mean()
            rat = me / mo
        else:
            me = mde = mo = rat = np.nan
        notes = []
        if res["excs"][nm]:
            notes.append("exceptions: " + ", ".join(f"{k}×{v}" for k, v in res["excs"][nm].items()))
        if res["nondet"][nm]:
            notes.append(f"H changed between calls {res['nondet'][nm]}×")
        if nm == "homog" and res["hinfo"]["iterations"]:
            hi = res["hinfo"]
            notes.append(f"iters mean {np.mean(hi['iterations']):.0f}, draws {np.mean(hi['sample_draws']):.0f}, "
                         f"lo_runs {np.mean(hi['lo_runs']):.1f}, stop {hi['stop']}")
        if nm == "PoseLib" and res["pl_iters"]:
            notes.append(f"iters mean {np.mean(res['pl_iters']):.0f}")
        print(f"{nm:<16} {fmt_us(med):>10} {fmt_us(p90):>9} {med / ref_med:9.3f} "
              f"{np.median(res['paired'][nm]):9.3f} {me:10.4f} {mde:9.4f} {mo:8.4f} {rat:9.3f} "
              f"{fails:>3}/{len(e):<3}  {'; '.join(notes)}")
        rows[nm] = dict(med=med, ratio=med / ref_med, acc=rat, fails=fails)
    aft = res["after"]
    print("homog median µs by the peer called just before it (first = first of its round): " + ", ".join(
        f"{'first' if p == '(none)' else p} {np.median(aft[p]) / 1e3:.1f} ({len(aft[p])} calls)"
        for p in ["(none)"] + names if p in aft))
    h = rows["homog"]
    tt = TIME_TARGET[(n, ratio)]
    tag = f"(N={n}, {int(round(ratio * 100))}%)"
    targets.append((f"homog median time ≤ {tt}× USAC_MAGSAC {tag}", h["ratio"] <= tt,
                    f"{h['ratio']:.3f}× ({h['med'] / 1e3:.1f} vs {ref_med / 1e3:.1f} µs)"))
    targets.append((f"homog e_gt ≤ {ACC_TARGET}× oracle {tag}",
                    bool(np.isfinite(h["acc"]) and h["acc"] <= ACC_TARGET), f"{h['acc']:.3f}×"))
    if ratio == 0.8:
        targets.append((f"homog 0 failures {tag}", h["fails"] == 0, f"{h['fails']} failures"))
    print()


def batch_section(nprob, rounds, max_rounds, budget_s, targets):
    """Loop of single calls vs one batch call, in adjacent pairs (order alternating).

    Parallel speed-up needs the second CPU, which other users of this shared host often take. Before each pair
    the host is watched (up to 20 s) for a moment when other processes are idle, and every pair records how many CPUs OTHER processes kept busy during it; a pair is "quiet" when that stayed below
    QUIET_CPU for both halves. Pairs are run until `rounds` quiet pairs were seen, or `max_rounds` pairs, or
    `budget_s` seconds. The target is judged on the quiet pairs (on all pairs, flagged, if < 3 were quiet).
    """
    n, ratio = 500, 0.3
    print(f"## estimate_homography_batch: {nprob} problems, N = {n}, {int(ratio * 100)} % outliers "
          f"(seeds 100000…), {os.cpu_count()} logical CPUs; adjacent loop/batch pairs until {rounds} quiet pairs "
          f"(other processes < {QUIET_CPU} CPU) or {max_rounds} pairs or {budget_s:.0f} s")
    t0 = time.perf_counter()
    probs = [make(100000 + i, n, ratio)[:2] for i in range(nprob)]
    print(f"(data generated in {time.perf_counter() - t0:.1f} s)")
    # warm up the thread pool and caches
    homog.estimate_homography_batch(probs[:64])
    for s, d in probs[:64]:
        homog.estimate_homography(s, d)

    def timed(fn):
        c0 = cpu_snapshot()
        t0 = time.perf_counter_ns()
        out = fn()
        dt = time.perf_counter_ns() - t0
        c1 = cpu_snapshot()
        return out, dt, others_load(c0, c1, dt / 1e9), (c1[1] - c0[1]) / (dt / 1e9)

    pairs = []                      # (t_loop, t_batch, others_loop, others_batch, cpu_loop, cpu_batch)
    loop_res = batch_res = None
    t_start = time.perf_counter()
    waited = []
    while len(pairs) < max_rounds and time.perf_counter() - t_start < budget_s:
        waited.append(wait_for_quiet(min(20.0, max(0.0, budget_s - (time.perf_counter() - t_start)))))
        rec = {}
        for which in (("loop", "batch") if len(pairs) % 2 == 0 else ("batch", "loop")):
            if which == "loop":
                out, *rec["loop"] = timed(lambda: [homog.estimate_homography(s, d) for s, d in probs])
                loop_res = loop_res or out
            else:
                out, *rec["batch"] = timed(lambda: homog.estimate_homography_batch(probs))
                batch_res = batch_res or out
        (tl, ol, cl), (tb, ob, cb) = rec["loop"], rec["batch"]
        pairs.append((tl, tb, ol, ob, cl, cb))
        if sum(1 for p in pairs if max(p[2], p[3]) < QUIET_CPU) >= rounds:
            break
    same_h = all(np.array_equal(a.H, b.H) for a, b in zip(loop_res, batch_res))
    same_mask = all(np.array_equal(a.inliers, b.inliers) for a, b in zip(loop_res, batch_res))
    same_obj = all(a == b for a, b in zip(loop_res, batch_res))
    same = same_h and same_mask and same_obj and len(loop_res) == len(batch_res)
    print(f"(before each pair the host was watched for a 0.5 s window with other processes < {QUIET_CPU} CPU, up to "
          f"20 s; waited {sum(waited):.0f} s in all, {sum(1 for w in waited if w >= 20.0)} pairs ran without a quiet window)")
    print(f"{'pair':>4} {'loop ms':>9} {'batch ms':>9} {'loop/batch':>10} {'others(loop)':>13} {'others(batch)':>14} "
          f"{'own CPUs loop':>14} {'own CPUs batch':>15}  quiet")
    for k, (tl, tb, ol, ob, cl, cb) in enumerate(pairs):
        q = max(ol, ob) < QUIET_CPU
        print(f"{k:>4} {tl / 1e6:9.1f} {tb / 1e6:9.1f} {tl / tb:10.2f} {ol:13.2f} {ob:14.2f} {cl:14.2f} {cb:15.2f}  "
              f"{'yes' if q else 'no'}")
    quiet = [p for p in pairs if max(p[2], p[3]) < QUIET_CPU]
    use = quiet if len(quiet) >= 3 else pairs
    ml, mb = np.median([p[0] for p in use]), np.median([p[1] for p in use])
    sp = ml / mb
    which = f"{len(quiet)} quiet pairs" if use is quiet else f"ALL {len(pairs)} pairs (only {len(quiet)} quiet: host busy)"
    print(f"over {which}: loop median {ml / 1e6:.1f} ms ({ml / nprob / 1e3:.2f} µs/problem), batch median "
          f"{mb / 1e6:.1f} ms ({mb / nprob / 1e3:.2f} µs/problem); speed-up {sp:.2f}×; median of per-pair ratios "
          f"{np.median([p[0] / p[1] for p in use]):.2f}×")
    if use is quiet and len(quiet) < len(pairs):
        al, ab = np.median([p[0] for p in pairs]), np.median([p[1] for p in pairs])
        print(f"(all {len(pairs)} pairs: loop {al / 1e6:.1f} ms, batch {ab / 1e6:.1f} ms, speed-up {al / ab:.2f}×)")
    print(f"results identical (H bitwise, inlier masks, RobustResult ==): {same} "
          f"(H {same_h}, masks {same_mask}, objects {same_obj})")
    print()
    targets.append((f"batch speed-up ≥ {BATCH_TARGET}× on {os.cpu_count()} CPUs ({which})", sp >= BATCH_TARGET,
                    f"{sp:.2f}×"))
    targets.append(("batch results identical to single calls", same, str(same)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: 4 seeds (8 at 80 %%), 1 call, 1000-problem batch")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--seeds-hard", type=int, default=40)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--batch-n", type=int, default=10000)
    ap.add_argument("--batch-rounds", type=int, default=5, help="quiet loop/batch pairs wanted")
    ap.add_argument("--batch-max-rounds", type=int, default=25)
    ap.add_argument("--batch-budget", type=float, default=240.0, help="seconds")
    a = ap.parse_args()
    if a.quick:
        a.seeds, a.seeds_hard, a.reps, a.batch_n, a.batch_rounds, a.batch_max_rounds = 4, 8, 1, 1000, 2, 4
    header([os.path.relpath(sys.executable)] + sys.argv)
    print(f"# peers: homog estimate_homography(src, dst) [defaults: lo-ransac, threshold 3, conf 0.999, "
          f"max 10000 iters, seed 0]; cv2.findHomography(src, dst, flag, 3.0) [conf 0.995, 2000 iters]; "
          f"poselib.estimate_homography(src, dst, {{'max_reproj_error': 3.0}}, {{}}). Reference: {REF}.")
    print()
    targets = []
    t_all, c_all = time.perf_counter(), cpu_snapshot()
    for n, ratio in CONFIGS:
        ns = a.seeds_hard if ratio >= 0.8 else a.seeds
        t0, c0 = time.perf_counter(), cpu_snapshot()
        res = run_config(n, ratio, list(range(ns)), a.reps)
        dt = time.perf_counter() - t0
        summarize(n, ratio, res, ns, a.reps, targets)
        print(f"(config took {dt:.1f} s; other processes kept {others_load(c0, cpu_snapshot(), dt):.2f} "
              f"of {os.cpu_count()} CPUs busy meanwhile)\n")
    batch_section(a.batch_n, a.batch_rounds, a.batch_max_rounds, a.batch_budget, targets)
    print("## Targets")
    for what, ok, val in targets:
        print(f"{'PASS' if ok else 'MISS'}  {what}: {val}")
    dt = time.perf_counter() - t_all
    print(f"\n# total {dt:.0f} s; other processes kept {others_load(c_all, cpu_snapshot(), dt):.2f} CPUs busy "
          f"on average; load average at end: "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
