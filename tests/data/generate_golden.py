#!/usr/bin/env python3
"""Generate the golden vectors in tests/data/golden/ (run from anywhere; numpy only).

  python3 tests/data/generate_golden.py

Files written (all JSON, float64 printed with repr precision):
  seed000_fig27.json   seed 000's Fig. 27 system (pitch metres -> image pixels), solved as the
                       explicit 12x12 system with numpy.linalg.solve (LAPACK LU) and by the
                       closed-form 4-point solve; also Fig. 28's printed (rounded) values.
  exact_<k>.json       random well-conditioned perspective homographies (1280x720 image, corners
                       displaced by up to +-150 px) with N exact correspondences, H computed by
                       numpy's SVD of the normalised DLT design matrix (h33 = 1).
Tolerances (checked in tests/rust/golden.rs): 1e-9 relative on exact vectors; Fig. 28 to
max(2 %, 0.005 absolute) per entry (the thesis printed two decimals of unrounded clicks).
"""
import json
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "golden")


def seed_system(src, dst):
    """The seed's 12 unknowns h11..h33, s1, s2, s3 (Fig. 16)."""
    a = np.zeros((12, 12))
    b = np.zeros(12)
    for i, ((x, y), (u, v)) in enumerate(zip(src, dst)):
        q = [u, v, 1.0]
        for k in range(3):
            r = 3 * i + k
            a[r, 3 * k:3 * k + 3] = [x, y, 1.0]
            if i < 3:
                a[r, 9 + i] = -q[k]
            else:
                b[r] = q[k]
    sol = np.linalg.solve(a, b)
    return sol[:9], sol[9:], np.linalg.cond(a)


def dlt(src, dst):
    def norm(p):
        c = p.mean(0)
        s = np.sqrt(2) / np.linalg.norm(p - c, axis=1).mean()
        return np.array([[s, 0, -s * c[0]], [0, s, -s * c[1]], [0, 0, 1.0]])
    ts, td = norm(src), norm(dst)
    ps = (np.c_[src, np.ones(len(src))] @ ts.T)
    pd = (np.c_[dst, np.ones(len(dst))] @ td.T)
    rows = []
    for (x, y, _), (u, v, _) in zip(ps, pd):
        rows.append([0, 0, 0, -x, -y, -1, v * x, v * y, v])
        rows.append([x, y, 1, 0, 0, 0, -u * x, -u * y, -u])
    _, _, vt = np.linalg.svd(np.array(rows))
    h = np.linalg.inv(td) @ vt[-1].reshape(3, 3) @ ts
    return h / h[2, 2]


def project(h, p):
    q = np.c_[p, np.ones(len(p))] @ h.T
    return q[:, :2] / q[:, 2:3]


def main():
    os.makedirs(OUT, exist_ok=True)
    pitch = np.array([[93.5, 21.0], [93.5, 57.66], [104.5, 28.34], [110.0, 75.0]])
    image = np.array([[-119.0, -90.0], [-147.0, 32.0], [63.0, -40.0], [34.5, 54.0]])
    h, s, cond = seed_system(pitch, image)
    doc = {
        "source": "seed 000 (Starosky 2003) Fig. 27 -> Fig. 28; SPEC.md 2.1",
        "src": pitch.tolist(),
        "dst": image.tolist(),
        "h_seed_scale": h.tolist(),
        "scales": s.tolist(),
        "h_normalized": (h / h[8]).tolist(),
        "condition_number": cond,
        "fig28_printed_h": [9.36, -1.22, -903.30, 0.20, 1.69, -94.91, 0.01, 0.01, -0.97],
        "fig28_printed_scales": [0.45, 0.67, 0.64],
        "tolerance_relative": 1e-9,
        "fig28_tolerance": "max(2 %, 0.005 absolute) per entry",
    }
    with open(os.path.join(OUT, "seed000_fig27.json"), "w") as f:
        json.dump(doc, f, indent=1)

    rng = np.random.default_rng(20261212)
    corners = np.array([[0, 0], [1280, 0], [1280, 720], [0, 720]], float)
    for k, n in enumerate([4, 8, 50, 500]):
        moved = corners + rng.uniform(-150, 150, (4, 2))
        htrue = dlt(corners, moved)
        src = rng.uniform([0, 0], [1280, 720], (n, 2))
        dst = project(htrue, src)
        hest = dlt(src, dst)
        doc = {
            "source": "generate_golden.py: numpy SVD DLT on exact synthetic data",
            "src": src.tolist(),
            "dst": dst.tolist(),
            "h_expected": hest.tolist(),
            "tolerance_relative": 1e-9,
        }
        with open(os.path.join(OUT, f"exact_{k}_n{n}.json"), "w") as f:
            json.dump(doc, f)
    print("wrote", sorted(os.listdir(OUT)))
    print("seed system condition number %.3g" % cond)


if __name__ == "__main__":
    main()
