#!/usr/bin/env python3
"""Writes the fuzzers' seed corpora (stdlib only).

make_seed_corpus.py OUT_DIR [DATA_DIR ...]

Every fragment model (.vtp, ASCII, the encoding of shared/data/README.md) found in the data
directories becomes a seed of each reader: an OFF file, TetGen .poly and .smesh (with facet
markers = FragmentId + 1, with and without a sibling .node), Gmsh 2.2 and 4.1 ASCII .msh
(physical tag = FragmentId + 1); the models small enough for the C API decoder (<= 24 vertices
after the decoder's 8 template ones are not used, <= 48 faces) become C API seeds, their
coordinates rounded onto the decoder's integer grid. The .off files of shared/data/orig and
the reader tests' own files are copied as they are. A directory that does not exist is skipped
with a message. Files larger than MAX_BYTES are left out (the fuzzers' -max_len).
Writes OUT_DIR/{off,tetgen,gmsh,c_api}/.
"""
import os
import struct
import sys
import xml.etree.ElementTree as ET

MAX_BYTES = 65536
KREGION = {-1: 0, 0: 1, 1: 3, 2: 5, -2: 6}  # inverse of kRegion in fuzz_c_api_decode.h


def read_vtp(path):
    root = ET.parse(path).getroot()
    piece = root.find("./PolyData/Piece")
    arrays = {}
    for da in piece.iter("DataArray"):
        if da.get("format", "ascii") != "ascii":
            return None
        arrays[da.get("Name")] = da.text.split() if da.text else []
    pts = [float(x) for x in arrays.get("Points", [])]
    pts = [pts[i:i + 3] for i in range(0, len(pts), 3)]
    conn = [int(x) for x in arrays.get("connectivity", [])]
    offs = [int(x) for x in arrays.get("offsets", [])]
    faces, start = [], 0
    for o in offs:
        faces.append(conn[start:o])
        start = o
    n = len(faces)
    def cell(name, default):
        v = arrays.get(name)
        return [int(float(x)) for x in v] if v and len(v) == n else [default] * n
    return pts, faces, cell("FragmentId", 0), cell("RegionPositive", -2), cell("RegionNegative", -2)


def g(x):
    return repr(float(x))


def off(m):
    pts, faces = m[0], m[1]
    s = "OFF\n# fragmesh fuzz seed\n%d %d 0\n" % (len(pts), len(faces))
    s += "".join("%s %s %s\n" % tuple(map(g, p)) for p in pts)
    s += "".join("%d %s\n" % (len(f), " ".join(map(str, f))) for f in faces)
    return s


def node_list(pts, base):
    return "%d 3 0 0\n" % len(pts) + "".join(
        "%d %s %s %s\n" % ((i + base,) + tuple(map(g, p))) for i, p in enumerate(pts))


def poly(m, base):
    pts, faces, frag = m[0], m[1], m[2]
    s = node_list(pts, base) + "%d 1\n" % len(faces)
    for f, fr in zip(faces, frag):
        s += "1 0 %d\n%d %s\n" % (fr + 1, len(f), " ".join(str(v + base) for v in f))
    return s + "0\n0\n"


def smesh(m, with_nodes):
    pts, faces, frag = m[0], m[1], m[2]
    s = node_list(pts, 0) if with_nodes else "0 3 0 0\n"
    s += "%d 1\n" % len(faces)
    s += "".join("%d %s %d\n" % (len(f), " ".join(map(str, f)), fr + 1) for f, fr in zip(faces, frag))
    return s + "0\n0\n"


def msh22(m):
    pts, faces, frag = m[0], m[1], m[2]
    s = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n%d\n" % len(set(frag))
    s += "".join('2 %d "fragment%d"\n' % (fr + 1, fr) for fr in sorted(set(frag)))
    s += "$EndPhysicalNames\n$Nodes\n%d\n" % len(pts)
    s += "".join("%d %s %s %s\n" % ((i + 1,) + tuple(map(g, p))) for i, p in enumerate(pts))
    s += "$EndNodes\n$Elements\n"
    els = [(f, fr) for f, fr in zip(faces, frag) if len(f) in (3, 4)]
    s += "%d\n" % len(els)
    for k, (f, fr) in enumerate(els):
        s += "%d %d 2 %d %d %s\n" % (k + 1, 2 if len(f) == 3 else 3, fr + 1, fr + 1,
                                     " ".join(str(v + 1) for v in f))
    return s + "$EndElements\n"


def msh41(m):
    pts, faces, frag = m[0], m[1], m[2]
    tags = sorted(set(frag))
    s = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 %d 0\n" % len(tags)
    s += "".join("%d 0 0 0 1 1 1 1 %d 0\n" % (t + 1, t + 1) for t in tags)
    s += "$EndEntities\n$Nodes\n1 %d 1 %d\n2 %d 0 %d\n" % (len(pts), len(pts), tags[0] + 1, len(pts))
    s += "".join("%d\n" % (i + 1) for i in range(len(pts)))
    s += "".join("%s %s %s\n" % tuple(map(g, p)) for p in pts)
    s += "$EndNodes\n$Elements\n"
    blocks = []
    for t in tags:
        for n, ty in ((3, 2), (4, 3)):
            els = [f for f, fr in zip(faces, frag) if fr == t and len(f) == n]
            if els:
                blocks.append((t, ty, els))
    total = sum(len(b[2]) for b in blocks)
    s += "%d %d 1 %d\n" % (len(blocks), total, total)
    k = 1
    for t, ty, els in blocks:
        s += "2 %d %d %d\n" % (t + 1, ty, len(els))
        for f in els:
            s += "%d %s\n" % (k, " ".join(str(v + 1) for v in f))
            k += 1
    return s + "$EndElements\n"


