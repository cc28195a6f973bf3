#!/usr/bin/env python3
"""Writes the seed corpus of every fuzz target into fuzz/seeds/<target>/ from the
measured records in data/real, the model and case files in data/spindles and
data/cases, and small hand-made files of each format (valid and subtly broken).
Run from the workspace root: python3 fuzz/make_seeds.py"""
import os, struct, zlib, glob, wave, io

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "fuzz", "seeds")


def put(target, name, data):
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def real_f64(name, n):
    with open(os.path.join(ROOT, "data", "real", name), "rb") as f:
        return list(struct.unpack("<%dd" % n, f.read(8 * n)))


# ---- MAT v5 ----
def el(ty, payload, be=False):
    e = ">" if be else "<"
    v = struct.pack(e + "II", ty, len(payload)) + payload
    return v + b"\0" * (-len(v) % 8)


def small(ty, payload4, be=False):
    e = ">" if be else "<"
    return struct.pack(e + "I", ty | (len(payload4) << 16)) + payload4.ljust(4, b"\0")


def matrix(name, cls, dims, body, be=False, flags=0):
    e = ">" if be else "<"
    p = el(6, struct.pack(e + "II", cls | flags, 0), be)
    p += el(5, b"".join(struct.pack(e + "i", d) for d in dims), be)
    p += el(1, name.encode(), be)
    return el(14, p + body, be)


def doubles(name, x, be=False):
    e = ">" if be else "<"
    return matrix(name, 6, [len(x), 1], el(9, struct.pack(e + "%dd" % len(x), *x), be), be)


def header(be=False):
    h = b"MATLAB 5.0 MAT-file, Platform: seeds".ljust(116) + b"\0" * 8
    return h + (b"\x01\x00MI" if be else b"\x00\x01IM")


def comp(e):
    z = zlib.compress(e, 6)
    return struct.pack("<II", 15, len(z)) + z


def struct_el(name, fields):
    flen = 8
    body = small(5, struct.pack("<i", flen))
    body += el(1, b"".join(f.encode().ljust(flen, b"\0") for f, _ in fields))
    for _, v in fields:
        body += v
    return matrix(name, 2, [1, 1], body)


gs = real_f64("mfpt_inner_race_vload_1.f64", 2048)
bearing = struct_el("bearing", [("sr", doubles("", [48828.0])), ("gs", doubles("", gs)),
                                ("load", doubles("", [0.0])), ("rate", doubles("", [25.0]))])
put("mat", "mfpt-inner-struct-compressed.mat", header() + comp(bearing))
put("mat", "mfpt-inner-struct.mat", header() + bearing)
base = real_f64("mfpt_baseline_1.f64", 512)
put("mat", "cwru-style.mat", header() + doubles("X097_DE_time", base) + doubles("X097RPM", [1797.0]))
put("mat", "big-endian.mat", header(True) + doubles("x", base[:64], True))
ints = struct.pack("<6h", -3, 7, 9, 1000, -1000, 0)
put("mat", "classes.mat", header() + matrix("i", 10, [6, 1], el(3, ints))
    + matrix("s", 7, [1, 2], el(7, struct.pack("<2f", 1.5, -2.25)))
    + matrix("c", 4, [1, 5], el(16, b"hello"))
    + matrix("cl", 1, [1, 2], doubles("", base[:20]) + doubles("", [1.0]))
    + matrix("z", 6, [3, 1], el(9, struct.pack("<3d", 1, 2, 3)) + el(9, struct.pack("<3d", 0, 0, 0)), flags=0x0800)
    + matrix("sp", 5, [2, 2], b"")
    + matrix("u8", 9, [4, 1], el(2, b"\x01\x02\x03\x04"))
    + matrix("small", 6, [1, 1], small(9 - 4, struct.pack("<i", 7))))
put("mat", "nested.mat", header() + comp(struct_el("a", [("b", struct_el("", [("c", doubles("", base[:32]))]))])))
with open(os.path.join(ROOT, "data", "real", "InnerRaceFault_vload_1.mat"), "rb") as f:
    put("mat", "real-head-truncated.mat", f.read(4096))
put("mat", "empty-matrix.mat", header() + el(14, b""))

# ---- NPY ----
def npy(descr, shape, data, version=1):
    h = "{'descr': '%s', 'fortran_order': False, 'shape': %s, }" % (descr, shape)
    pre = 10 if version == 1 else 12
    h += " " * (-(pre + len(h) + 1) % 64) + "\n"
    n = struct.pack("<H", len(h)) if version == 1 else struct.pack("<I", len(h))
    return b"\x93NUMPY" + bytes([version, 0]) + n + h.encode() + data


