#!/usr/bin/python3
"""The desktop window of `kdswap render --window` (ctest label window), under Xvfb: Debian's
virtual X server, with xdotool for the mouse and keys and xwd (x11-apps) for the screenshots,
which are read here from the X server, not from kdswap. A session on a Marschner-Lobb volume,
host + 2 render ranks:

  - the window opens at the image's size and its screenshot equals a batch `render` of the same
    parameters (>= 50 dB: the window shows the frame's 8-bit pixels as the PNG holds them);
  - a drag changes the picture, and once it is let go the full frame is shown;
  - s saves the frame shown: the file equals the window's screenshot (>= 50 dB);
  - q ends every rank with exit code 0;
  - without DISPLAY, one line says so and every rank exits 1.
"""
import os
import re
import struct
import subprocess
import sys
import time
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from kdswap_checks import arguments, check, finish, mpiexec, psnr  # noqa: E402

VOLUME = ["--volume", "marschner-lobb:40", "--size", "200x160", "--shading", "phong"]
def start_xvfb():
    """Xvfb on a display number it picks itself (-displayfd): (process, ":N")."""
    read, write = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "800x600x24",
                             "-nolisten", "tcp"], pass_fds=[write],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    number = b""
    deadline = time.time() + 30
    while not number.endswith(b"\n") and time.time() < deadline:
        chunk = os.read(read, 16)
        if not chunk:
            break
        number += chunk
    os.close(read)
    if not number.strip():
        xvfb.kill()
        sys.exit("test_window: Xvfb did not start")
    return xvfb, ":" + number.decode().strip()


def screenshot(display, window, path):
    """The window's pixels (xwd, a ZPixmap of 24 or 32 bits a pixel) written as an RGB PNG."""
    xwd = subprocess.run(["xwd", "-silent", "-id", window], env=dict(os.environ, DISPLAY=display),
                         capture_output=True, check=True).stdout
    fields = struct.unpack(">25I", xwd[:100])
    header_size, width, height = fields[0], fields[4], fields[5]
    byte_order, bits_per_pixel, bytes_per_line = fields[7], fields[11], fields[12]
    red_mask, green_mask, blue_mask, ncolors = fields[14], fields[15], fields[16], fields[19]
    if bits_per_pixel not in (24, 32):
        sys.exit(f"test_window: xwd gave {bits_per_pixel} bits a pixel, expected 24 or 32")
    data = xwd[header_size + 12 * ncolors:]
    step = bits_per_pixel // 8

    def shift(mask):
        return (mask & -mask).bit_length() - 1

    shifts = [shift(m) for m in (red_mask, green_mask, blue_mask)]
    rows = []
    for y in range(height):
        row = bytearray(b"\0")  # PNG filter: none
        line = data[y * bytes_per_line:(y + 1) * bytes_per_line]
        for x in range(width):
            v = int.from_bytes(line[x * step:(x + 1) * step], "little" if byte_order == 0 else "big")
            row += bytes((v >> s) & 0xFF for s in shifts)
        rows.append(bytes(row))

    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(b"".join(rows))))
        f.write(chunk(b"IEND", b""))
    return width, height


