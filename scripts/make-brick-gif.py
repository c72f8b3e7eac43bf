#!/usr/bin/env python3
"""Writes examples/brick.gif, the seed's example texture name, as a procedural brick wall
(128x128, 8 courses, half-brick offset). Run once; the output is committed. Needs Pillow."""
import random
from PIL import Image

W = H = 128
rows, bricks = 8, 4
bh, bw = H // rows, W // bricks
img = Image.new("RGB", (W, H))
px = img.load()
random.seed(7)
shade = {}
for y in range(H):
    r = y // bh
    off = (bw // 2) if r % 2 else 0
    for x in range(W):
        b = ((x + off) // bw, r)
        if b not in shade:
            shade[b] = random.randint(-18, 18)
        mortar = (y % bh) < 2 or ((x + off) % bw) < 2
        if mortar:
            c = (200, 196, 188)
        else:
            s = shade[b] + random.randint(-6, 6)
            c = (150 + s, 62 + s // 2, 48 + s // 3)
        px[x, y] = c
# A mark in the top-left corner makes the orientation visible (flip_y).
for y in range(4, 14):
    for x in range(4, 14):
        px[x, y] = (250, 220, 40)
img.save("examples/brick.gif")
