"""A raw socket client for the console: HTTP requests framed by hand (Content-Length, chunked, or
both, as an attacker would send them) and WebSocket handshakes, from any loopback address."""

from __future__ import annotations

import base64
import os
import socket
import struct
from dataclasses import dataclass
from urllib.parse import urlsplit


@dataclass(frozen=True)
class Response:
    status: int
    headers: dict[str, str]
    body: bytes


def address(base: str) -> tuple[str, int]:
    parts = urlsplit(base)
    return parts.hostname, parts.port


def connect(base: str, *, source: str | None = None, timeout_s: float = 10.0) -> socket.socket:
    """A TCP connection to the console, from ``source`` (e.g. 127.0.0.7: another 'client')."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.settimeout(timeout_s)
    if source is not None:
        sock.bind((source, 0))
    sock.connect(address(base))
    return sock


def _read_head(sock: socket.socket) -> tuple[int, dict[str, str], bytes]:
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(65536)
        if not chunk:
            raise ConnectionError(f"closed before a response: {data!r}")
        data += chunk
    head, rest = data.split(b"\r\n\r\n", 1)
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split()[1])
    headers = {}
    for line in lines[1:]:
        key, _, value = line.partition(":")
        headers[key.strip().lower()] = value.strip()
    return status, headers, rest


def request(base: str, head: str, body: bytes = b"", *, source: str | None = None) -> Response:
    """Send ``head`` (request line and headers, without the blank line) and ``body`` as they are,
    then read one response. A server that refuses mid-body may reset the connection after its
    answer: what was read by then is the answer."""
    host, port = address(base)
    sock = connect(base, source=source)
    try:
        raw = head.replace("{host}", f"{host}:{port}").rstrip("\r\n").replace("\n", "\r\n")
        try:
            sock.sendall(raw.encode("latin-1") + b"\r\n\r\n" + body)
        except (BrokenPipeError, ConnectionResetError):
            pass   # it answered (and closed) before taking the whole body
        status, headers, rest = _read_head(sock)
        length = int(headers.get("content-length", "0"))
        while len(rest) < length:
            try:
                chunk = sock.recv(65536)
            except ConnectionResetError:
                break
            if not chunk:
                break
            rest += chunk
        return Response(status, headers, rest[:length])
    finally:
        sock.close()


def chunked(body: bytes, size: int = 4096) -> bytes:
    """``body`` in HTTP/1.1 chunked framing."""
    parts = [f"{len(body[i:i + size]):x}\r\n".encode() + body[i:i + size] + b"\r\n"
             for i in range(0, len(body), size)]
    return b"".join(parts) + b"0\r\n\r\n"


@dataclass
class WebSocketClient:
    """One raw WebSocket: the handshake's status, then the server's frames (unmasked)."""

    sock: socket.socket
    status: int
    buffer: bytes = b""

    def frame(self) -> tuple[int, bytes]:
        """(opcode, payload) of the next frame."""
        def need(n: int) -> bytes:
            while len(self.buffer) < n:
                chunk = self.sock.recv(65536)
                if not chunk:
                    raise ConnectionError("the WebSocket closed without a close frame")
                self.buffer += chunk
            out, self.buffer = self.buffer[:n], self.buffer[n:]
            return out

        first, second = need(2)
        length = second & 0x7F
        if length == 126:
            length = struct.unpack("!H", need(2))[0]
        elif length == 127:
            length = struct.unpack("!Q", need(8))[0]
        return first & 0x0F, need(length)

    def close_code(self) -> tuple[int, str] | None:
        """The close frame's (code, reason) if the first frame is one, else None (it was data)."""
        opcode, payload = self.frame()
        if opcode != 0x8:
            return None
        code = struct.unpack("!H", payload[:2])[0] if len(payload) >= 2 else 1005
        return code, payload[2:].decode("utf-8", "replace")

    def send_text(self, text: str) -> None:
        """One masked text frame (a client must mask what it sends)."""
        payload = text.encode()
        mask = os.urandom(4)
        assert len(payload) < 126
        self.sock.sendall(bytes([0x81, 0x80 | len(payload)]) + mask +
                          bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def close(self) -> None:
        self.sock.close()


def websocket(base: str, *, origin: str | None = None, source: str | None = None,
              cookie: str | None = None) -> WebSocketClient:
    host, port = address(base)
    sock = connect(base, source=source)
    key = base64.b64encode(os.urandom(16)).decode()
    lines = [f"GET /ws HTTP/1.1", f"Host: {host}:{port}", "Upgrade: websocket",
             "Connection: Upgrade", f"Sec-WebSocket-Key: {key}", "Sec-WebSocket-Version: 13"]
    if origin is not None:
        lines.append(f"Origin: {origin}")
    if cookie is not None:
        lines.append(f"Cookie: {cookie}")
    sock.sendall(("\r\n".join(lines) + "\r\n\r\n").encode("latin-1"))
    status, _, rest = _read_head(sock)
    return WebSocketClient(sock, status, rest)