class Session:
    """`kdswap render --window` with its output collected on a thread of lines."""

    def __init__(self, kdswap, display, out):
        import threading
        self.lines = []
        self.proc = subprocess.Popen(mpiexec(3) + [kdswap, "render"] + VOLUME +
                                     ["--window", "--out", out],
                                     env=dict(os.environ, DISPLAY=display),
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line.rstrip("\n"))

    def wait_for(self, pattern, after=0, timeout=120):
        """The index of the first line from `after` on that matches, or -1 after `timeout` s."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            for i in range(after, len(self.lines)):
                if re.search(pattern, self.lines[i]):
                    return i
            if self.proc.poll() is not None and not self.reader.is_alive():
                return -1
            time.sleep(0.1)
        return -1


def main():
    args = arguments()

    # Without a display: one line, every rank exits 1, at once.
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    start = time.time()
    r = subprocess.run(mpiexec(3) + [args.kdswap, "render"] + VOLUME + ["--window", "--out",
                       os.path.join(args.out, "none.png")], env=env, capture_output=True,
                       text=True, timeout=120)
    errors = [line for line in (r.stdout + r.stderr).splitlines() if "error:" in line]
    check(r.returncode != 0 and len(errors) == 1 and "DISPLAY is not set" in errors[0]
          and time.time() - start < 30 and not os.path.exists(os.path.join(args.out, "none.png")),
          f"without DISPLAY: one line naming it ({errors}), exit {r.returncode}")

    batch = os.path.join(args.out, "batch.png")
    r = subprocess.run(mpiexec(3) + [args.kdswap, "render"] + VOLUME + ["--quiet", "--out", batch],
                       capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        sys.exit(f"test_window: the batch render failed:\n{r.stdout}{r.stderr}")

    xvfb, display = start_xvfb()
    xenv = dict(os.environ, DISPLAY=display)
    session = None
    try:
        session = Session(args.kdswap, display, os.path.join(args.out, "window.png"))
        first = session.wait_for(r"frame 0 ")
        found = []
        if first >= 0:
            try:
                found = subprocess.run(["xdotool", "search", "--sync", "--name", "kdswap"],
                                       env=xenv, capture_output=True, text=True,
                                       timeout=60).stdout.split()
            except subprocess.TimeoutExpired:
                pass  # no window: the check below fails
        if not check(first >= 0 and bool(found), "the window opens and shows a first frame"):
            # Nothing else can be checked; the failure must still fail the test (finish()).
            raise SystemExit("test_window: FAIL: no window or no first frame\n" +
                             "\n".join(session.lines[-30:]))
        window = found[0]
        time.sleep(0.5)
        shot0 = os.path.join(args.out, "shot0.png")
        size = screenshot(display, window, shot0)
        check(size == (200, 160), f"the window has the image's size: {size}")
        value = psnr(args.kdswap, shot0, batch)
        check(value >= 50.0, f"the window's screenshot equals the batch render: {value} dB >= 50")

        # A drag: mouse down, moves, up; previews, then the full frame once let go.
        before = len(session.lines)
        # 160 pixels to the right: 64 degrees of azimuth.
        xdo = ["xdotool", "mousemove", "--window", window, "20", "80", "mousedown", "1"]
        for k in range(1, 41):
            xdo += ["sleep", "0.05", "mousemove", "--window", window, str(20 + 4 * k), "80"]
        xdo += ["mouseup", "1"]
        drag = subprocess.Popen(xdo, env=xenv)
        titles = []  # the window's title says which frames are previews
        while drag.poll() is None:
            titles.append(subprocess.run(["xdotool", "getwindowname", window], env=xenv,
                                         capture_output=True, text=True).stdout.strip())
            time.sleep(0.05)
        # After the release, a frame that is not a preview: the line of a full-size frame.
        done = session.wait_for(r"frame \d+ ", after=before)
        time.sleep(1.0)
        deadline = time.time() + 60
        last = len(session.lines)
        while time.time() < deadline:  # until no frame has come for 1.5 s: at rest
            time.sleep(1.5)
            if len(session.lines) == last:
                break
            last = len(session.lines)
        shot1 = os.path.join(args.out, "shot1.png")
        screenshot(display, window, shot1)
        value = psnr(args.kdswap, shot1, shot0)
        # The same picture compares as inf dB; 64 degrees round measured 17 dB.
        check(done >= 0 and value < 30.0, f"a drag changes the picture: {value} dB from the first")
        title = subprocess.run(["xdotool", "getwindowname", window], env=xenv,
                               capture_output=True, text=True).stdout.strip()
        previews = sorted({t for t in titles if "(preview)" in t})
        check(bool(previews) and "(preview)" not in title,
              f"previews while dragging ({len(previews)} titles, e.g. {previews[:1]}), "
              f"the full frame after: '{title}'")

        # s saves the frame shown (the view at rest): the file equals the screenshot.
        before = len(session.lines)
        subprocess.run(["xdotool", "key", "--window", window, "s"], env=xenv, check=True)
        saved = session.wait_for(r"saved (\S+)", after=before, timeout=60)
        path = os.path.join(args.out, "window_0000.png")
        check(saved >= 0 and os.path.exists(path), f"s saves {path}")
        if saved >= 0 and os.path.exists(path):
            value = psnr(args.kdswap, path, shot1)
            check(value >= 50.0, f"the saved frame equals the window's screenshot: {value} dB")

        # kdswap may close the window on the key press, before xdotool sends the release
        # (BadWindow from xdotool then): its exit code below is what counts.
        subprocess.run(["xdotool", "key", "--window", window, "q"], env=xenv,
                       capture_output=True)
        try:
            code = session.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            code = None
        check(code == 0, f"q ends every rank with exit code 0 (got {code})")
    finally:
        if session and session.proc.poll() is None:
            session.proc.kill()
        xvfb.kill()
        xvfb.wait()
    finish("\n".join(session.lines[-30:]) if session else "")


if __name__ == "__main__":
    main()
