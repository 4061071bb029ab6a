"""vtkGmshMeshWriter: the .msh 4.1 file, parsed here, holds every node and element of the
mesh, regions as physical volumes and fragments as physical surfaces; Gmsh itself reads it."""
import os
import shutil
import subprocess

import numpy as np

import fmtest
from fmtest import check

import fragmesh
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def parse_msh41(path):
    """Sections of a Gmsh 4.1 ASCII file -> nodes {tag: xyz}, elements [(dim, entity, type, tags)],
    physical names {(dim, tag): name}, entity physical tags {(dim, tag): [physical]}."""
    with open(path) as f:
        lines = [l.strip() for l in f]
    i = 0
    out = {"nodes": {}, "elements": [], "names": {}, "entities": {}, "format": None}
    while i < len(lines):
        section = lines[i]
        i += 1
        if section == "$MeshFormat":
            out["format"] = lines[i].split()
            i += 1
        elif section == "$PhysicalNames":
            for _ in range(int(lines[i])):
                i += 1
                dim, tag, name = lines[i].split(maxsplit=2)
                out["names"][(int(dim), int(tag))] = name.strip('"')
            i += 1
        elif section == "$Entities":
            counts = [int(x) for x in lines[i].split()]
            i += 1
            for dim, count in enumerate(counts):
                for _ in range(count):
                    w = lines[i].split()
                    i += 1
                    tag = int(w[0])
                    if dim == 0:
                        nphys = int(w[4])
                        phys = [int(x) for x in w[5:5 + nphys]]
                    else:
                        nphys = int(w[7])
                        phys = [int(x) for x in w[8:8 + nphys]]
                    out["entities"][(dim, tag)] = phys
        elif section == "$Nodes":
            blocks = int(lines[i].split()[0])
            i += 1
            for _ in range(blocks):
                n = int(lines[i].split()[3])
                i += 1
                tags = [int(lines[i + k]) for k in range(n)]
                i += n
                for k in range(n):
                    out["nodes"][tags[k]] = [float(x) for x in lines[i + k].split()]
                i += n
        elif section == "$Elements":
            blocks = int(lines[i].split()[0])
            i += 1
            for _ in range(blocks):
                dim, entity, etype, n = (int(x) for x in lines[i].split())
                i += 1
                for k in range(n):
                    w = [int(x) for x in lines[i + k].split()]
                    out["elements"].append((dim, entity, etype, w))
                i += n
    return out


args = fmtest.arguments()
path = os.path.join(args.data, "layered_fault_box.vtp")
if not os.path.exists(path):
    path = fmtest.data_models(args.data)[0][1]
reader = vtkXMLPolyDataReader()
reader.SetFileName(path)
mesher = fragmesh.vtkFragmentMesher()
mesher.SetInputConnection(reader.GetOutputPort())
mesher.Update()
check(mesher.GetLastStatus() == 0, "meshing failed: %s" % mesher.GetLastErrorMessage())
mesh, tri = mesher.GetOutput(0), mesher.GetOutputDataObject(1)

msh = os.path.join(args.scratch, "mesh.msh")
writer = fragmesh.vtkGmshMeshWriter()
writer.SetFileName(msh)
writer.SetInputData(mesh)
writer.SetSurfaceData(tri)
check(writer.Write() == 1 and writer.GetErrorCode() == 0, "writer failed")

m = parse_msh41(msh)
check(m["format"][:2] == ["4.1", "0"], "format line %s" % m["format"])
points = fmtest.vtk_points(mesh)
check(len(m["nodes"]) == len(points), "%d nodes for %d points" % (len(m["nodes"]), len(points)))
xyz = np.array([m["nodes"][t] for t in range(1, len(points) + 1)])
check(np.array_equal(xyz, points), "node coordinates differ from the mesh points")

region = fmtest.cell_array(mesh, "RegionId")
fragment = fmtest.cell_array(tri, "FragmentId")
tets = fmtest.cells(mesh, 4)
trias = fmtest.cells(tri, 3)
msh_tets = [e for e in m["elements"] if e[0] == 3]
msh_tris = [e for e in m["elements"] if e[0] == 2]
check(all(e[2] == 4 for e in msh_tets) and all(e[2] == 2 for e in msh_tris), "element types")
check(len(msh_tets) == len(tets) and len(msh_tris) == len(trias), "element counts")
tags = [e[3][0] for e in m["elements"]]
check(sorted(tags) == list(range(1, len(tags) + 1)), "element tags are not 1..N")

# Each element's physical group names its region/fragment, and the same node set is there.
by_nodes = {}
for r, t in zip(region, tets):
    by_nodes.setdefault(tuple(sorted(t + 1)), []).append(("region_%d" % r))
for f, t in zip(fragment, trias):
    by_nodes.setdefault(tuple(sorted(t + 1)), []).append(("fragment_%d" % f))
for dim, entity, etype, w in m["elements"]:
    phys = m["entities"].get((dim, entity), [])
    names = [m["names"].get((dim, p)) for p in phys]
    key = tuple(sorted(w[1:]))
    if not check(key in by_nodes and names and names[0] in by_nodes[key],
                 "element %d (dim %d) is in %s, not in %s" % (w[0], dim, names, by_nodes.get(key))):
        break
counts = {}
for dim, entity, etype, w in msh_tets:
    counts[entity] = counts.get(entity, 0) + 1
expected = {int(r) + 1: int(c) for r, c in zip(*np.unique(region, return_counts=True))}
check(counts == expected, "tets per volume entity %s, RegionId counts %s" % (counts, expected))

# Gmsh reads the file back and writes it again with the same number of elements.
gmsh = shutil.which("gmsh")
if check(gmsh is not None, "gmsh is not installed (Debian package gmsh)"):
    again = os.path.join(args.scratch, "again.msh")
    run = subprocess.run([gmsh, msh, "-0", "-format", "msh41", "-o", again],
                         capture_output=True, text=True, timeout=300)
    check(run.returncode == 0 and os.path.exists(again),
          "gmsh could not read the file: %s %s" % (run.stdout[-2000:], run.stderr[-2000:]))
    if os.path.exists(again):
        m2 = parse_msh41(again)
        check(len([e for e in m2["elements"] if e[0] == 3]) == len(tets),
              "gmsh re-export lost tets")
        phys_vol = {name for (d, t), name in m2["names"].items() if d == 3}
        check(phys_vol == {"region_%d" % r for r in np.unique(region)},
              "gmsh physical volumes %s" % sorted(phys_vol))

fmtest.finish("test_writers")
