// vtkTetGenPolyReader on hand-written TetGen files (data/two_regions.poly; data/cube.smesh with
// its nodes in data/cube.node) and on malformed variants of them: counts, arrays, seed points,
// and errors that name the file (the .node file for its own lines) and the line.
// Usage: TestTetGenPolyReader DATA_DIR SCRATCH_DIR
#include "ReaderTestSupport.h"

#include "vtkTetGenPolyReader.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include <sys/stat.h>

namespace
{
// Owned by main (VTK objects must not outlive main as statics).
vtkTetGenPolyReader* reader = nullptr;
MessageCapture* capture = nullptr;
std::string scratch;

auto setName = [](const char* name) { reader->SetFileName(name); };

std::string Scratch(const std::string& name, const std::string& text)
{
  std::string path = scratch + "/" + name;
  WriteText(path, text);
  return path;
}

void ExpectBad(const std::string& name, const std::string& text, long long line, const std::string& why)
{
  std::string path = Scratch(name, text);
  ExpectFailure(reader, capture, setName, path, path, line, why);
}

std::vector<double> PointValues(vtkPolyData* pd, const char* name)
{
  std::vector<double> v;
  vtkDataArray* a = pd->GetPointData()->GetArray(name);
  for (vtkIdType i = 0; a && i < a->GetNumberOfTuples(); ++i)
  {
    v.push_back(a->GetTuple1(i));
  }
  return v;
}

// The position of every corner of cell c.
std::vector<std::vector<double>> Corners(vtkPolyData* pd, vtkIdType c)
{
  vtkNew<vtkIdList> ids;
  pd->GetCellPoints(c, ids);
  std::vector<std::vector<double>> out;
  for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
  {
    double x[3];
    pd->GetPoint(ids->GetId(k), x);
    out.push_back({ x[0], x[1], x[2] });
  }
  return out;
}

void TestTwoRegions(const std::string& data)
{
  reader->SetFileName((data + "/two_regions.poly").c_str());
  CHECK(RunReader(reader, capture), "two_regions.poly fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  CHECK(capture->Errors.empty() && capture->Warnings.empty(), "messages while reading two_regions.poly");
  vtkPolyData* out = reader->GetOutput(0);
  // 26 nodes: node 26 repeats node 5, node 25 is unused.
  CHECK(out->GetNumberOfPoints() == 24, "poly: " << out->GetNumberOfPoints() << " points");
  CHECK(reader->GetNumberOfMergedPoints() == 1 && reader->GetNumberOfUnusedPoints() == 1, "poly: merged/unused");
  // 16 facets, 19 polygons, one of them a segment.
  CHECK(out->GetNumberOfCells() == 18 && out->GetNumberOfPolys() == 18, "poly: " << out->GetNumberOfCells() << " cells");
  CHECK(reader->GetNumberOfSkippedPolygons() == 1, "poly: skipped " << reader->GetNumberOfSkippedPolygons());
  CHECK(reader->GetNumberOfFacetHoles() == 1, "poly: facet holes " << reader->GetNumberOfFacetHoles());
  const std::vector<int> marker = IntValues(out, "FacetMarker");
  const std::vector<int> expectedMarker{ 10, 30, 20, 20, 41, 41, 40, 40, 40, 40, 40, 40, 50, 50, 50, 50, 50, 50 };
  CHECK(marker == expectedMarker, "poly: FacetMarker");
  // Dense renumbering in increasing marker order: 10 20 30 40 41 50 -> 0..5.
  const std::vector<int> frag = IntValues(out, "FragmentId");
  CHECK(frag.size() == marker.size(), "poly: FragmentId size");
  const std::map<int, int> dense{ { 10, 0 }, { 20, 1 }, { 30, 2 }, { 40, 3 }, { 41, 4 }, { 50, 5 } };
  for (size_t c = 0; c < frag.size() && c < marker.size(); ++c)
  {
    CHECK(frag[c] == dense.at(marker[c]), "poly: FragmentId of cell " << c);
  }
  CHECK(reader->GetNumberOfFragments() == 6, "poly: fragments " << reader->GetNumberOfFragments());
  CHECK(out->GetCellData()->GetArray("FragmentId")->GetDataType() == VTK_INT, "poly: FragmentId not Int32");
  CHECK(!out->GetCellData()->GetArray("RegionPositive"), "poly: region arrays present");
  // Cell 0 is the bottom "1 4 3 2", in that order.
  CHECK(Corners(out, 0) == (std::vector<std::vector<double>>{ { 0, 0, 0 }, { 0, 1, 0 }, { 1, 1, 0 }, { 1, 0, 0 } }),
    "poly: bottom polygon");
  // Cell 5 ("26 6 10 9") uses the copy of node 5, so it shares a point with cell 4 ("1 2 6 5").
  vtkNew<vtkIdList> a, b;
  out->GetCellPoints(4, a);
  out->GetCellPoints(5, b);
  CHECK(a->GetNumberOfIds() == 4 && b->GetNumberOfIds() == 4 && a->GetId(3) == b->GetId(0), "poly: node 26 not merged with node 5");
  // The cavity is closed and its normals point out of it (into the hole): volume 0.2^3.
  vtkNew<vtkPolyData> cavity;
  cavity->SetPoints(out->GetPoints());
  vtkNew<vtkCellArray> six;
  for (vtkIdType c = 12; c < 18; ++c)
  {
    vtkNew<vtkIdList> ids;
    out->GetCellPoints(c, ids);
    six->InsertNextCell(ids);
  }
  cavity->SetPolys(six);
  std::string why;
  CHECK(ClosedAndCoherent(cavity, why), "poly cavity: " << why);
  CHECK(std::fabs(std::fabs(EnclosedVolume(cavity)) - 0.008) < 1e-12, "poly cavity volume " << EnclosedVolume(cavity));

  vtkPolyData* seeds = reader->GetOutput(1);
  CHECK(seeds->GetNumberOfPoints() == 3 && seeds->GetNumberOfVerts() == 3, "seeds: " << seeds->GetNumberOfPoints() << " points");
  CHECK(PointValues(seeds, "RegionId") == (std::vector<double>{ -1, 1, 2 }), "seeds: RegionId");
  CHECK(PointValues(seeds, "IsHole") == (std::vector<double>{ 1, 0, 0 }), "seeds: IsHole");
  CHECK(PointValues(seeds, "MaxVolume") == (std::vector<double>{ -1, 0.01, -1 }), "seeds: MaxVolume");
  CHECK(seeds->GetPointData()->GetArray("RegionId")->GetDataType() == VTK_INT, "seeds: RegionId not Int32");
  CHECK(seeds->GetPointData()->GetArray("MaxVolume")->GetDataType() == VTK_DOUBLE, "seeds: MaxVolume not double");
  double x[3];
  seeds->GetPoint(0, x);
  CHECK(x[0] == 0.5 && x[1] == 0.5 && x[2] == 1.5, "seeds: the hole point");
  seeds->GetPoint(2, x);
  CHECK(x[0] == 0.1 && x[1] == 0.1 && x[2] == 1.1, "seeds: region 2 point");
}

void TestSmesh(const std::string& data)
{
  reader->SetFileName((data + "/cube.smesh").c_str());
  CHECK(RunReader(reader, capture), "cube.smesh fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  vtkPolyData* out = reader->GetOutput(0);
  CHECK(out->GetNumberOfPoints() == 8 && out->GetNumberOfCells() == 6, "smesh: counts");
  std::string why;
  CHECK(ClosedAndCoherent(out, why), "smesh: " << why);
  CHECK(std::fabs(EnclosedVolume(out) - 1.0) < 1e-15, "smesh: volume " << EnclosedVolume(out));
  // Markers 7 7 3 4 5 6 -> 4 4 0 1 2 3.
  CHECK(IntValues(out, "FacetMarker") == (std::vector<int>{ 7, 7, 3, 4, 5, 6 }), "smesh: FacetMarker");
  CHECK(IntValues(out, "FragmentId") == (std::vector<int>{ 4, 4, 0, 1, 2, 3 }), "smesh: FragmentId");
  vtkPolyData* seeds = reader->GetOutput(1);
  CHECK(seeds->GetNumberOfPoints() == 1, "smesh: seeds");
  CHECK(PointValues(seeds, "RegionId") == std::vector<double>{ -5 }, "smesh: RegionId");
  CHECK(PointValues(seeds, "IsHole") == std::vector<double>{ 0 }, "smesh: IsHole");
  CHECK(PointValues(seeds, "MaxVolume") == std::vector<double>{ -1 }, "smesh: MaxVolume");
  CHECK(vtkTetGenPolyReader::CanReadFile((data + "/cube.smesh").c_str()) == 1, "CanReadFile(cube.smesh)");
  CHECK(vtkTetGenPolyReader::CanReadFile((data + "/cube.off").c_str()) == 0, "CanReadFile(cube.off)");

  // Without markers: no FragmentId, no FacetMarker; no hole or region list at all.
  reader->SetFileName(Scratch("tet.smesh",
    "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n4 0\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n").c_str());
  CHECK(RunReader(reader, capture), "tet.smesh fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  out = reader->GetOutput(0);
  CHECK(out->GetNumberOfCells() == 4 && !out->GetCellData()->GetArray("FragmentId") &&
      !out->GetCellData()->GetArray("FacetMarker"), "tet.smesh: arrays without markers");
  CHECK(reader->GetOutput(1)->GetNumberOfPoints() == 0, "tet.smesh: seeds");
  CHECK(ClosedAndCoherent(out, why) && std::fabs(EnclosedVolume(out) - 1.0 / 6.0) < 1e-15, "tet.smesh: " << why);
  // The same as a .poly, with empty hole and region lists.
  reader->SetFileName(Scratch("tet.poly",
    "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n4 0\n1\n3 0 2 1\n1\n3 0 1 3\n1 0\n3 1 2 3\n1\n3 0 3 2\n0\n0\n").c_str());
  CHECK(RunReader(reader, capture) && reader->GetOutput(0)->GetNumberOfCells() == 4, "tet.poly");
}

// Every truncation before the last line fails, except those that end right before an optional
// list (volume holes, regions): find those lines by the comments that announce them.
std::function<bool(size_t)> OptionalListStarts(const std::vector<std::string>& lines)
{
  std::vector<size_t> starts; // index of the count line of each optional list
  for (size_t i = 0; i < lines.size(); ++i)
  {
    if (lines[i].find("# part 3") == 0 || lines[i].find("# part 4") == 0)
    {
      size_t j = i + 1;
      while (j < lines.size() && !Significant(lines[j], true))
      {
        ++j;
      }
      starts.push_back(j);
    }
  }
  return [lines, starts](size_t kept) {
    size_t next = kept;
    while (next < lines.size() && !Significant(lines[next], true))
    {
      ++next;
    }
    return std::find(starts.begin(), starts.end(), next) != starts.end();
  };
}

size_t LineOf(const std::vector<std::string>& lines, const std::string& start)
{
  for (size_t i = 0; i < lines.size(); ++i)
  {
    if (lines[i].rfind(start, 0) == 0)
    {
      return i;
    }
  }
  CHECK(false, "no line starts with '" << start << "'");
  return 0;
}

std::string Replaced(std::vector<std::string> lines, size_t i, const std::string& text)
{
  lines[i] = text;
  return JoinLines(lines, lines.size());
}

void TestMalformed(const std::string& data)
{
  const std::string poly = ReadText(data + "/two_regions.poly");
  const std::vector<std::string> lines = SplitLines(poly);
  ExpectEveryCorruptionFails(reader, capture, setName, poly, true,
    [](const std::string& tag, const std::string& text) {
      std::string path = Scratch("two_regions." + tag + ".poly", text);
      return std::make_pair(path, path);
    },
    OptionalListStarts(lines), "two_regions.poly");

  // cube.smesh, and cube.node beside it: an error in the .node names the .node.
  const std::string smesh = ReadText(data + "/cube.smesh");
  const std::string node = ReadText(data + "/cube.node");
  ExpectEveryCorruptionFails(reader, capture, setName, smesh, true,
    [&node](const std::string& tag, const std::string& text) {
      std::string path = Scratch("cube." + tag + ".smesh", text);
      WriteText(scratch + "/cube." + tag + ".node", node);
      return std::make_pair(path, path);
    },
    OptionalListStarts(SplitLines(smesh)), "cube.smesh");
  ExpectEveryCorruptionFails(reader, capture, setName, node, true,
    [&smesh](const std::string& tag, const std::string& text) {
      std::string dir = scratch + "/node_" + tag;
      mkdir(dir.c_str(), 0755);
      WriteText(dir + "/cube.smesh", smesh);
      WriteText(dir + "/cube.node", text);
      return std::make_pair(dir + "/cube.smesh", dir + "/cube.node");
    },
    [](size_t) { return false; }, "cube.node");

  const long long header = static_cast<long long>(LineOf(lines, "26 3 1 1")) + 1;
  const size_t node3 = LineOf(lines, "3  1 1 0");
  const size_t bottom = LineOf(lines, "4 1 4 3 2");
  const size_t region = LineOf(lines, "2 0.1 0.1 1.1 2");
  const size_t facets = LineOf(lines, "16 1");
  const size_t top = LineOf(lines, "2 1 20");
  auto at = [](size_t i) { return static_cast<long long>(i) + 1; };
  ExpectBad("corner_high.poly", Replaced(lines, bottom, "4 1 4 3 27"), at(bottom), "node 27 of 1..26");
  ExpectBad("corner_zero.poly", Replaced(lines, bottom, "4 0 4 3 2"), at(bottom), "node 0 with numbering from 1");
  ExpectBad("corner_count.poly", Replaced(lines, bottom, "5 1 4 3 2"), at(bottom), "5 corners declared, 4 given");
  ExpectBad("corner_extra.poly", Replaced(lines, bottom, "3 1 4 3 2"), at(bottom), "3 corners declared, 4 given");
  ExpectBad("node_gap.poly", Replaced(lines, node3, "4  1 1 0  0.5 1"), at(node3), "nodes not consecutive");
  ExpectBad("node_short.poly", Replaced(lines, node3, "3  1 1 0  0.5"), at(node3), "node without its marker");
  ExpectBad("dimension.poly", Replaced(lines, header - 1, "26 2 1 1"), header, "dimension 2");
  ExpectBad("marker_flag.poly", Replaced(lines, facets, "16 2"), at(facets), "marker flag 2");
  ExpectBad("region_attr.poly", Replaced(lines, region, "2 0.1 0.1 1.1 2.5"), at(region), "region attribute 2.5");
  ExpectBad("region_short.poly", Replaced(lines, region, "2 0.1 0.1 1.1"), at(region), "region without attribute");
  ExpectBad("facet_holes.poly", Replaced(lines, top, "2 2 20"), at(top) + 4, "2 facet holes declared, 1 given");
  ExpectBad("fewer_facets.poly", Replaced(lines, facets, "15 1"), -1, "facet count too small");
  ExpectBad("more_facets.poly", Replaced(lines, facets, "17 1"), -1, "facet count too large");
  ExpectBad("huge_count.poly", Replaced(lines, header - 1, "9999999999 3 1 1"), header, "node count beyond 32 bits");
  ExpectBad("trailing.poly", poly + "1 2 3\n", static_cast<long long>(lines.size()) + 1, "data after the regions");
  ExpectBad("empty.poly", "# nothing\n", 2, "no node list");
  // The node count is 0 and there is no sibling .node file: the error names the .node.
  const std::string lonely = Scratch("lonely.smesh", "0 3 0 0\n1 0\n3 1 2 3\n");
  ExpectFailure(reader, capture, setName, lonely, scratch + "/lonely.node", 0, "missing .node file");
  const std::string missing = scratch + "/does_not_exist.poly";
  std::remove(missing.c_str());
  ExpectFailure(reader, capture, setName, missing, missing, 0, "missing file");
  // Recovery after failures.
  reader->SetFileName((data + "/two_regions.poly").c_str());
  CHECK(RunReader(reader, capture) && reader->GetOutput(0)->GetNumberOfCells() == 18 &&
      reader->GetOutput(1)->GetNumberOfPoints() == 3, "good read after failures");
}
} // namespace

int main(int argc, char* argv[])
{
  if (argc < 3)
  {
    std::cerr << "usage: TestTetGenPolyReader DATA_DIR SCRATCH_DIR" << std::endl;
    return 1;
  }
  scratch = argv[2];
  QuietOutputWindow();
  vtkNew<vtkTetGenPolyReader> theReader;
  vtkNew<MessageCapture> theCapture;
  reader = theReader;
  capture = theCapture;
  reader->AddObserver(vtkCommand::ErrorEvent, capture);
  reader->AddObserver(vtkCommand::WarningEvent, capture);
  TestTwoRegions(argv[1]);
  TestSmesh(argv[1]);
  TestMalformed(argv[1]);
  std::ostringstream os;
  reader->Print(os);
  CHECK(os.str().find("NumberOfSkippedPolygons") != std::string::npos, "PrintSelf");
  return Finish("TestTetGenPolyReader");
}