def c_api(m, lattice):
    pts, faces, frag, rp, rn = m
    if len(pts) > 24 or len(faces) > 40 or any(len(f) > 5 for f in faces):
        return None
    lo = [min(p[k] for p in pts) for k in range(3)]
    span = max(max(p[k] for p in pts) - lo[k] for k in range(3)) or 1.0
    G = 6
    unl = all(r == -2 for r in rp + rn)
    flags = lattice | (8 if unl else 0) | (1 << 4)
    out = bytearray([flags, G - 2, len(pts)])
    for p in pts:
        out += bytes(min(G, max(0, round((p[k] - lo[k]) / span * G))) for k in range(3))
    for f, fr, a, b in zip(faces, frag, rp, rn):
        out.append(len(f) - 3)
        out += bytes(f)
        out.append(fr % 4)
        out.append(KREGION.get(a, 7))
        out.append(KREGION.get(b, 7))
    return bytes(out)


def put(dirpath, name, data):
    if isinstance(data, str):
        data = data.encode()
    if data is None or len(data) > MAX_BYTES:
        return 0
    with open(os.path.join(dirpath, name), "wb") as f:
        f.write(data)
    return 1


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    sub = {k: os.path.join(out, k) for k in ("off", "tetgen", "gmsh", "c_api")}
    for d in sub.values():
        os.makedirs(d, exist_ok=True)
    here = os.path.dirname(os.path.abspath(__file__))
    src = os.path.abspath(os.path.join(here, "..", ".."))
    dirs = sys.argv[2:] or [os.path.join(src, "Data"), os.path.join(src, "..", "shared", "data")]
    counts = dict.fromkeys(sub, 0)
    for d in dirs + [os.path.join(src, "Testing", "VTK", "Readers", "data")]:
        if not os.path.isdir(d):
            print("make_seed_corpus: %s is absent, skipped" % d)
            continue
        for name in sorted(os.listdir(d)):
            path = os.path.join(d, name)
            stem, ext = os.path.splitext(name)
            if ext == ".vtp":
                try:
                    m = read_vtp(path)
                except (ET.ParseError, ValueError, AttributeError) as e:
                    print("make_seed_corpus: %s not read (%s)" % (path, e))
                    continue
                if not m or not m[1]:
                    continue
                counts["off"] += put(sub["off"], stem + ".off", off(m))
                # the tetgen harness' first byte: bit 0 .smesh, bit 1 a sibling .node follows
                counts["tetgen"] += put(sub["tetgen"], stem + "-0.poly", "\0" + poly(m, 0))
                counts["tetgen"] += put(sub["tetgen"], stem + "-1.poly", "\0" + poly(m, 1))
                counts["tetgen"] += put(sub["tetgen"], stem + ".smesh", "\1" + smesh(m, True))
                counts["tetgen"] += put(sub["tetgen"], stem + "-node.smesh",
                                        "\3" + smesh(m, False) + "\n@@node\n" + node_list(m[0], 0))
                counts["gmsh"] += put(sub["gmsh"], stem + "-22.msh", msh22(m))
                counts["gmsh"] += put(sub["gmsh"], stem + "-41.msh", msh41(m))
                for lat in (0, 1, 2, 3):
                    counts["c_api"] += put(sub["c_api"], "%s-lat%d.bin" % (stem, lat), c_api(m, lat))
            elif ext in (".off", ".coff"):
                with open(path, "rb") as f:
                    counts["off"] += put(sub["off"], "orig-" + name, f.read())
            elif ext in (".poly", ".smesh"):
                with open(path, "rb") as f:
                    data = f.read()
                flag = b"\1" if ext == ".smesh" else b"\0"
                counts["tetgen"] += put(sub["tetgen"], "orig-" + name, flag + data)
                node = os.path.join(d, stem + ".node")
                if os.path.exists(node):
                    with open(node, "rb") as f:
                        nd = f.read()
                    counts["tetgen"] += put(sub["tetgen"], "orig-node-" + name,
                                            bytes([flag[0] | 2]) + data + b"\n@@node\n" + nd)
            elif ext == ".msh":
                with open(path, "rb") as f:
                    counts["gmsh"] += put(sub["gmsh"], "orig-" + name, f.read())
    orig = os.path.join(src, "..", "shared", "data", "orig")
    if os.path.isdir(orig):
        for name in sorted(os.listdir(orig)):
            if name.endswith(".off"):
                with open(os.path.join(orig, name), "rb") as f:
                    counts["off"] += put(sub["off"], "orig-" + name, f.read())
    # the decoder's own template box, with each lattice, labelled and not
    for flags in range(16):
        counts["c_api"] += put(sub["c_api"], "box-%02d.bin" % flags, bytes([flags | 4, 2, 0]))
    print("make_seed_corpus: " + ", ".join("%s %d" % kv for kv in counts.items()) + " seeds in " + out)


if __name__ == "__main__":
    main()