x = base[:256]
put("npy", "f8.npy", npy("<f8", "(256,)", struct.pack("<256d", *x)))
put("npy", "f8-be-col.npy", npy(">f8", "(256, 1)", struct.pack(">256d", *x), 2))
put("npy", "f4-row.npy", npy("<f4", "(1, 256)", struct.pack("<256f", *x), 3))
put("npy", "i2.npy", npy("<i2", "(256,)", struct.pack("<256h", *[int(v * 1000) for v in x])))
put("npy", "i4-be.npy", npy(">i4", "(256,)", struct.pack(">256i", *[int(v * 1e6) for v in x])))
put("npy", "i8.npy", npy("<i8", "(64,)", struct.pack("<64q", *[int(v * 1e9) for v in x[:64]])))
put("npy", "u2-refused.npy", npy("<u2", "(4,)", b"\0" * 8))
put("npy", "2d-refused.npy", npy("<f8", "(2, 2)", b"\0" * 32))

# ---- CSV ----
put("csv", "one-column.csv", "\n".join("%.6g" % v for v in x[:200]) + "\n")
put("csv", "header-two-columns.csv", "time,accel\n" + "".join("%g,%.6g\n" % (i / 97656, v) for i, v in enumerate(x[:200])))
put("csv", "semicolon-comment.csv", "# logger export\nt;1\n" + "".join("%d;%.4g\n" % (i, v) for i, v in enumerate(x[:50])))
put("csv", "tabs-quoted.tsv", '"t"\t"accel"\n' + "".join('%d\t"%.4g"\n' % (i, v) for i, v in enumerate(x[:50])))
put("csv", "spaces-crlf.txt", "".join("%d %.4e\r\n" % (i, v) for i, v in enumerate(x[:50])))
put("csv", "bad-cell.csv", "1.0\n2.0\nabc\n")

# ---- WAV ----
def pcm(width, nch, frames, rate=8000):
    b = io.BytesIO()
    w = wave.open(b, "wb")
    w.setnchannels(nch)
    w.setsampwidth(width)
    w.setframerate(rate)
    w.writeframes(frames)
    w.close()
    return b.getvalue()


def wavfmt(tag, nch, rate, bits, align, data, ext=False):
    if ext:
        fmt = struct.pack("<HHIIHH", 0xFFFE, nch, rate, rate * align, align, bits)
        sub = struct.pack("<H", tag) + b"\x00\x00\x00\x00\x10\x00\x80\x00\x00\xaa\x00\x38\x9b\x71"
        fmt += struct.pack("<HHI", 22, bits, 0) + sub
    else:
        fmt = struct.pack("<HHIIHH", tag, nch, rate, rate * align, align, bits)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


s16 = struct.pack("<200h", *[int(v * 8000) for v in x[:200]])
put("wav", "pcm16-stereo.wav", pcm(2, 2, s16))
put("wav", "pcm8.wav", pcm(1, 1, bytes(128 + int(v * 40) for v in x[:200])))
put("wav", "pcm24.wav", pcm(3, 1, b"".join(struct.pack("<i", int(v * 2e6))[:3] for v in x[:200])))
put("wav", "pcm32.wav", pcm(4, 1, struct.pack("<200i", *[int(v * 1e8) for v in x[:200]])))
put("wav", "float32.wav", wavfmt(3, 1, 97656, 32, 4, struct.pack("<200f", *x[:200])))
put("wav", "float64-ext.wav", wavfmt(3, 1, 97656, 64, 8, struct.pack("<100d", *x[:100]), ext=True))
put("wav", "pcm16-ext.wav", wavfmt(1, 2, 48000, 16, 4, s16, ext=True))

# ---- f64 with sidecar: JSON, NUL, raw f64 ----
for js in sorted(glob.glob(os.path.join(ROOT, "data", "real", "*.json"))):
    stem = os.path.basename(js)[:-5]
    with open(js, "rb") as f:
        j = f.read()
    put("f64_sidecar", stem, j + b"\0" + struct.pack("<256d", *real_f64(stem + ".f64", 256)))
put("f64_sidecar", "minimal", b'{"fs": 1000, "rpm": 1500, "bearing": {"n_balls": 8, "ball_diameter_mm": 5.97, '
    b'"pitch_diameter_mm": 31.6, "contact_angle_rad": 0.1}}\0' + struct.pack("<4d", 1, 2, 3, 4))
put("f64_sidecar", "no-sidecar", b"\0" + struct.pack("<4d", 1, 2, 3, 4))

# ---- TOML ----
for t, pat in [("model_toml", "spindles/*.toml"), ("case_toml", "cases/*.toml")]:
    for p in sorted(glob.glob(os.path.join(ROOT, "data", pat))):
        with open(p, "rb") as f:
            put(t, os.path.basename(p), f.read())
