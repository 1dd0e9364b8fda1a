"""The tira-teima page in a real browser: headless Chromium (Debian's /usr/bin/chromium, or
$CHROMIUM) driven by Playwright for Python against `homog serve --port 0`.

The binary is $HOMOG_BIN, else target/debug/homog (`scripts/browser_test.sh` builds it).
With $HOMOG_SCREENSHOT set, the page screenshot is also written there (the README's picture).

Flow: open the demo frame through the file picker, click six landmarks at their known pixels
(three picked from the searchable list, three on the pitch diagram), undo/redo, zoom and pan,
the attacker, two defenders, the ball and a distance; export the scene and run `homog offside` on it: the page's verdict,
margin and interval are the CLI's. The overlay shown is the server's own PNG (sampled on the
projected offside line and on a grid). A malformed upload shows its error and the page keeps
working.
"""
import base64
import json
import os
import subprocess
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("HOMOG_BIN", ROOT / "target" / "debug" / "homog"))
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")

sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")


@pytest.fixture(scope="module")
def server():
    assert BIN.exists(), f"{BIN}: build it first (cargo build -p homog-cli) or set HOMOG_BIN"
    proc = subprocess.Popen([str(BIN), "serve", "--port", "0"], stdout=subprocess.PIPE, text=True)
    line = proc.stdout.readline().strip()
    prefix = "homog serve: listening on "
    assert line.startswith(prefix), line
    yield line[len(prefix):].rstrip("/")
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture(scope="module")
def page():
    assert Path(CHROMIUM).exists(), f"{CHROMIUM}: no Chromium (apt-get install -y chromium)"
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        pg = browser.new_page(viewport={"width": 1600, "height": 900}, accept_downloads=True)
        yield pg
        browser.close()


def fetch(url, data=None):
    with urllib.request.urlopen(urllib.request.Request(url, data=data), timeout=60) as r:
        return r.read()


def settle(page):
    """Wait until the page has shown the answer to its latest request."""
    page.wait_for_function("document.body.dataset.rendered === String(requestSeq)", timeout=60000)


def click_frame(page, px):
    """Click frame pixel px (origin at the centre of the top-left pixel)."""
    box = page.locator("#frame-img").bounding_box()
    w, h = page.evaluate("[state.frame.width, state.frame.height]")
    page.mouse.click(box["x"] + (px[0] + 0.5) * box["width"] / w, box["y"] + (px[1] + 0.5) * box["height"] / h)


def frame_to_screen(page, px):
    box = page.locator("#frame-img").bounding_box()
    w, h = page.evaluate("[state.frame.width, state.frame.height]")
    return box["x"] + (px[0] + 0.5) * box["width"] / w, box["y"] + (px[1] + 0.5) * box["height"] / h


SAMPLE_JS = """async ([b64, pts]) => {
  const img = new Image(); img.src = "data:image/png;base64," + b64; await img.decode();
  const c = document.createElement("canvas"); c.width = img.width; c.height = img.height;
  const g = c.getContext("2d"); g.drawImage(img, 0, 0);
  const d = g.getImageData(0, 0, img.width, img.height).data;
  return pts.map(([x, y]) => { const i = 4 * (Math.round(y) * img.width + Math.round(x)); return [d[i], d[i + 1], d[i + 2]]; });
}"""


def sample(page, png: bytes, pts):
    """RGB at integer pixels of a PNG, decoded by the browser."""
    return page.evaluate(SAMPLE_JS, [base64.b64encode(png).decode(), [list(p) for p in pts]])


def is_red(rgb):
    return rgb[0] > 170 and rgb[1] < 120 and rgb[2] < 120


