#!/usr/bin/env python3
"""Writes the terrain examples' textures, procedurally, with the standard library only:
- examples/terrain-ramp.png: the seed's terrain texture, a 256x1 colour ramp by normalised
  height (deep water, shallows, sand, grass, forest, rock, snow);
- examples/terrain-{sand,grass,rock,snow}.png: 64x64 tileable layer textures (a base colour
  with value noise on a 8x8 periodic lattice, so they tile);
- examples/terrain-detail.png: a 64x64 tileable mid-grey detail texture.
Run once; the outputs are committed."""
import math
import random
import struct
import zlib


def png(path, w, h, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    data += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    open(path, "wb").write(data)


STOPS = [(0.00, (20, 40, 110)), (0.18, (40, 90, 160)), (0.22, (210, 195, 140)), (0.28, (90, 150, 60)),
         (0.55, (40, 95, 40)), (0.72, (110, 100, 90)), (0.85, (150, 145, 140)), (0.92, (245, 245, 250)), (1.00, (255, 255, 255))]


def ramp(t):
    for (a, ca), (b, cb) in zip(STOPS, STOPS[1:]):
        if t <= b:
            f = (t - a) / (b - a)
            return tuple(round(x + (y - x) * f) for x, y in zip(ca, cb))
    return STOPS[-1][1]


png("examples/terrain-ramp.png", 256, 1, [[c for i in range(256) for c in ramp(i / 255)]])


def tile(seed, base, amp, size=64, cells=8):
    rnd = random.Random(seed)
    lattice = [[rnd.random() for _ in range(cells)] for _ in range(cells)]
    def v(x, y):
        gx, gy = x * cells / size, y * cells / size
        i, j = int(gx), int(gy)
        fx, fy = gx - i, gy - j
        fx, fy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)
        g = lambda a, b: lattice[b % cells][a % cells]
        return (g(i, j) * (1 - fx) + g(i + 1, j) * fx) * (1 - fy) + (g(i, j + 1) * (1 - fx) + g(i + 1, j + 1) * fx) * fy
    rows = []
    for y in range(size):
        row = []
        for x in range(size):
            n = v(x, y) - 0.5 + 0.5 * (v(3 * x % size, 3 * y % size) - 0.5)
            row += [max(0, min(255, round(c + amp * n))) for c in base]
        rows.append(row)
    return rows


for name, seed, base, amp in [("sand", 1, (200, 180, 130), 50), ("grass", 2, (70, 120, 45), 70), ("rock", 3, (115, 108, 100), 90), ("snow", 4, (235, 238, 245), 25)]:
    png(f"examples/terrain-{name}.png", 64, 64, tile(seed, base, amp))
png("examples/terrain-detail.png", 64, 64, tile(5, (128, 128, 128), 60))
print("wrote examples/terrain-ramp.png, terrain-{sand,grass,rock,snow}.png, terrain-detail.png")
