#!/usr/bin/env python3
"""Writes pattern.png, the 64 x 64 RGBA test image the KTX2 test files are encoded from:
smooth gradients, a red disc, a checkerboard band with hard edges and an alpha ramp on the
right quarter. Deterministic; only the standard library."""

import struct
import zlib
from pathlib import Path

W = H = 64


def texel(x, y):
    r, g, b = (x * 4) % 256, (y * 4) % 256, ((x + y) * 2) % 256
    if (x - 40) ** 2 + (y - 24) ** 2 < 12**2:
        r, g, b = 250, 40, 30
    if y > 44 and (x // 8 + y // 8) % 2 == 0:
        r, g, b = 255, 255, 255
    a = 255 if x < 48 else 255 - (x - 48) * 12
    return bytes((r, g, b, a))


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


rows = b"".join(b"\x00" + b"".join(texel(x, y) for x in range(W)) for y in range(H))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, 6, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
(Path(__file__).parent / "pattern.png").write_bytes(png)
