#!/usr/bin/env python3
"""Regenerates the small procedural assets of the shipped scenes (standard library only):
meshes/vase.ply (surface of revolution), meshes/torus_knot.obj (a sculpture) and
textures/poster.png (a colourful print). Units: metres. Run from this folder."""
import math
import struct
import zlib


def vase_ply(path):
    # Profile radius r(h) for h in [0, 0.45] m; closed bottom, open top.
    rings, segs = 40, 64
    verts, faces = [], []
    for j in range(rings + 1):
        h = 0.45 * j / rings
        r = 0.07 + 0.05 * math.sin(math.pi * h / 0.45 * 1.3) + 0.02 * math.cos(6.0 * h / 0.45)
        for i in range(segs):
            a = 2 * math.pi * i / segs
            verts.append((r * math.cos(a), -h, r * math.sin(a)))  # y is down: the vase rises to -y
    for j in range(rings):
        for i in range(segs):
            a, b = j * segs + i, j * segs + (i + 1) % segs
            faces.append((a, b, b + segs, a + segs))
    centre = len(verts)
    verts.append((0.0, 0.0, 0.0))
    for i in range(segs):
        faces.append((centre, (i + 1) % segs, i))
    with open(path, "w") as f:
        f.write("ply\nformat ascii 1.0\ncomment AIR procedural vase, metres, y down\n")
        f.write(f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n")
        f.write(f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
        for v in verts:
            f.write("%.5f %.5f %.5f\n" % v)
        for fc in faces:
            f.write(f"{len(fc)} " + " ".join(map(str, fc)) + "\n")


def torus_knot_obj(path, p=2, q=3, R=0.18, r=0.06, tube=0.035, n=160, m=14):
    def centre(t):
        phi = q * t
        return ((R + r * math.cos(phi)) * math.cos(p * t), -r * math.sin(phi) * 1.0,
                (R + r * math.cos(phi)) * math.sin(p * t))

    verts = []
    for i in range(n):
        t = 2 * math.pi * i / n
        c0, c1 = centre(t), centre(t + 1e-3)
        tan = [c1[k] - c0[k] for k in range(3)]
        ln = math.sqrt(sum(x * x for x in tan))
        tan = [x / ln for x in tan]
        up = (0.0, 1.0, 0.0)
        nrm = [tan[1] * up[2] - tan[2] * up[1], tan[2] * up[0] - tan[0] * up[2],
               tan[0] * up[1] - tan[1] * up[0]]
        ln = math.sqrt(sum(x * x for x in nrm))
        nrm = [x / ln for x in nrm]
        bin_ = [tan[1] * nrm[2] - tan[2] * nrm[1], tan[2] * nrm[0] - tan[0] * nrm[2],
                tan[0] * nrm[1] - tan[1] * nrm[0]]
        for j in range(m):
            a = 2 * math.pi * j / m
            verts.append(tuple(c0[k] + tube * (math.cos(a) * nrm[k] + math.sin(a) * bin_[k])
                               for k in range(3)))
    with open(path, "w") as f:
        f.write("# AIR procedural (2,3) torus knot sculpture, metres\n")
        for v in verts:
            f.write("v %.5f %.5f %.5f\n" % v)
        for i in range(n):
            for j in range(m):
                a = i * m + j
                b = i * m + (j + 1) % m
                c = ((i + 1) % n) * m + (j + 1) % m
                d = ((i + 1) % n) * m + j
                f.write(f"f {a + 1} {b + 1} {c + 1} {d + 1}\n")


def poster_png(path, w=256, h=176):
    rows = []
    for y in range(h):
        row = bytearray([0])
        for x in range(w):
            u, v = x / w, y / h
            r = int(255 * (0.5 + 0.5 * math.sin(6.0 * u + 1.0)))
            g = int(255 * (0.5 + 0.5 * math.sin(5.0 * v + 2.0 * u)))
            b = int(255 * (0.5 + 0.5 * math.cos(4.0 * (u - v))))
            if (u - 0.65) ** 2 + (v - 0.45) ** 2 < 0.04:  # a sun
                r, g, b = 250, 220, 60
            if v > 0.8 - 0.1 * math.sin(8 * u):  # hills
                r, g, b = 40, 120 + int(60 * u), 50
            row += bytes((r, g, b))
        rows.append(bytes(row))
    raw = zlib.compress(b"".join(rows), 9)

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", raw))
        f.write(chunk(b"IEND", b""))


if __name__ == "__main__":
    vase_ply("meshes/vase.ply")
    torus_knot_obj("meshes/torus_knot.obj")
    poster_png("textures/poster.png")
