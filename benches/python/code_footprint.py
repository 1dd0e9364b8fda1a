#!/usr/bin/env python3
"""How much machine code a call runs: distinct 64-byte instruction-cache lines per function, read
from a callgrind profile taken with ``--dump-instr=yes``.

A short call (N = 200) that follows another library's call finds its code evicted from the
instruction cache and L2 (``neighbour_effect.py``); the lines it must fetch again are what this
counts. Usage (repository root, a venv with homog installed):

    valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file=/tmp/cg.out \\
        --toggle-collect='homog_core::estimate::estimate_homography*' \\
        .venv-bench/bin/python benches/python/code_footprint.py --run 200 0.3 10
    python3 benches/python/code_footprint.py /tmp/cg.out [TOP]

``--run N RATIO K`` calls ``homog.estimate_homography`` twice on each of K compare_peers.py
problems (the target of the valgrind command); ``PROFILE [TOP]`` prints the total and the TOP
(default 40) functions by code lines.
"""
import collections
import os
import re
import sys


def run(n, ratio, k):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import compare_peers as cp  # noqa: PLC0415
    import homog  # noqa: PLC0415

    probs = [cp.make(s, n, ratio) for s in range(k)]
    for _ in range(2):
        for src, dst, _, _ in probs:
            homog.estimate_homography(src, dst)


def footprint(path, top):
    names = {}

    def name(v):
        m = re.match(r"\((\d+)\)(?: (.*))?", v)
        if not m:
            return v
        if m.group(2):
            names[m.group(1)] = m.group(2)
        return names.get(m.group(1), v)

    lines = collections.defaultdict(set)
    every = set()
    cur, last, skip = None, 0, False
    with open(path) as f:
        for row in f:
            if row.startswith("fn="):
                cur = name(row.strip()[3:])
                continue
            if row.startswith("cfn="):
                name(row.strip()[4:])
                continue
            if row.startswith("calls="):
                skip = True  # the next cost line is the call's inclusive cost, not code of cur
                continue
            m = re.match(r"^(0x[0-9a-f]+|\+\d+|-\d+|\*)\s", row)
            if not m:
                continue
            t = m.group(1)
            if t.startswith("0x"):
                addr = int(t, 16)
            elif t[0] == "+":
                addr = last + int(t[1:])
            elif t[0] == "-":
                addr = last - int(t[1:])
            else:
                addr = last
            last = addr
            if skip:
                skip = False
                continue
            lines[cur].add(addr >> 6)
            every.add(addr >> 6)
    print(f"distinct 64-byte code lines: {len(every)} = {len(every) * 64 / 1024:.1f} KiB")
    for fn, s in sorted(lines.items(), key=lambda x: -len(x[1]))[:top]:
        print(f"{len(s) * 64:7d} B  {fn[:110]}")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--run"]:
        run(int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]))
    else:
        footprint(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 40)
