#!/usr/bin/env python3
"""Check that the workspace's declared `rust-version` is the real minimum.

The real minimum is at least the highest `rust-version` any dependency declares (read from
`cargo metadata`; older toolchains cannot be installed here to try). Exits 1, naming the
dependency, when the workspace declares less; prints the figures either way.
"""

import json
import subprocess
import sys


def version_key(v: str) -> tuple[int, ...]:
    parts = [int(p) for p in v.split(".")[:3]]
    return tuple(parts + [0] * (3 - len(parts)))


def host_triple() -> str:
    out = subprocess.run(["rustc", "-vV"], check=True, capture_output=True, text=True).stdout
    return next(l.split(": ", 1)[1] for l in out.splitlines() if l.startswith("host: "))


def main() -> int:
    meta = json.loads(
        subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--locked",
             "--filter-platform", host_triple()],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
    members = set(meta["workspace_members"])
    ours = {p["rust_version"] for p in meta["packages"] if p["id"] in members}
    if len(ours) != 1 or None in ours:
        print(f"check_msrv: workspace members declare {sorted(map(str, ours))}; expected one rust-version")
        return 1
    declared = ours.pop()
    # Only the dependencies the build resolves for this platform (the resolve graph), not every
    # package in the lock file.
    resolved = {n["id"] for n in meta["resolve"]["nodes"]}
    deps = [
        (p["rust_version"], p["name"], p["version"])
        for p in meta["packages"]
        if p["id"] in resolved and p["id"] not in members and p.get("rust_version")
    ]
    highest = max(deps, key=lambda d: version_key(d[0]))
    print(f"check_msrv: declared rust-version {declared}; highest in the dependency tree "
          f"{highest[0]} ({highest[1]} {highest[2]})")
    if version_key(declared) < version_key(highest[0]):
        print(f"check_msrv: rust-version {declared} is below what {highest[1]} {highest[2]} needs")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
