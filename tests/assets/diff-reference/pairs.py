"""The image pairs the diff metrics are checked on, made with integer arithmetic only so that
tests/diff_reference.rs makes the same bytes (it checks their FNV-1a hashes against
reference.json). Each pair is (expected, actual), 128x96 RGB, uint8, rows from the top."""
import numpy as np

W, H = 128, 96


def tri(t):
    """A triangle wave of period 512 and range 0..256."""
    return np.abs((t % 512) - 256)


def base():
    y, x = np.mgrid[0:H, 0:W].astype(np.int64)
    img = np.zeros((H, W, 3), np.int64)
    for c in range(3):
        img[:, :, c] = (tri(x * 5 + 40 * c) + tri(y * 7 + 3 * x + 60 * c)) // 2
    return np.clip(img, 0, 255).astype(np.uint8)


def lcg_bytes(n, seed):
    out = np.empty(n, np.int64)
    s = seed
    for i in range(n):
        s = (s * 1664525 + 1013904223) & 0xFFFFFFFF
        out[i] = s >> 24
    return out


def noisy(img, seed, amplitude):
    n = lcg_bytes(img.size, seed).reshape(img.shape)
    return np.clip(img.astype(np.int64) + n % (2 * amplitude + 1) - amplitude, 0, 255).astype(np.uint8)


def box_blur(img):
    """3x3 box, edges clamped, (sum + 4) // 9."""
    p = np.pad(img.astype(np.int64), ((1, 1), (1, 1), (0, 0)), mode="edge")
    s = sum(p[dy:dy + H, dx:dx + W] for dy in range(3) for dx in range(3))
    return ((s + 4) // 9).astype(np.uint8)


def shifted(img, dx):
    """Content moved right by dx, the left edge column repeated."""
    xs = np.clip(np.arange(W) - dx, 0, W - 1)
    return img[:, xs]


def square(img, x0, y0, side):
    out = img.copy()
    out[y0:y0 + side, x0:x0 + side] = 255
    return out


def pairs():
    b = base()
    return {
        "identical": (b, b.copy()),
        "noise": (b, noisy(b, 12345, 20)),
        "blur": (b, box_blur(box_blur(b))),
        "shift": (b, shifted(b, 2)),
        "square": (b, square(b, 60, 30, 20)),
        "brighter": (b, np.clip(b.astype(np.int64) + 10, 0, 255).astype(np.uint8)),
    }


def fnv1a(img):
    h = 0x811C9DC5
    for byte in img.tobytes():
        h = ((h ^ byte) * 0x01000193) & 0xFFFFFFFF
    return h
