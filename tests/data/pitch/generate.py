"""Make scene.json: a synthetic broadcast camera (the model of homog-core's
pitch::synth_camera: 25 m high, 40 m behind the bottom touchline at x = 70 m, looking at
(80, 34), 55° horizontal field of view, 1920×1080) on a 105 × 68 pitch; clicks rounded to
0.1 px. Run: python3 generate.py > scene.json"""
import json
import numpy as np

C = np.array([70.0, -40.0, 25.0])
target = np.array([80.0, 34.0, 0.0])
W, Hh, hfov = 1920, 1080, 55.0
f = (target - C) / np.linalg.norm(target - C)
r = np.cross(f, [0, 0, 1.0]); r /= np.linalg.norm(r)
d = np.cross(f, r)
R = np.array([r, d, f])
fpx = (W / 2) / np.tan(np.radians(hfov) / 2)
K = np.array([[fpx, 0, (W - 1) / 2], [0, fpx, (Hh - 1) / 2], [0, 0, 1]])
M = np.eye(3); M[:, 2] = -C
H = K @ R @ M
H /= H[2, 2]


def px(x, y):
    q = H @ [x, y, 1.0]
    return [round(q[0] / q[2], 1), round(q[1] / q[2], 1)]


c = 34.0
landmarks = {
    "halfway_bottom": (52.5, 0.0), "centre_mark": (52.5, c), "centre_circle_top": (52.5, c + 9.15),
    "right_penalty_area_bottom_corner": (88.5, c - 20.16), "right_penalty_area_top_corner": (88.5, c + 20.16),
    "right_penalty_mark": (94.0, c), "right_goal_area_bottom_corner": (99.5, c - 9.16),
    "right_goal_area_top_corner": (99.5, c + 9.16), "right_penalty_area_bottom_goal_line": (105.0, c - 20.16),
}
scene = {
    "pitch": {"length": 105, "width": 68},
    "clicks": [{"landmark": k, "px": px(*v)} for k, v in landmarks.items()],
    "sigma_px": 1.0,
    "attacking": "right",
    "attacker": px(90.0, 30.0),
    "defenders": [px(102.0, 34.0), px(88.6, 44.0)],
    "ball": px(75.0, 20.0),
    "distances": [
        {"name": "penalty mark to goal line", "from": px(94.0, c), "to": px(105.0, c)},
        {"name": "goal area depth", "from": px(99.5, c - 9.16), "to": px(105.0, c - 9.16)},
    ],
}
print(json.dumps(scene, indent=1))
print("H", H.tolist(), file=__import__("sys").stderr)
