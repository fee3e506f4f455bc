"""A browser's side of Meshcat for tests: a WebSocket client that sends what Meshcat's page sends.

Meshcat's page sends each control's change as a msgpack map on its WebSocket; Drake's
``Meshcat`` applies it (``GetSliderValue`` reads it) from its own thread, so a test waits
until the value is seen.
"""

import base64
import os
import socket
import struct
import time
import urllib.parse

import msgpack


class MeshcatBrowser:
    """One WebSocket connection to a Meshcat server, as a page opened at ``web_url`` holds."""

    def __init__(self, web_url, timeout=10.0):
        url = urllib.parse.urlparse(web_url)
        self._socket = socket.create_connection((url.hostname, url.port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        request = (
            f"GET / HTTP/1.1\r\nHost: {url.hostname}:{url.port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
        )
        self._socket.sendall(request.encode())
        response = b""
        while b"\r\n\r\n" not in response:
            response += self._socket.recv(4096)
        if b" 101 " not in response.split(b"\r\n", 1)[0]:
            raise ConnectionError(response.split(b"\r\n", 1)[0].decode())

    def send(self, message):
        """Send ``message`` (a dict) as the page does: msgpack in one masked binary frame."""
        payload = msgpack.packb(message)
        mask = os.urandom(4)
        header = bytes([0x82])  # FIN, binary
        size = len(payload)
        if size < 126:
            header += bytes([0x80 | size])
        elif size < 2**16:
            header += bytes([0x80 | 126]) + struct.pack(">H", size)
        else:
            header += bytes([0x80 | 127]) + struct.pack(">Q", size)
        masked = bytes(byte ^ mask[i % 4] for i, byte in enumerate(payload))
        self._socket.sendall(header + mask + masked)

    def set_slider(self, name, value):
        """Move the slider ``name`` to ``value``, as a person dragging it does."""
        self.send({"type": "slider", "name": name, "value": float(value)})

    def move_gamepad(self, axes, buttons=()):
        """Report a gamepad's sticks ``axes`` (each in [-1, 1]) and ``buttons``, as the page does."""
        self.send({"type": "gamepad", "name": "", "gamepad": {
            "index": 0, "button_values": [float(b) for b in buttons], "axes": [float(a) for a in axes]}})

    def close(self):
        self._socket.close()


def wait_until(condition, timeout=10.0):
    """Poll ``condition()`` until it is true (True) or ``timeout`` s pass (False)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.01)
    return False