def test_click_through_a_calibration_and_an_offside_decision(server, page, tmp_path):
    frame = tmp_path / "demo_frame.png"
    frame.write_bytes(fetch(server + "/api/demo/frame.png"))
    demo = json.loads(fetch(server + "/api/demo/scene.json"))
    page.goto(server + "/")
    page.wait_for_selector("#lm-list button")
    page.set_input_files("#file", str(frame))
    page.wait_for_selector("#placeholder", state="hidden")
    settle(page)

    by_name = {c["landmark"]: c["px"] for c in demo["clicks"]}
    from_list = ["centre_mark", "right_penalty_area_top_corner", "right_penalty_mark"]
    from_diagram = ["right_penalty_area_bottom_corner", "right_goal_area_top_corner",
                    "right_penalty_area_bottom_goal_line"]
    for i, name in enumerate(from_list + from_diagram):
        click_frame(page, by_name[name])
        if name in from_list:
            page.fill("#lm-search", name.replace("_", " "))
            page.click(f'#lm-list button[data-name="{name}"]')
        else:
            page.click(f'#pitch-svg circle[data-name="{name}"]')
        settle(page)
        rows = page.locator("#residuals tbody tr").count()
        if i < 3:
            assert rows == 0 and page.get_attribute("#frame-img", "src").startswith("/api/frame/")
        else:  # calibrated from the 4th click on: residuals listed, the server's overlay shown
            assert rows == i + 1
            assert page.get_attribute("#frame-img", "src").startswith("blob:")
            assert page.locator("#residuals tr.worst").count() == 1
    page.keyboard.press("Control+z")
    settle(page)
    assert page.locator("#residuals tbody tr").count() == 5
    page.keyboard.press("Control+y")
    settle(page)
    assert page.locator("#residuals tbody tr").count() == 6

    # Zoom in (+) and pan by dragging: the view moves, no click is recorded; clicks made while
    # zoomed land on the same frame pixels.
    zoom0 = page.evaluate("view.zoom")
    page.keyboard.press("+")
    assert page.evaluate("view.zoom") > zoom0
    page.keyboard.press("a")
    x0 = page.evaluate("view.x")
    box = page.locator("#frame-view").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 30, cy + 10, steps=5)
    page.mouse.up()
    assert abs(page.evaluate("view.x") - x0 - 30) < 1
    assert page.evaluate("state.scene.attackers.length") == 0
    click_frame(page, demo["attacker"])
    page.keyboard.press("d")
    for d in demo["defenders"]:
        click_frame(page, d)
    page.keyboard.press("b")
    click_frame(page, demo["ball"])
    page.keyboard.press("m")
    click_frame(page, demo["distances"][0]["from"])
    click_frame(page, demo["distances"][0]["to"])
    page.keyboard.press("0")  # fit the frame again
    settle(page)
    verdict = page.text_content("#verdict")

    # The exported scene, read back by `homog offside`, gives the verdict the page shows.
    with page.expect_download() as dl:
        page.keyboard.press("s")
    scene_path = tmp_path / "scene.json"
    dl.value.save_as(scene_path)
    scene = json.loads(scene_path.read_text())
    assert [c["landmark"] for c in scene["clicks"]] == from_list + from_diagram
    for c in scene["clicks"]:
        assert max(abs(a - b) for a, b in zip(c["px"], by_name[c["landmark"]])) < 1.0
    assert scene["frame"] == frame.name  # next to scene.json, as `homog offside` resolves it
    cli = json.loads(subprocess.run([str(BIN), "offside", str(scene_path)], capture_output=True,
                                    check=True, text=True).stdout)
    v = cli["verdicts"][0]
    expected = "TOO CLOSE TO CALL" if v["too_close_to_call"] else "OFFSIDE" if v["offside"] else "ONSIDE"
    assert verdict == expected == "OFFSIDE"  # the demo's attacker is 1.4 m beyond the line
    assert float(page.get_attribute("#margin", "data-value")) == v["margin"]["value"]
    assert float(page.get_attribute("#ci95", "data-lo")) == v["margin"]["ci95"][0]
    assert float(page.get_attribute("#ci95", "data-hi")) == v["margin"]["ci95"][1]
    lo, hi = v["margin"]["ci95"]
    assert page.text_content("#ci95") == f"[{lo:+.2f}, {hi:+.2f}] m"
    d = cli["distances"][0]
    assert page.text_content("#distances li").startswith(f"distance 1: {d['value']:.2f} m")
    assert abs(d["value"] - 11.0) < 0.3  # penalty mark to goal line

    # The overlay on screen is the server's PNG: red on the projected offside line, and the
    # same picture on a grid.
    overlay = fetch(f"{server}/api/overlay.png?frame={page.evaluate('state.frame.id')}",
                    scene_path.read_bytes())
    shot_path = tmp_path / "page.png"
    page.screenshot(path=str(shot_path))
    shot = shot_path.read_bytes()
    if os.environ.get("HOMOG_SCREENSHOT"):
        page.screenshot(path=os.environ["HOMOG_SCREENSHOT"], type="jpeg", quality=70)
    (a, b) = v["line_image"]
    on_line = []
    for t in [k / 20 for k in range(1, 20)]:
        p = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
        if 5 < p[0] < 1915 and 5 < p[1] < 1075:
            on_line.append(p)
    assert len(on_line) >= 5
    server_px = sample(page, overlay, on_line)
    assert sum(map(is_red, server_px)) >= 0.8 * len(on_line), server_px
    red_on_screen = 0
    for p in on_line:
        sx, sy = frame_to_screen(page, p)
        near = sample(page, shot, [(sx + dx, sy + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)])
        red_on_screen += any(map(is_red, near))
    assert red_on_screen >= 0.8 * len(on_line)
    grid = [(x, y) for x in range(40, 1920, 80) for y in range(30, 1080, 60)]
    ref = sample(page, overlay, grid)
    seen = sample(page, shot, [frame_to_screen(page, p) for p in grid])
    diffs = sorted(sum(abs(r - s) for r, s in zip(u, w)) / 3 for u, w in zip(ref, seen))
    assert diffs[len(diffs) // 2] < 12, diffs[len(diffs) // 2]


def test_a_malformed_upload_shows_an_error_and_the_page_keeps_working(server, page, tmp_path):
    before = page.text_content("#verdict")
    assert before == "OFFSIDE"
    # Dropped on the frame (drag-and-drop): a truncated PNG.
    bad = list(b"\x89PNG\r\n\x1a\nthis is not really a png")
    dt = page.evaluate_handle("""(bytes) => {
        const dt = new DataTransfer();
        dt.items.add(new File([new Uint8Array(bytes)], "broken.png", {type: "image/png"}));
        return dt; }""", bad)
    page.dispatch_event("#frame-view", "drop", {"dataTransfer": dt})
    page.wait_for_selector("#error:not([hidden])")
    assert page.text_content("#error").startswith("image error: frame")
    # And a text file through the picker.
    txt = tmp_path / "notes.png"
    txt.write_text("hello")
    page.set_input_files("#file", str(txt))
    page.wait_for_function("document.getElementById('error').textContent.includes('not a PNG or JPEG')")
    assert page.text_content("#verdict") == before
    # Still working: flip the attacking direction (R): the attacker is now in his own half.
    page.keyboard.press("r")
    settle(page)
    assert page.text_content("#verdict") == "ONSIDE"
    assert page.text_content("#defined-by") == "halfway_line"
    assert page.locator("#error").is_hidden()
    # The 9.15 m circle (C) redraws the overlay.
    src = page.get_attribute("#frame-img", "src")
    page.keyboard.press("c")
    settle(page)
    assert page.evaluate("state.scene.circle") is True
    assert page.get_attribute("#frame-img", "src") != src
    assert page.locator("#error").is_hidden()
