"""A WebSocket client of the standard library, for `kdswap serve`'s /ws (tests/web/ and the
viewer soak): the upgrade with the session's token, masked text frames out, text and binary
frames in, and an abrupt drop (a TCP reset) for clients that vanish."""
import base64
import json
import os
import re
import socket
import struct
import sys
import threading


class Client:
    """One connection to /ws?token=TOKEN on 127.0.0.1:PORT."""

    def __init__(self, port, token, timeout=60, receive_buffer=None):
        """`receive_buffer`: the socket's SO_RCVBUF in bytes, set before it connects (so the
        window it offers stays that small): a client that reads slowly fills it at once."""
        self.s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if receive_buffer:
            self.s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
        self.s.settimeout(timeout)
        self.s.connect(("127.0.0.1", port))
        key = base64.b64encode(os.urandom(16)).decode()
        self.s.sendall((f"GET /ws?token={token} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
                        "Upgrade: websocket\r\nConnection: Upgrade\r\n"
                        f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
        self.buffer = b""
        while b"\r\n\r\n" not in self.buffer:
            chunk = self.s.recv(4096)
            if not chunk:
                raise EOFError("the server closed the connection during the upgrade")
            self.buffer += chunk
        head, self.buffer = self.buffer.split(b"\r\n\r\n", 1)
        if b" 101 " not in head.split(b"\r\n")[0]:
            raise RuntimeError("upgrade refused: " + head.decode(errors="replace"))

    @staticmethod
    def frame(data):
        """A masked text frame carrying `data` (str or bytes)."""
        data = data.encode() if isinstance(data, str) else data
        mask = os.urandom(4)
        n = len(data)
        header = bytes([0x81])
        if n < 126:
            header += bytes([0x80 | n])
        elif n < 65536:
            header += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            header += bytes([0x80 | 127]) + struct.pack(">Q", n)
        return header + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data))

    def send(self, text):
        self.s.sendall(self.frame(text))

    def _read(self, n):
        while len(self.buffer) < n:
            chunk = self.s.recv(65536)
            if not chunk:
                raise EOFError("the server closed the connection")
            self.buffer += chunk
        out, self.buffer = self.buffer[:n], self.buffer[n:]
        return out

    def _frame(self):
        """(fin, opcode, payload) of the next WebSocket frame on the wire."""
        b0, b1 = self._read(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack(">H", self._read(2))[0]
        elif n == 127:
            n = struct.unpack(">Q", self._read(8))[0]
        return bool(b0 & 0x80), b0 & 0x0F, self._read(n)

    def receive(self):
        """(opcode, payload) of the next message: a message the server sent in fragments (a
        first frame, then continuation frames of opcode 0 up to the one with FIN set) is
        returned whole."""
        fin, op, payload = self._frame()
        while not fin:
            fin, more, part = self._frame()
            if more != 0:
                raise RuntimeError(f"WebSocket: opcode {more} inside a fragmented message")
            payload += part
        return op, payload

    def next_json(self, want=lambda m: True):
        """The next text message matching `want` (frames and others skipped)."""
        while True:
            op, payload = self.receive()
            if op == 1:
                m = json.loads(payload)
                if want(m):
                    return m

    def next_frame(self, want=lambda header: True):
        """The next frame's header matching `want`, once its image has arrived: (header, image)."""
        header = None
        while True:
            op, payload = self.receive()
            if op == 1:
                m = json.loads(payload)
                if m.get("type") == "frame":
                    header = m
            elif op == 2 and header:
                if want(header):
                    return header, payload
                header = None

    def close(self):
        self.s.close()

    def drop(self):
        """Ends the connection with a TCP reset: no close frame, no FIN, unsent data lost."""
        self.s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        self.s.close()


def serve_url(session, who):
    """Reads `kdswap serve`'s output (a Popen with text stdout) up to the line of its URL:
    (url, port, token, lines), where `lines` keeps collecting the rest of the output in the
    background. Without such a line, exits naming `who` with the output read."""
    lines = []
    for line in session.stdout:
        lines.append(line)
        m = re.match(r"^http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32})$", line.strip())
        if m:
            threading.Thread(target=lambda: lines.extend(session.stdout), daemon=True).start()
            return m.group(0), int(m.group(1)), m.group(2), lines
    sys.exit(f"{who}: kdswap serve printed no URL:\n" + "".join(lines))
