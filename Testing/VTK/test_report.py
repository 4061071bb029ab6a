"""The quality report (vtkFragmentMeshReport, fragmesh --report): written from Python and from
the CLI, well-formed, self-contained, and every number on it equal to what this script
computes from the written .vtu (tets, points, dihedral extremes, per-region tets and volumes,
the forced tets and their causes) and from the input model (region volumes, the coordinates
of the input vertices a cause names); unwritable paths fail with the CLI's file error code."""
import html.parser
import os
import re
import subprocess
import xml.etree.ElementTree as ET

import numpy as np

import fmtest
from fmtest import check

import fragmesh
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter


def extra(p):
    p.add_argument("--shared", default="")


args = fmtest.arguments(extra)
S = args.scratch
XHTML = "{http://www.w3.org/1999/xhtml}"
SVG = "{http://www.w3.org/2000/svg}"
EXIT_FILE = 2  # the CLI's usage / file error
BINS = 18      # FM_HISTOGRAM_BINS: 10-degree bins over [0, 180]
LISTED = 200   # vtkFragmentMeshReport's default MaxForcedListed


def read(path, cls):
    r = cls()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


class Strict(html.parser.HTMLParser):
    """Records every tag and attribute, to find scripts and links to elsewhere."""

    def __init__(self):
        super().__init__()
        self.tags, self.links = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for k, v in attrs:
            if k in ("src", "href") or (v and "url(" in v):
                self.links.append((tag, k, v))


