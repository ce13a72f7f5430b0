#!/usr/bin/env python3
"""Writes scenes/sky.hdr, the showcase's environment: a 256x128 equirectangular Radiance HDR
(RGBE, uncompressed scanlines) of a blue sky fading to a pale horizon, a warm sun 35 degrees up
and a grey-brown ground. +Y is the top row; the image's centre looks towards -Z, as raio reads it.

    python3 scenes/make_sky.py
"""
import math
import os
import struct

W, H = 256, 128
SUN = (math.radians(40.0), math.radians(35.0))  # azimuth from -Z towards +X, elevation
SUN_RADIUS = math.radians(4.0)


def radiance(u, v):
    phi = 2.0 * math.pi * (u - 0.5)
    theta = math.pi * v
    d = (math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi))
    sun = (math.cos(SUN[1]) * math.sin(SUN[0]), math.sin(SUN[1]), -math.cos(SUN[1]) * math.cos(SUN[0]))
    if math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(d, sun))))) < SUN_RADIUS:
        return (18.0, 16.0, 12.0)
    if d[1] < 0.0:
        return (0.25, 0.22, 0.18)
    t = d[1] ** 0.5
    horizon, zenith = (0.95, 0.97, 1.0), (0.25, 0.45, 0.9)
    return tuple(h + (z - h) * t for h, z in zip(horizon, zenith))


def rgbe(c):
    m = max(c)
    if m < 1e-32:
        return bytes(4)
    mantissa, exponent = math.frexp(m)
    scale = mantissa * 256.0 / m
    return bytes([int(c[0] * scale), int(c[1] * scale), int(c[2] * scale), exponent + 128])


def main():
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sky.hdr")
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(f"-Y {H} +X {W}\n".encode())
        for y in range(H):
            for x in range(W):
                f.write(rgbe(radiance((x + 0.5) / W, (y + 0.5) / H)))
    print(path)


if __name__ == "__main__":
    main()
