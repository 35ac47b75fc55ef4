#!/usr/bin/python3
"""The viewer's WebSocket, spoken by hand (ctest label web; the standard library only, no
browser): a minimal client does the upgrade and frames messages. Against `kdswap serve` on a
Marschner-Lobb volume, host + 2 render ranks:

  - garbage, oversize, wrong-type and out-of-range messages each get an error reply, and the
    server keeps serving (a valid command afterwards works);
  - a second client watches: it receives frames, its commands that change the session are
    refused, `get` is answered; when the first leaves, it controls;
  - a client that stops reading does not stall the session: while it holds its connection
    unread (a 4 KiB receive window), the other client's commands still get their frames, and
    when it reads again it has been sent fewer frames than were rendered, the newest last;
  - SIGINT to mpiexec ends the session within 5 s: the host quits cleanly (its run summary is
    its last line) and no rank is left.
"""
import json
import os
import signal
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, ".."))
sys.path.insert(0, os.path.join(here, "..", "..", "scripts"))
from kdswap_checks import arguments, check, finish, mpiexec  # noqa: E402
from websocket_client import Client, serve_url  # noqa: E402


def start(kdswap, out, extra=()):
    serve = subprocess.Popen(
        mpiexec(3) + [kdswap, "serve", "--port", "0", "--volume", "marschner-lobb:32", "--size",
                  "96x96", "--out", os.path.join(out, "x.png")] + list(extra),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    _, port, token, lines = serve_url(serve, "FAIL ")
    return serve, port, token, lines


def main():
    args = arguments()

    # Native bricks (32³): the slow-reader check below renders 120 frames, and resampling to
    # 256³ on every rank is most of a session's start under the sanitizers.
    serve, port, token, lines = start(args.kdswap, args.out,
                                      ["--exit-when-idle", "--brick-res", "native"])
    a = Client(port, token)
    hello = a.next_json(lambda m: m.get("type") == "hello")
    check(hello["controls"], "the first client controls the session")
    a.next_frame()
    bad = [
        ("not json", "malformed JSON"),
        ('{"id": 1, "cmd": "camera", "azimuth": "left"}', "camera.azimuth"),
        ('{"id": 2, "cmd": "camera", "zoom": -1}', "camera.zoom -1"),
        ('{"id": 3, "cmd": "teleport"}', "cmd 'teleport'"),
        ('{"id": 4, "cmd": "get", "pad": "' + "x" * 70000 + '"}', "at most 65536"),
        ('{"id": 5, "cmd": "save", "file": "../../x.png"}', "plain file name"),
    ]
    for message, needle in bad:
        a.send(message)
        reply = a.next_json(lambda m: "ok" in m)
        check(reply["ok"] is False and needle in reply.get("error", ""),
              f"bad message answered with an error naming '{needle}'")
    a.send('{"id": 9, "cmd": "camera", "azimuth": 20}')
    reply = a.next_json(lambda m: "ok" in m)
    header, image = a.next_frame()
    encoded = image[:4] == b"\x89PNG" or image[:3] == b"\xff\xd8\xff"
    check(reply["ok"] and encoded, "after the bad messages a valid one still renders a frame")

    # The watcher offers a 4 KiB receive window, so that its unread frames back up in the
    # server's queue at once instead of in the loopback buffers.
    b = Client(port, token, receive_buffer=4096)
    hello = b.next_json(lambda m: m.get("type") == "hello")
    check(not hello["controls"], "a second client watches")
    b.next_frame()
    b.send('{"id": 20, "cmd": "camera", "azimuth": 5}')
    reply = b.next_json(lambda m: "ok" in m)
    check(reply["ok"] is False and "another tab controls" in reply["error"],
          "the watcher's camera move is refused")
    b.send('{"id": 21, "cmd": "get"}')
    check(b.next_json(lambda m: "ok" in m)["ok"], "the watcher's get is answered")

    # B stops reading; A keeps driving full frames at 384x384 (PNGs of 40-60 KB: 120 of them
    # are far more than B's window and the server's socket buffer, which Linux lets grow to
    # 4 MiB here, hold; 40 fitted): A's frames keep coming, and the server keeps only B's
    # newest frame queued, dropping the ones B could not take.
    a.send('{"id": 99, "cmd": "set", "scene": {"image": {"size": [384, 384]}}}')
    a.next_json(lambda m: m.get("id") == 99)
    frames = 120
    shown, last = 0, None
    start_time = time.time()
    for k in range(frames):
        a.send(json.dumps({"id": 100 + k, "cmd": "camera", "azimuth": 3}))
        a.send(json.dumps({"id": 200 + k, "cmd": "render"}))
        last, _ = a.next_frame(lambda h: not h.get("lod"))
        shown += 1
    check(shown == frames, f"a client that stops reading does not stall the other "
                           f"({shown} frames in {time.time() - start_time:.1f} s)")
    # B reads again: it receives the newest frame, and fewer frames than were rendered.
    received, newest = 0, None
    while True:
        header, image = b.next_frame()
        received += 1
        if header["frame"] == last["frame"]:
            newest = header
            break
    check(image[:4] == b"\x89PNG" and len(image) > 20000,
          f"the slow client's last frame is a whole PNG ({len(image)} bytes)")
    check(newest is not None and received < frames,
          f"the slow client's queue dropped frames: it received {received} of the {frames} "
          f"frames rendered while it did not read, the newest (frame {last['frame']}) last")
    a.close()
    hello = b.next_json(lambda m: m.get("type") == "hello")
    check(hello["controls"], "when the controller leaves, the watcher controls")
    b.close()
    try:
        code = serve.wait(timeout=60)
    except subprocess.TimeoutExpired:
        serve.kill()
        code = None
    check(code == 0, f"--exit-when-idle: the last client left, every rank exits 0 ({code})")

    # Ctrl-C: SIGINT to mpiexec.
    serve, port, token, lines = start(args.kdswap, args.out, ["--brick-res", "native"])
    c = Client(port, token)
    c.next_frame()
    t = time.time()
    serve.send_signal(signal.SIGINT)
    try:
        serve.wait(timeout=10)
    except subprocess.TimeoutExpired:
        serve.kill()
    elapsed = time.time() - t
    time.sleep(0.5)
    summary = any("frames, median total" in line for line in lines)
    left = subprocess.run(["pgrep", "-f", f"kdswap serve --port 0 .*{args.out}"],
                          capture_output=True, text=True).stdout.strip()
    check(elapsed < 5 and summary and not left,
          f"SIGINT ends the session in {elapsed:.1f} s: the host's summary "
          f"{'printed' if summary else 'missing'}, {'no rank' if not left else 'ranks'} left")
    finish("".join(lines))


if __name__ == "__main__":
    main()
