// vtkOFFFragmentReader on small OFF files written by hand (data/cube.off, data/parts.coff) and
// on malformed variants of them: counts, arrays and values, and errors that name the file and
// the line. Usage: TestOFFFragmentReader DATA_DIR SCRATCH_DIR
#include "ReaderTestSupport.h"

#include "vtkOFFFragmentReader.h"

#include "vtkCellData.h"
#include "vtkNew.h"
#include "vtkPolyData.h"

#include <set>

namespace
{
// Owned by main (VTK objects must not outlive main as statics).
vtkOFFFragmentReader* reader = nullptr;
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

void TestCube(const std::string& data)
{
  reader->SetFileName((data + "/cube.off").c_str());
  CHECK(RunReader(reader, capture), "cube.off fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  CHECK(capture->Errors.empty() && capture->Warnings.empty(), "messages while reading cube.off");
  vtkPolyData* out = reader->GetOutput();
  // 10 vertices in the file, one a copy of vertex 0, one unused: 8 remain.
  CHECK(out->GetNumberOfPoints() == 8, "cube: " << out->GetNumberOfPoints() << " points");
  CHECK(reader->GetNumberOfMergedPoints() == 1, "cube: merged " << reader->GetNumberOfMergedPoints());
  CHECK(reader->GetNumberOfUnusedPoints() == 1, "cube: unused " << reader->GetNumberOfUnusedPoints());
  CHECK(out->GetNumberOfPolys() == 6 && out->GetNumberOfCells() == 6, "cube: " << out->GetNumberOfCells() << " cells");
  CHECK(out->GetPolys()->IsHomogeneous() == 4, "cube: the faces are not all quadrangles");
  for (vtkIdType p = 0; p < out->GetNumberOfPoints(); ++p)
  {
    double x[3];
    out->GetPoint(p, x);
    CHECK(std::fabs(x[0]) == 1 && std::fabs(x[1]) == 1 && std::fabs(x[2]) == 1, "cube: point " << p << " is not a corner");
  }
  // Points keep file order: the first 8 vertices of the file, unchanged.
  double x[3];
  out->GetPoint(5, x);
  CHECK(x[0] == 1 && x[1] == -1 && x[2] == 1, "cube: point 5 is not vertex 5 of the file");
  std::string why;
  // Only with the copy of vertex 0 merged is the cube closed.
  CHECK(ClosedAndCoherent(out, why), "cube: " << why);
  CHECK(std::fabs(EnclosedVolume(out) - 8.0) < 1e-12, "cube: volume " << EnclosedVolume(out));
  std::vector<int> frag = IntValues(out, "FragmentId");
  CHECK(frag == std::vector<int>(6, 0), "cube: FragmentId is not 0 on all 6 faces");
  CHECK(reader->GetNumberOfFragments() == 1, "cube: " << reader->GetNumberOfFragments() << " fragments");
  vtkDataArray* fa = out->GetCellData()->GetArray("FragmentId");
  CHECK(fa && fa->GetDataType() == VTK_INT, "cube: FragmentId is not Int32");
  // OFF has no side information: even a closed surface gets no region arrays.
  CHECK(!out->GetCellData()->GetArray("RegionPositive") && !out->GetCellData()->GetArray("RegionNegative"),
    "cube: region arrays present");
  CHECK(vtkOFFFragmentReader::CanReadFile((data + "/cube.off").c_str()) == 1, "CanReadFile(cube.off)");
  CHECK(vtkOFFFragmentReader::CanReadFile((data + "/cube22.msh").c_str()) == 0, "CanReadFile(cube22.msh)");
}

void TestParts(const std::string& data)
{
  reader->SetFileName((data + "/parts.coff").c_str());
  CHECK(RunReader(reader, capture), "parts.coff fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  vtkPolyData* out = reader->GetOutput();
  CHECK(out->GetNumberOfPoints() == 10 && out->GetNumberOfCells() == 6,
    "parts: " << out->GetNumberOfPoints() << " points, " << out->GetNumberOfCells() << " cells");
  CHECK(reader->GetNumberOfMergedPoints() == 0 && reader->GetNumberOfUnusedPoints() == 0, "parts: merged/unused");
  std::vector<int> frag = IntValues(out, "FragmentId");
  // The tetrahedron (faces 0-3) is one fragment, numbered first; the triangle that touches it
  // at a vertex only is another; the far quadrangle a third.
  CHECK(frag == (std::vector<int>{ 0, 0, 0, 0, 1, 2 }), "parts: FragmentId");
  CHECK(reader->GetNumberOfFragments() == 3, "parts: " << reader->GetNumberOfFragments() << " fragments");
  vtkNew<vtkIdList> ids;
  out->GetCellPoints(5, ids);
  CHECK(ids->GetNumberOfIds() == 4, "parts: face 5 is not a quadrangle");
  std::string why;
  vtkNew<vtkPolyData> tetra;
  tetra->DeepCopy(out);
  tetra->DeleteCells(); // keep the points; rebuild with the tetrahedron only
  vtkNew<vtkCellArray> four;
  for (vtkIdType c = 0; c < 4; ++c)
  {
    out->GetCellPoints(c, ids);
    four->InsertNextCell(ids);
  }
  tetra->SetPolys(four);
  CHECK(ClosedAndCoherent(tetra, why), "parts: the tetrahedron " << why);
  CHECK(std::fabs(std::fabs(EnclosedVolume(tetra)) - 1.0 / 6.0) < 1e-15, "parts: tetrahedron volume");
}

// Header variants: counts on the header line, NOFF, no keyword at all, a face colour.
void TestVariants()
{
  const std::string tri = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string faces = "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2 0.5\n";
  struct Case
  {
    const char* name;
    std::string text;
  } cases[] = {
    { "counts_on_header.off", "OFF 4 4 6\n" + tri + faces },
    { "no_edge_count.off", "OFF\n4 4\n" + tri + faces },
    { "normals.noff", "NOFF\n4 4 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n0 0 1 0 0 1\n" + faces },
    { "texture.stoff", "STOFF\n4 4 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n0 0 1 1 1\n" + faces },
    { "no_keyword.off", "# no header keyword\n4 4 6\n" + tri + faces },
    { "crlf.off", "OFF\r\n4 4 6\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 1\r\n3 0 2 1\r\n3 0 1 3\r\n3 1 2 3\r\n3 0 3 2\r\n" },
  };
  for (const Case& c : cases)
  {
    reader->SetFileName(Scratch(c.name, c.text).c_str());
    bool ok = RunReader(reader, capture);
    CHECK(ok, c.name << " fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
    vtkPolyData* out = reader->GetOutput();
    std::string why;
    CHECK(out->GetNumberOfPoints() == 4 && out->GetNumberOfCells() == 4, c.name << ": counts");
    CHECK(ClosedAndCoherent(out, why), c.name << ": " << why);
    CHECK(std::fabs(EnclosedVolume(out) - 1.0 / 6.0) < 1e-15, c.name << ": volume " << EnclosedVolume(out));
  }
  // An empty model is a valid file.
  reader->SetFileName(Scratch("empty.off", "OFF\n0 0 0\n").c_str());
  CHECK(RunReader(reader, capture) && reader->GetOutput()->GetNumberOfCells() == 0, "empty.off");
  // -0 and 0 are the same position, so they are merged.
  reader->SetFileName(Scratch("signed_zero.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n-0 0 -0.0\n3 3 1 2\n").c_str());
  CHECK(RunReader(reader, capture) && reader->GetOutput()->GetNumberOfPoints() == 3 &&
      reader->GetNumberOfMergedPoints() == 1 && reader->GetNumberOfUnusedPoints() == 0,
    "signed_zero.off: -0 not merged with 0");
}

void TestMalformed(const std::string& data)
{
  const std::string good = ReadText(data + "/cube.off");
  const std::vector<std::string> lines = SplitLines(good);
  int n = 0;
  ExpectEveryCorruptionFails(reader, capture, setName, good, true,
    [&n](const std::string& tag, const std::string& text) {
      std::string path = Scratch("cube." + tag + ".off", text);
      ++n;
      return std::make_pair(path, path);
    },
    [](size_t) { return false; }, "cube.off");
  size_t significant = 0;
  for (const std::string& l : lines)
  {
    significant += Significant(l, true) ? 1 : 0;
  }
  // 18 significant lines: each is replaced and cut, and each truncation before the last one.
  CHECK(significant == 18 && n >= 3 * 18, n << " corrupted variants of " << significant << " lines");

  // Find the line of a face by its text, to corrupt it.
  auto lineOf = [&lines](const std::string& start) {
    for (size_t i = 0; i < lines.size(); ++i)
    {
      if (lines[i].rfind(start, 0) == 0)
      {
        return i;
      }
    }
    return lines.size();
  };
  auto replaced = [&lines](size_t i, const std::string& text) {
    std::vector<std::string> v(lines);
    v[i] = text;
    return JoinLines(v, v.size());
  };
  const size_t face0 = lineOf("4 0 3 2 1"), vertex1 = lineOf(" 1 -1 -1"), counts = lineOf("10 6 12");
  CHECK(face0 < lines.size() && vertex1 < lines.size() && counts < lines.size(), "cube.off lines not found");
  const long long face0Line = static_cast<long long>(face0) + 1;
  ExpectBad("index_high.off", replaced(face0, "4 0 3 2 10"), face0Line, "vertex index 10 of 10");
  ExpectBad("index_negative.off", replaced(face0, "4 0 3 -1 1"), face0Line, "vertex index -1");
  ExpectBad("index_not_int.off", replaced(face0, "4 0 3 2.5 1"), face0Line, "vertex index 2.5");
  ExpectBad("too_few_corners.off", replaced(face0, "4 0 3 2"), face0Line, "face with 3 of 4 corners");
  ExpectBad("two_extra.off", replaced(face0, "4 0 3 2 1 7 7"), face0Line, "face with 2 extra values");
  ExpectBad("two_corner_face.off", replaced(face0, "2 0 3"), face0Line, "face with 2 corners");
  ExpectBad("nan.off", replaced(vertex1, " 1 nan -1"), static_cast<long long>(vertex1) + 1, "NaN coordinate");
  ExpectBad("inf.off", replaced(vertex1, " 1 inf -1"), static_cast<long long>(vertex1) + 1, "infinite coordinate");
  ExpectBad("short_vertex.off", replaced(vertex1, " 1 -1"), static_cast<long long>(vertex1) + 1, "2 coordinates");
  ExpectBad("negative_count.off", replaced(counts, "-10 6 12"), static_cast<long long>(counts) + 1, "negative count");
  ExpectBad("huge_count.off", replaced(counts, "10 999999999999 12"), static_cast<long long>(counts) + 1, "huge count");
  // Counts that do not match the content: fewer faces declared leaves data after the last one,
  // more faces declared runs into the end of the file.
  ExpectBad("fewer_faces.off", replaced(counts, "10 5 12"), static_cast<long long>(lines.size()), "trailing face");
  ExpectBad("more_faces.off", replaced(counts, "10 7 12"), static_cast<long long>(lines.size()) + 1, "missing face");
  ExpectBad("fewer_vertices.off", replaced(counts, "9 6 12"), -1, "vertex count too small");
  ExpectBad("binary.off", "OFF BINARY\n", 1, "binary OFF");
  ExpectBad("four_d.off", "4OFF\n1 0 0\n0 0 0 0\n", 1, "4OFF");
  ExpectBad("ndim.off", "nOFF\n3\n1 0 0\n0 0 0\n", 1, "nOFF");
  ExpectBad("not_off.off", "solid cube\nfacet normal 0 0 1\n", 1, "an STL file");
  std::string bytes = "OFF\n4 4 6\n";
  for (int i = 0; i < 256; ++i)
  {
    bytes += static_cast<char>((i * 73 + 11) & 0xff);
  }
  ExpectBad("bytes.off", bytes, -1, "binary garbage");
  ExpectBad("empty_file.off", "", 1, "empty file");
  const std::string missing = scratch + "/does_not_exist.off";
  std::remove(missing.c_str());
  ExpectFailure(reader, capture, setName, missing, missing, 0, "missing file");
  reader->SetFileName(nullptr);
  CHECK(!RunReader(reader, capture) && capture->Errors.size() == 1, "no file name: no error");

  // A reader that failed reads a good file again, and a failure after a success empties the output.
  reader->SetFileName((data + "/cube.off").c_str());
  CHECK(RunReader(reader, capture) && reader->GetOutput()->GetNumberOfCells() == 6, "good read after failures");
  ExpectBad("index_high_again.off", replaced(face0, "4 0 3 2 10"), face0Line, "failure after success");
}
} // namespace

int main(int argc, char* argv[])
{
  if (argc < 3)
  {
    std::cerr << "usage: TestOFFFragmentReader DATA_DIR SCRATCH_DIR" << std::endl;
    return 1;
  }
  scratch = argv[2];
  QuietOutputWindow();
  vtkNew<vtkOFFFragmentReader> theReader;
  vtkNew<MessageCapture> theCapture;
  reader = theReader;
  capture = theCapture;
  reader->AddObserver(vtkCommand::ErrorEvent, capture);
  reader->AddObserver(vtkCommand::WarningEvent, capture);
  TestCube(argv[1]);
  TestParts(argv[1]);
  TestVariants();
  TestMalformed(argv[1]);
  std::ostringstream os;
  reader->Print(os);
  CHECK(os.str().find("NumberOfMergedPoints") != std::string::npos, "PrintSelf");
  return Finish("TestOFFFragmentReader");
}
