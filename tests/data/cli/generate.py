"""Generate the homog CLI test fixtures in this folder (deterministic, no numpy needed).

Run from this folder: python3 generate.py
"""
import json, random

H = [[1.1, 0.05, 12.0], [-0.03, 0.95, 7.0], [2e-4, 1e-4, 1.0]]

def apply(h, x, y):
    w = h[2][0] * x + h[2][1] * y + h[2][2]
    return ((h[0][0] * x + h[0][1] * y + h[0][2]) / w, (h[1][0] * x + h[1][1] * y + h[1][2]) / w)

rng = random.Random(42)
rows = []
for i in range(60):
    x, y = rng.uniform(0, 640), rng.uniform(0, 480)
    u, v = apply(H, x, y)
    if i % 6 == 5:  # 10 outliers
        u, v = rng.uniform(0, 700), rng.uniform(0, 500)
    else:
        u, v = u + rng.gauss(0, 0.3), v + rng.gauss(0, 0.3)
    rows.append((x, y, u, v, 1.0 - (i % 6 == 5) * 0.9 + rng.uniform(0, 0.05)))

with open("matches.txt", "w") as f:
    f.write("# 60 correspondences, 10 outliers (every 6th), truth H in H_truth.json\n")
    f.write("x1 y1 x2 y2\n")
    for r in rows:
        f.write("%r %r %r %r\n" % r[:4])
with open("matches.csv", "w") as f:
    f.write("# same as matches.txt, with a quality column (higher is better)\n")
    f.write("quality,x1,y1,x2,y2\n")
    for r in rows:
        f.write("%r,%r,%r,%r,%r\n" % (r[4], r[0], r[1], r[2], r[3]))
with open("matches.json", "w") as f:
    json.dump({"src": [[r[0], r[1]] for r in rows], "dst": [[r[2], r[3]] for r in rows]}, f)
    f.write("\n")
# np.savetxt(fname, a) writes '%.18e' separated by single spaces.
with open("savetxt.txt", "w") as f:
    for r in rows:
        f.write(" ".join("%.18e" % v for v in r[:4]) + "\n")
with open("H_truth.json", "w") as f:
    json.dump({"H": H}, f)
    f.write("\n")
with open("H_truth.txt", "w") as f:
    f.write("# the truth H of matches.txt as 3 lines of 3 numbers\n")
    for row in H:
        f.write(" ".join(repr(v) for v in row) + "\n")

# exact 4-point problem: seed 000 Fig. 27
with open("seed000.txt", "w") as f:
    f.write("# seed 000 Fig. 27: pitch (m) -> image (px)\n")
    for r in [(93.5, 21, -119, -90), (93.5, 57.66, -147, 32), (104.5, 28.34, 63, -40), (110, 75, 34.5, 54)]:
        f.write("%s %s %s %s\n" % r)

with open("collinear.txt", "w") as f:
    for i in range(200):
        x = 3.0 * i
        f.write("%r %r %r %r\n" % (x, 2.0 * x + 1.0, rng.uniform(0, 640), rng.uniform(0, 480)))

lines = open("matches.txt").read().splitlines()
# line 17 (1-based) has 3 numbers
bad = list(lines)
bad[16] = " ".join(bad[16].split()[:3])
open("short_row.txt", "w").write("\n".join(bad) + "\n")
bad = list(lines)
f = bad[9].split(); f[2] = "nan"; bad[9] = " ".join(f)
open("nan.txt", "w").write("\n".join(bad) + "\n")
bad = list(lines)
f = bad[11].split(); f[1] = "inf"; bad[11] = " ".join(f)
open("inf.txt", "w").write("\n".join(bad) + "\n")
open("three_points.txt", "w").write("0 0 1 1\n1 0 2 1\n0 1 1 2\n")
json.dump({"src": [[0, 0], [1, 0], [1, 1], [0, 1]], "dst": [[0, 0], [2, 0], [2, 2]]}, open("mismatch.json", "w"))
open("malformed.json", "w").write('{"src": [[0, 0], [1, 0]],\n "dst": [[0, 0], [1 0]]}\n')
open("malformed.csv", "w").write("x1,y1,x2,y2\n1,2,3,4\n1,2,abc,4\n")
json.dump({"H": [[1, 2], [3]]}, open("bad_h.json", "w"))
open("singular_h.txt", "w").write("1 2 3\n2 4 6\n0 0 1\n")
# a point on the vanishing line w = 1 - x/100 = 0, i.e. x = 100
json.dump({"H": [[1, 0, 0], [0, 1, 0], [-0.01, 0, 1]]}, open("H_horizon.json", "w"))
open("points.txt", "w").write("# x y\n0 0\n100 50\n\n320 240 # centre\n")
open("horizon_points.txt", "w").write("0 0\n50 5\n100 7\n")

batch = [  # the middle line is written malformed below
    {"id": "a", "src": [[r[0], r[1]] for r in rows], "dst": [[r[2], r[3]] for r in rows], "method": "msac", "threshold": 2.0},
    None,
    {"id": "c", "src": [[3.0 * i, 6.0 * i + 1] for i in range(20)], "dst": [[i, 2.0 * i * i % 17] for i in range(20)], "method": "ransac"},
]
with open("batch.jsonl", "w") as f:
    f.write(json.dumps(batch[0]) + "\n")
    f.write('{"src": [[0, 0], [1, 0]], "dst": ' + "\n")   # malformed
    f.write(json.dumps(batch[2]) + "\n")
