#!/usr/bin/env python3
"""Two builds of homog in one process, inside compare_peers.py's interleaved protocol.

On this shared host two benchmark runs minutes apart can differ by 30 % (its slow phases slow
a short homog call more than OpenCV's), so a change is judged by timing the old and the new
build side by side: both join the peers as two more "peers", called in the same seeded random
order per problem and repetition, and the script prints their medians and their ratios to
USAC_MAGSAC from the same run.

Usage (from the repository root, with the bench venv of compare_peers.py):

    # unpack a wheel of each build as a package of its own name, e.g. for the working tree:
    .venv-bench/bin/pip wheel --no-deps -w /tmp/wa . && mkdir -p /tmp/ab \\
        && (cd /tmp/ab && unzip -q -o /tmp/wa/homog-*.whl 'homog/*' && mv homog homog_b)
    # …and the same from a `git archive <rev>` checkout into /tmp/ab/homog_a
    .venv-bench/bin/python benches/python/ab_builds.py /tmp/ab [configs]

`configs` is how many of compare_peers.CONFIGS to run (default 2: N = 200 and 1000). The
packages import their extension relatively, so a renamed package directory works.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_peers as cp  # noqa: E402


def main():
    where = sys.argv[1] if len(sys.argv) > 1 else "/tmp/ab"
    k = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    sys.path.insert(0, where)
    import homog_a  # noqa: PLC0415
    import homog_b  # noqa: PLC0415

    a = ("A", lambda s, d: homog_a.estimate_homography(s, d), cp.post_homog)
    b = ("B", lambda s, d: homog_b.estimate_homography(s, d), cp.post_homog)
    cp.PEERS[:] = [a, b] + [p for p in cp.PEERS if p[0] != "homog"]
    ref = cp.REF
    print(f"A = {os.path.dirname(homog_a.__file__)}, B = {os.path.dirname(homog_b.__file__)}")
    for n, r in cp.CONFIGS[:k]:
        res = cp.run_config(n, r, list(range(20)), 3)
        t = {nm: np.median(v) / 1e3 for nm, v in res["times"].items()}
        pr = {nm: np.median(v) for nm, v in res["paired"].items()}
        print(f"N = {n}, {r:.0%}: A {t['A']:.1f} µs, B {t['B']:.1f} µs, {ref} {t[ref]:.1f} µs | "
              f"ratio A {t['A'] / t[ref]:.3f}, B {t['B'] / t[ref]:.3f} | "
              f"paired A {pr['A']:.3f}, B {pr['B']:.3f}")


if __name__ == "__main__":
    main()
