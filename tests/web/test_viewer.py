#!/usr/bin/python3
"""Browser tests of `kdswap serve` (ctest label web): Debian's chromium in headless mode, driven
by chromium-driver through python3-selenium; nothing is downloaded. A session on a
Marschner-Lobb volume, host + 2 render ranks:

  - without the token (or with a wrong one, or from a foreign origin) the page and the WebSocket
    answer 403;
  - the page opens with the token and shows a first frame;
  - a drag changes the camera and a different image arrives;
  - moving an opacity point changes the image, and so does adding and dragging a colour point;
  - save writes a PNG equal to a batch `render` of the same camera and table (>= 50 dB);
  - a clip plane from the panel changes the image;
  - save session, a change, load session: the saved session's picture again;
  - silhouettes, depth cue and an isosurface from the volume's panel each change the image;
  - when the page closes, --exit-when-idle ends every rank with exit code 0.

Exit 77 (ctest: skipped) when selenium or chromium is not installed; with KDSWAP_REQUIRE_ALL=1
(CI) that is a failure.
"""
import base64
import json
import math
import os
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, ".."))
sys.path.insert(0, os.path.join(here, "..", "..", "scripts"))
from kdswap_checks import arguments, check, finish, mpiexec, psnr, skip  # noqa: E402
from websocket_client import serve_url  # noqa: E402

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
except ImportError:
    skip("python3-selenium is not installed")

VOLUME = ["--volume", "marschner-lobb:48", "--size", "256x256"]
def status_of(url):
    try:
        return urllib.request.urlopen(url, timeout=10).status
    except urllib.error.HTTPError as e:
        return e.code


def upgrade_status(port, path, origin=None):
    """The status code of a WebSocket upgrade request."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        request = (f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                   "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                   "Sec-WebSocket-Version: 13\r\n")
        if origin:
            request += f"Origin: {origin}\r\n"
        s.sendall((request + "\r\n").encode())
        line = s.recv(4096).decode(errors="replace").split("\r\n")[0]
        return int(line.split()[1])


def frame_data(driver):
    """The displayed frame's pixels as a PNG data URL."""
    return driver.execute_script(
        "const i = document.getElementById('frame'); const c = document.createElement('canvas');"
        "c.width = i.naturalWidth; c.height = i.naturalHeight; c.getContext('2d').drawImage(i, 0, 0);"
        "return c.toDataURL();")


def orbit_matches(before, after, azimuth, elevation, tolerance=0.5):
    """Whether camera `after` is `before` orbited by `azimuth` then `elevation` degrees about
    its focal point, judged without kdswap's camera code: the angle the eye turned through, and
    the side of the view it moved to (right for a positive azimuth, up for a positive
    elevation)."""
    def sub(a, b):
        return [x - y for x, y in zip(a, b)]

    def dot(a, b):
        return sum(x * y for x, y in zip(a, b))

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

    def unit(a):
        n = math.sqrt(dot(a, a))
        return [x / n for x in a]

    if sub(before["focal_point"], after["focal_point"]) != [0, 0, 0]:
        return False
    eye0 = unit(sub(before["position"], before["focal_point"]))
    eye1 = unit(sub(after["position"], after["focal_point"]))
    turned = math.degrees(math.acos(max(-1.0, min(1.0, dot(eye0, eye1)))))
    want = math.degrees(math.acos(math.cos(math.radians(azimuth)) *
                                  math.cos(math.radians(elevation))))
    right = unit(cross([-x for x in eye0], before["view_up"]))
    up = unit(cross(right, [-x for x in eye0]))
    moved = sub(eye1, eye0)
    return (abs(turned - want) <= tolerance and
            (dot(moved, right) > 0) == (azimuth > 0) and (dot(moved, up) > 0) == (elevation > 0))


def wait_full_frame(driver, after, timeout=60):
    """Waits for a full-quality frame newer than count `after`; returns the new count."""
    WebDriverWait(driver, timeout).until(
        lambda d: d.execute_script("return window.kdswap.fullFrames") > after
        and d.execute_script("return !window.kdswap.lastFrame.lod"))
    time.sleep(0.3)  # the image element has loaded it
    return driver.execute_script("return window.kdswap.fullFrames")


