#!/usr/bin/python3
"""Browser test of the viewer's stroke controls (ctest label web; docs/flow.md#strokes): a session
on a vector field's speed with strokes (rotation:32, host + 2 render ranks) in Debian's headless
chromium:

  - the volume's panel shows the strokes row, set from the session (density, width);
  - the width slider, the length slider (new strokes traced on the render ranks) and the
    strokes' checkbox each change the image, without an error;
  - when the page closes, --exit-when-idle ends every rank with exit code 0.

Exit 77 (ctest: skipped) when selenium or chromium is not installed; with KDSWAP_REQUIRE_ALL=1
(CI) that is a failure.
"""
import os
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, ".."))
sys.path.insert(0, os.path.join(here, "..", "..", "scripts"))
from kdswap_checks import arguments, check, finish, mpiexec, skip  # noqa: E402
from websocket_client import serve_url  # noqa: E402

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
except ImportError:
    skip("python3-selenium is not installed")

VOLUME = ["--volume", "rotation:32", "--derive", "speed", "--opacity-unit-distance", "4",
          "--strokes", "density:150", "--stroke-width", "2", "--size", "192x192"]


def frame_data(driver):
    """The displayed frame's pixels as a PNG data URL."""
    return driver.execute_script(
        "const i = document.getElementById('frame'); const c = document.createElement('canvas');"
        "c.width = i.naturalWidth; c.height = i.naturalHeight; c.getContext('2d').drawImage(i, 0, 0);"
        "return c.toDataURL();")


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
    url, _, _, lines = serve_url(serve, "FAIL ")
    options = Options()
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--window-size=1000,700"):
        options.add_argument(flag)
    options.binary_location = "/usr/bin/chromium"
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    try:
        driver.get(url)
        count = wait_full_frame(driver, 0)
        row = driver.find_element(By.CSS_SELECTOR, "#volumes .strokeRow")
        check(row.is_displayed(), "the volume's panel shows the strokes row")
        check(driver.find_element(By.CSS_SELECTOR, "#volumes .strokeCount").get_attribute("value")
              == "150", "the row's density is the session's")
        # A slider moved as a user would: its value, then its input or change event.
        for cls, value, event, what in ((".strokeWidth", "5", "input", "the width slider"),
                                        (".strokeLength", None, "change", "the length slider")):
            before = frame_data(driver)
            driver.execute_script(
                "const e = document.querySelector('#volumes ' + arguments[0]);"
                "e.value = arguments[1] === null ? e.max / 2 : arguments[1];"
                "e.dispatchEvent(new Event(arguments[2]));", cls, value, event)
            count = wait_full_frame(driver, count)
            error = driver.find_element(By.ID, "error").text
            check(frame_data(driver) != before and not error,
                  f"{what} changes the image ({error or 'no error'})")
        before = frame_data(driver)
        driver.find_element(By.CSS_SELECTOR, "#volumes .strokesOn").click()
        count = wait_full_frame(driver, count)
        error = driver.find_element(By.ID, "error").text
        check(frame_data(driver) != before and not error,
              f"turning the strokes off changes the image ({error or 'no error'})")
    finally:
        driver.quit()
    try:
        code = serve.wait(timeout=60)
    except subprocess.TimeoutExpired:
        serve.kill()
        code = None
    check(code == 0, f"the last page closed: every rank ends with exit code 0 ({code})")
    finish("".join(lines))


if __name__ == "__main__":
    main()