def parse(name, path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    p = Strict()
    p.feed(text)
    p.close()
    check("script" not in p.tags and "link" not in p.tags and not p.links,
          "%s: the page loads something: tags %s links %s" % (name, set(p.tags), p.links))
    check("http://" not in text.replace('xmlns="http://www.w3.org/1999/xhtml"', "")
          .replace('xmlns="http://www.w3.org/2000/svg"', "") and "https://" not in text,
          "%s: an address other than the XHTML/SVG namespaces" % name)
    try:
        return text, ET.fromstring(text)
    except ET.ParseError as e:
        check(False, "%s: not well-formed XML: %s" % (name, e))
        return text, None


def by_id(root, tag, ident):
    for e in root.iter(tag):
        if e.get("id") == ident:
            return e
    return None


def table_row(root):
    t = by_id(root, XHTML + "table", "table-i")
    return {td.get("data-key"): td.text for td in t.iter(XHTML + "td")}


def rounded(text, value, digits):
    """The page's fixed-point text equals value rounded to `digits` decimals (the last digit
    may differ where value is within 1e-9 of a rounding boundary)."""
    return abs(float(text) - value) <= 0.5 * 10 ** -digits + 1e-9


def check_report(name, page, vtu, model_vtp, sidecar, bad_min=10.0, bad_max=165.0):
    """Every number of `page` against the mesh `vtu` and the input model."""
    text, root = parse(name, page)
    if root is None:
        return text
    mesh = read(vtu, vtkXMLUnstructuredGridReader)
    pts, tets = fmtest.vtk_points(mesh), fmtest.cells(mesh, 4)
    region = fmtest.cell_array(mesh, "RegionId").astype(np.int64)
    cause = fmtest.cell_array(mesh, "ForcedCause").astype(np.int64)
    cause_ids = fmtest.cell_array(mesh, "ForcedCauseIds").astype(np.int64).reshape(-1, 2)
    lo, hi = fmtest.dihedral_range(pts, tets)
    check(np.allclose(lo, fmtest.cell_array(mesh, "MinDihedralAngle"), atol=1e-6) and
          np.allclose(hi, fmtest.cell_array(mesh, "MaxDihedralAngle"), atol=1e-6),
          "%s: Min/MaxDihedralAngle differ from the angles computed here" % name)

    row = table_row(root)
    check(int(row["Tets"]) == len(tets), "%s: tets %s, the .vtu has %d" % (name, row["Tets"], len(tets)))
    check(int(row["Points"]) == len(pts), "%s: points %s, the .vtu has %d" % (name, row["Points"], len(pts)))
    check(rounded(row["MinDihedral"], lo.min(), 2) and rounded(row["MaxDihedral"], hi.max(), 2),
          "%s: dihedral range %s..%s, computed %.6f..%.6f"
          % (name, row["MinDihedral"], row["MaxDihedral"], lo.min(), hi.max()))
    unforced = cause == 0
    check(rounded(row["MinDihedralUnforced"], lo[unforced].min(), 2),
          "%s: smallest unforced dihedral %s, computed %.6f"
          % (name, row["MinDihedralUnforced"], lo[unforced].min()))
    # bad after: counted here with the thresholds moved by 1e-7 degrees both ways
    eps = 1e-7
    sure = int(np.sum((lo < bad_min - eps) | (hi > bad_max + eps)))
    maybe = int(np.sum((lo < bad_min + eps) | (hi > bad_max - eps)))
    bad_after = int(row["BadTetsAfter"])
    check(sure <= bad_after <= maybe, "%s: bad after %d, computed %d..%d" % (name, bad_after, sure, maybe))
    for key, kind in (("BadTetsForcedFaceAngle", 1), ("BadTetsForcedDihedral", 2)):
        check(int(row[key]) == int(np.sum(cause == kind)),
              "%s: %s %s, ForcedCause has %d" % (name, key, row[key], np.sum(cause == kind)))
    check(int(row["BadTetsUnforced"]) == bad_after - int(np.sum(cause > 0)),
          "%s: unforced %s, bad after %d - forced %d" % (name, row["BadTetsUnforced"],
                                                          bad_after, np.sum(cause > 0)))
    forced_bad = (lo[cause > 0] < bad_min + eps) | (hi[cause > 0] > bad_max - eps)
    check(bool(np.all(forced_bad)), "%s: a tet with a ForcedCause is not bad" % name)

    # histograms: the table and the plots agree; after-histograms bin this mesh
    cells = {}
    for td in root.iter(XHTML + "td"):
        if td.get("data-histogram"):
            cells[(td.get("data-histogram"), int(td.get("data-bin")))] = int(td.text)
    hist = {h: [cells[(h, b)] for b in range(BINS)] for h in
            ("MinDihedralHistogramBefore", "MinDihedralHistogramAfter",
             "MaxDihedralHistogramBefore", "MaxDihedralHistogramAfter")}
    for h, counts in hist.items():
        total = sum(counts)
        if h.endswith("After"):
            check(total == len(tets), "%s: %s sums to %d, %d tets" % (name, h, total, len(tets)))
        else:
            check(total > 0, "%s: %s is empty" % (name, h))
    for h, angle in (("MinDihedralHistogramAfter", lo), ("MaxDihedralHistogramAfter", hi)):
        here = np.bincount(np.clip(np.floor(angle / 10.0).astype(int), 0, BINS - 1), minlength=BINS)
        edge = np.abs(angle / 10.0 - np.round(angle / 10.0)) < 1e-9  # on a bin edge: either side
        check(int(np.abs(here - np.array(hist[h])).sum()) <= 2 * int(edge.sum()),
              "%s: %s %s, binned here %s" % (name, h, hist[h], here.tolist()))
    for plot, before, after in (("plot-min-dihedral", "MinDihedralHistogramBefore", "MinDihedralHistogramAfter"),
                                ("plot-max-dihedral", "MaxDihedralHistogramBefore", "MaxDihedralHistogramAfter")):
        svg = by_id(root, SVG + "svg", plot)
        if not check(svg is not None, "%s: no inline SVG %s" % (name, plot)):
            continue
        bars = {(r.get("class"), int(r.get("data-bin"))): int(r.get("data-count"))
                for r in svg.iter(SVG + "rect") if r.get("data-bin") is not None}
        check([bars[("before", b)] for b in range(BINS)] == hist[before] and
              [bars[("after", b)] for b in range(BINS)] == hist[after],
              "%s: the bars of %s differ from the histogram table" % (name, plot))
        heights = [float(r.get("height")) for r in svg.iter(SVG + "rect") if r.get("data-bin")]
        check(max(heights) > 100 and min(heights) >= 0, "%s: %s bar heights %s" % (name, plot, heights))

    # regions: tets and volumes from the .vtu, and the volumes of the model's sidecar
    vols, _ = fmtest.tet_volumes(pts, tets, region)
    rows = {}
    for tr in root.iter(XHTML + "tr"):
        if tr.get("data-region") is not None:
            tds = {td.get("class"): td.text for td in tr.iter(XHTML + "td")}
            rows[int(tr.get("data-region"))] = (int(tds["tets"]), float(tds["volume"]))
    check(sorted(rows) == sorted(vols), "%s: regions %s, the .vtu has %s" % (name, sorted(rows), sorted(vols)))
    for r in rows:
        if r in vols:
            check(rows[r][0] == int(np.sum(region == r)) and fmtest.near(rows[r][1], vols[r], 1e-12),
                  "%s: region %d: %s, computed %d tets volume %.17g"
                  % (name, r, rows[r], np.sum(region == r), vols[r]))
    expected = sidecar["region_volumes"]
    for r, (n, v) in rows.items():
        if 0 <= r < len(expected):
            check(fmtest.near(v, expected[r], 1e-7), "%s: region %d volume %.12g, the model's %.12g"
                  % (name, r, v, expected[r]))

    # forced tets: the first LISTED by cell id, with the arrays' cause and ids
    forced = np.nonzero(cause > 0)[0]
    count = by_id(root, XHTML + "p", "forced-count")
    check(count is not None and int(count.get("data-count")) == len(forced),
          "%s: forced count %s, ForcedCause has %d" % (name, None if count is None else count.get("data-count"), len(forced)))
    listed = [tr for tr in root.iter(XHTML + "tr") if tr.get("data-tet") is not None]
    check([int(tr.get("data-tet")) for tr in listed] == forced[:LISTED].tolist(),
          "%s: listed tets %s..., ForcedCause's %s..." % (name, [tr.get("data-tet") for tr in listed[:5]],
                                                        forced[:5].tolist()))
    model = read(model_vtp, vtkXMLPolyDataReader)
    mp = fmtest.vtk_points(model)
    for tr in listed:
        t = int(tr.get("data-tet"))
        ids = [int(x) for x in tr.get("data-ids").split()]
        check(int(tr.get("data-cause")) == cause[t] and ids == cause_ids[t].tolist(),
              "%s: tet %d: cause %s ids %s, the arrays say %d %s"
              % (name, t, tr.get("data-cause"), ids, cause[t], cause_ids[t].tolist()))
        entities = "".join(tr.itertext())
        coords = re.findall(r"\(([-0-9.e+]+), ([-0-9.e+]+), ([-0-9.e+]+)\)", entities)
        named = [v for v in ids if v >= 0]
        check(len(coords) == len(named), "%s: tet %d names %s: %s" % (name, t, named, entities))
        for v, c in zip(named, coords):
            check(np.allclose([float(x) for x in c], mp[v], rtol=1e-8, atol=1e-9 * np.ptp(mp)),
                  "%s: tet %d: input vertex %d at %s, the model has %s" % (name, t, v, c, mp[v]))
    more = by_id(root, XHTML + "p", "forced-more")
    hidden = len(forced) - min(len(forced), LISTED)
    check((more is None and hidden == 0) or (more is not None and int(more.get("data-count")) == hidden),
          "%s: %d forced tets not listed, the page says %s" % (name, hidden, None if more is None else more.get("data-count")))
    return text


def without_times(text):
    return re.sub(r'(data-key="Seconds[A-Za-z]*">)[^<]*', r"\1", text)


def load_sidecar(vtp):
    import json
    with open(vtp[:-4] + ".json") as f:
        return json.load(f)


def python_run(name, vtp, mesher_setup=None):
    """vtkFragmentMesher + vtkFragmentMeshReport from Python; returns the page and the .vtu."""
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(vtp)
    mesher = fragmesh.vtkFragmentMesher()
    mesher.SetInputConnection(reader.GetOutputPort())
    if mesher_setup:
        mesher_setup(mesher)
    mesher.Update()
    check(mesher.GetLastStatus() == 0, "%s: %s" % (name, mesher.GetLastErrorMessage()))
    vtu = os.path.join(S, name + ".py.vtu")
    w = vtkXMLUnstructuredGridWriter()
    w.SetFileName(vtu)
    w.SetInputData(mesher.GetOutput())
    w.Write()
    page = os.path.join(S, name + ".py.html")
    report = fragmesh.vtkFragmentMeshReport()
    report.SetTitle(os.path.basename(vtp))
    check(report.Write(mesher, page), "%s: Write failed: %s" % (name, report.GetLastErrorMessage()))
    return mesher, report, page, vtu


models = [("cad_needle_slot", os.path.join(args.data, "cad_needle_slot.vtp"))]
shared_vtp = os.path.join(args.shared, "polyhedral_complex.vtp")
if args.shared and os.path.exists(shared_vtp):
    models.append(("polyhedral_complex", shared_vtp))
else:
    print("test_report: no shared model %s; only the Data/ model is checked" % shared_vtp)

meshers = {}
for name, vtp in models:
    sidecar = load_sidecar(vtp)
    mesher, report, page, vtu = python_run(name, vtp)
    meshers[name] = mesher
    py_text = check_report(name + " (python)", page, vtu, vtp, sidecar)
    # the same page again from the same mesher: the same bytes
    again = os.path.join(S, name + ".again.html")
    report.Write(mesher, again)
    with open(again, encoding="utf-8") as f:
        check(f.read() == py_text, "%s: a second Write gives other bytes" % name)

    # the CLI, and its .vtu without timings: the same page but for the stage times
    out = os.path.join(S, name + ".cli.vtu")
    cli_page = os.path.join(S, name + ".cli.html")
    p = subprocess.run([args.fragmesh, vtp, "-o", out, "--report", cli_page, "-q"],
                       capture_output=True, text=True, timeout=600)
    if check(p.returncode == 0, "%s: fragmesh --report exit %d: %s" % (name, p.returncode, p.stderr)):
        cli_text = check_report(name + " (cli)", cli_page, out, vtp, sidecar)
        check(without_times(cli_text) == without_times(py_text),
              "%s: the CLI's page and Python's differ beyond the stage times" % name)
        # a report of the written .vtu (no timings in it): the times are "-"
        from_file = os.path.join(S, name + ".fromvtu.html")
        r2 = fragmesh.vtkFragmentMeshReport()
        r2.SetTitle(os.path.basename(vtp))
        check(r2.WriteMesh(read(out, vtkXMLUnstructuredGridReader), from_file),
              "%s: WriteMesh failed: %s" % (name, r2.GetLastErrorMessage()))
        text, root = parse(name + " (from .vtu)", from_file)
        if root is not None:
            row = table_row(root)
            check(row["SecondsTotal"] == "-" and row["Tets"] == table_row(ET.fromstring(cli_text))["Tets"],
                  "%s: the page of the .vtu: total s %s, tets %s" % (name, row["SecondsTotal"], row["Tets"]))

# A cap below the count: the rows stop there and the rest is a count.
mesher = meshers["cad_needle_slot"]
capped = fragmesh.vtkFragmentMeshReport()
capped.SetMaxForcedListed(3)
page = os.path.join(S, "capped.html")
capped.Write(mesher, page)
_, root = parse("capped", page)
forced = int(np.sum(fmtest.cell_array(mesher.GetOutput(), "ForcedCause") > 0))
if root is not None and check(forced > 3, "cad_needle_slot: %d forced tets, the test wants > 3" % forced):
    rows = [tr for tr in root.iter(XHTML + "tr") if tr.get("data-tet") is not None]
    more = by_id(root, XHTML + "p", "forced-more")
    check(len(rows) == 3 and more is not None and int(more.get("data-count")) == forced - 3,
          "capped: %d rows, 'more' %s, %d forced" % (len(rows), None if more is None else more.get("data-count"), forced))

# Unwritable paths: Python gets False and the path in the message; the CLI exits 2 naming it
# (after meshing a small model).
cube = os.path.join(args.data, "cube.vtp")
bad_paths = [os.path.join(S, "no_such_folder", "r.html"), S]
for bad in bad_paths:
    r = fragmesh.vtkFragmentMeshReport()
    r.GlobalWarningDisplayOff()
    ok = r.Write(mesher, bad)
    check(not ok and bad in r.GetLastErrorMessage(),
          "Write(%s): %s, message '%s'" % (bad, ok, r.GetLastErrorMessage()))
    p = subprocess.run([args.fragmesh, cube, "-o", os.path.join(S, "bad.vtu"), "--report",
                        bad, "-q"], capture_output=True, text=True, timeout=600)
    check(p.returncode == EXIT_FILE and "cannot write" in p.stderr and bad in p.stderr,
          "--report %s: exit %d, stderr %s" % (bad, p.returncode, p.stderr))
p = subprocess.run([args.fragmesh, cube, "--report"], capture_output=True, text=True)
check(p.returncode == EXIT_FILE and "--report needs a value" in p.stderr,
      "--report without a value: exit %d, stderr %s" % (p.returncode, p.stderr))

fmtest.finish("test_report")