def main():
    args = arguments()
    if not (os.path.exists("/usr/bin/chromium") and os.path.exists("/usr/bin/chromedriver")):
        skip("chromium or chromium-driver is not installed")
    serve = subprocess.Popen(
        mpiexec(3) + [args.kdswap, "serve", "--port", "0", "--exit-when-idle", "--quiet"] + VOLUME
        + ["--out", os.path.join(args.out, "x.png")],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    url, port, token, lines = serve_url(serve, "FAIL ")  # the rest of the output kept behind

    base = f"http://127.0.0.1:{port}"
    check(status_of(base + "/") == 403, "the page without the token: 403")
    check(status_of(base + "/?token=" + "0" * 32) == 403, "the page with a wrong token: 403")
    check(upgrade_status(port, "/ws") == 403, "the WebSocket without the token: 403")
    check(upgrade_status(port, f"/ws?token={token}", "http://evil.example") == 403,
          "the WebSocket from a foreign origin: 403")

    options = Options()
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--window-size=1000,700"):
        options.add_argument(flag)
    options.binary_location = "/usr/bin/chromium"
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    try:
        driver.get(url)
        count = wait_full_frame(driver, 0)
        check(count >= 1, "the page shows a first frame")
        first = frame_data(driver)
        camera0 = driver.execute_script("return window.kdswap.state.camera")
        camera = camera0["position"]

        view = driver.find_element(By.ID, "frame")
        ActionChains(driver).move_to_element(view).click_and_hold().move_by_offset(40, 0) \
            .move_by_offset(40, 15).release().perform()
        WebDriverWait(driver, 30).until(
            lambda d: d.execute_script("return window.kdswap.state.camera.position") != camera)
        count = wait_full_frame(driver, count)
        dragged = frame_data(driver)
        check(dragged != first, "a drag changes the camera and a different image arrives")
        drag_camera = driver.execute_script("return window.kdswap.state.camera")
        with open(os.path.join(args.out, "dragged.png"), "wb") as f:
            f.write(base64.b64decode(dragged.split(",", 1)[1]))
        # The page's rule: a drag of (dx, dy) pixels orbits by azimuth -0.4 dx and elevation
        # +0.4 dy degrees about the focal point; this one, (80, 15), by -32 and +6: the eye
        # turns by acos(cos 32° cos 6°) = 32.5° and moves against the view's right (a negative
        # azimuth, vtkCamera's sense) and towards its up.
        check(orbit_matches(camera0, drag_camera, -32.0, 6.0),
              f"the drag orbits the camera as the page's rule says: from {camera0} to "
              f"{drag_camera}")

        canvas = driver.find_element(By.CSS_SELECTOR, "canvas.tf")
        # The last opacity point (the ramp's top, 6 px inside the canvas's right edge, 4 px
        # below its top) down by 50 px.
        ActionChains(driver).move_to_element_with_offset(canvas, canvas.size["width"] // 2 - 7,
                                                         -canvas.size["height"] // 2 + 5) \
            .click_and_hold().move_by_offset(0, 25).move_by_offset(0, 25).release().perform()
        WebDriverWait(driver, 30).until(lambda d: d.execute_script("return window.kdswap.tf[1]"))
        count = wait_full_frame(driver, count)
        edited = frame_data(driver)
        check(edited != dragged, "moving an opacity point changes the image")

        # A colour point: double-click the middle of the strip (the colour it shows there, so
        # the image stays), then drag it right: the colours between the ends shift.
        strip = driver.find_element(By.CSS_SELECTOR, "canvas.colors")
        ActionChains(driver).move_to_element_with_offset(strip, 0, 7).double_click().perform()
        WebDriverWait(driver, 30).until(lambda d: d.execute_script(
            "return (window.kdswap.tf[1].RGBPoints || []).length") >= 12)
        count = wait_full_frame(driver, count)
        recoloured = frame_data(driver)
        ActionChains(driver).move_to_element_with_offset(strip, 0, 5).click_and_hold() \
            .move_by_offset(30, 0).move_by_offset(30, 0).release().perform()
        count = wait_full_frame(driver, count)
        points = driver.execute_script("return window.kdswap.tf[1].RGBPoints")
        check(frame_data(driver) != recoloured and len(points) == 12,
              f"adding and dragging a colour point changes the image ({len(points) // 4} points)")

        driver.find_element(By.ID, "saveName").clear()
        driver.find_element(By.ID, "saveName").send_keys("view.png")
        driver.find_element(By.ID, "save").click()
        WebDriverWait(driver, 60).until(lambda d: d.execute_script("return window.kdswap.saved"))
        saved = driver.execute_script("return window.kdswap.saved")
        table = driver.execute_script("return window.kdswap.tf[1]")
        check(driver.execute_script("return document.getElementById('classification').value")
              == "pre", "the panel shows the session's classification")

        # A clip plane from the panel (after the save, which compares without it).
        count = driver.execute_script("return window.kdswap.fullFrames")
        before = frame_data(driver)
        driver.find_element(By.ID, "planeOn").click()
        count = wait_full_frame(driver, count)
        check(frame_data(driver) != before and
              not driver.find_element(By.ID, "error").text,
              "a clip plane from the panel changes the image")

        # Save the session (the clip plane on), change it, load it back: the same picture.
        clipped = frame_data(driver)
        driver.execute_script("window.kdswap.saved = null;")
        driver.find_element(By.ID, "saveScene").click()
        WebDriverWait(driver, 60).until(lambda d: d.execute_script("return window.kdswap.saved"))
        count = driver.execute_script("return window.kdswap.fullFrames")
        driver.find_element(By.ID, "planeOn").click()
        count = wait_full_frame(driver, count)
        check(frame_data(driver) != clipped, "the clip plane off changes the image again")
        driver.find_element(By.ID, "loadScene").click()
        WebDriverWait(driver, 60).until(
            lambda d: d.find_element(By.ID, "saved").text == "loaded"
            or d.find_element(By.ID, "error").text)
        count = wait_full_frame(driver, count)
        check(frame_data(driver) == clipped and not driver.find_element(By.ID, "error").text,
              "load session brings back the saved session's picture "
              f"({driver.find_element(By.ID, 'error').text or 'no error'})")

        # The style controls of the volume's panel: each changes the picture, without an error.
        for cls, what in ((".silhouettes", "silhouettes"), (".depthCue", "depth cue"),
                          (".isoOn", "an isosurface")):
            before = frame_data(driver)
            count = driver.execute_script("return window.kdswap.fullFrames")
            driver.find_element(By.CSS_SELECTOR, "#volumes " + cls).click()
            count = wait_full_frame(driver, count)
            error = driver.find_element(By.ID, "error").text
            check(frame_data(driver) != before and not error,
                  f"{what} from the panel changes the image ({error or 'no error'})")
    finally:
        driver.quit()

    path = os.path.join(args.out, "view.png")
    check(os.path.exists(path), "save writes " + path)
    cam = saved["state"]["camera"]
    with open(os.path.join(args.out, "tf.json"), "w") as f:
        json.dump([table], f)
    batch = os.path.join(args.out, "batch.png")
    vec = lambda v: ",".join(repr(x) for x in v)
    render = subprocess.run(
        mpiexec(3) + [args.kdswap, "render"] + VOLUME
        + ["--tf", os.path.join(args.out, "tf.json"), "--camera-position", vec(cam["position"]),
           "--camera-focal-point", vec(cam["focal_point"]), "--camera-view-up", vec(cam["view_up"]),
           "--view-angle", repr(cam["view_angle"]), "--quiet", "--out", batch],
        capture_output=True, text=True, timeout=120)
    check(render.returncode == 0, "the batch render of the saved parameters runs")
    value = psnr(args.kdswap, path, batch)
    check(value >= 50.0, f"the saved PNG equals the batch render: {value} dB >= 50")

    # The picture after the drag is the frame of the camera the page reports (default table).
    batch = os.path.join(args.out, "batch_drag.png")
    render = subprocess.run(
        mpiexec(3) + [args.kdswap, "render"] + VOLUME
        + ["--camera-position", vec(drag_camera["position"]),
           "--camera-focal-point", vec(drag_camera["focal_point"]),
           "--camera-view-up", vec(drag_camera["view_up"]),
           "--view-angle", repr(drag_camera["view_angle"]), "--quiet", "--out", batch],
        capture_output=True, text=True, timeout=120)
    check(render.returncode == 0, "the batch render of the dragged camera runs")
    value = psnr(args.kdswap, os.path.join(args.out, "dragged.png"), batch)
    check(value >= 50.0, f"the picture after the drag equals a batch render at the camera the "
                         f"page reports: {value} dB >= 50")

    try:
        code = serve.wait(timeout=60)
    except subprocess.TimeoutExpired:
        serve.kill()
        code = None
    check(code == 0, f"the last page closed: every rank ends with exit code 0 ({code})")
    finish("".join(lines))


if __name__ == "__main__":
    main()
