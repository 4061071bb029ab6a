// vtkGmshSurfaceReader on the same hand-written cube in Gmsh 2.2 and 4.1 ASCII
// (data/cube22.msh, data/cube41.msh: six surfaces in three physical surfaces, plus a point, a
// line and a tetrahedron to skip, and a node only the tetrahedron uses) and on malformed
// variants of them: counts, tags, names, and errors that name the file and the line.
// Usage: TestGmshSurfaceReader DATA_DIR SCRATCH_DIR
#include "ReaderTestSupport.h"

#include "vtkGmshSurfaceReader.h"

#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"

namespace
{
// Owned by main (VTK objects must not outlive main as statics).
vtkGmshSurfaceReader* reader = nullptr;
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

size_t LineOf(const std::vector<std::string>& lines, const std::string& text, size_t from = 0)
{
  for (size_t i = from; i < lines.size(); ++i)
  {
    if (lines[i] == text)
    {
      return i;
    }
  }
  CHECK(false, "no line '" << text << "'");
  return 0;
}

std::string Replaced(std::vector<std::string> lines, size_t i, const std::string& text)
{
  lines[i] = text;
  return JoinLines(lines, lines.size());
}

std::string Removed(std::vector<std::string> lines, size_t from, size_t to)
{
  lines.erase(lines.begin() + static_cast<long>(from), lines.begin() + static_cast<long>(to) + 1);
  return JoinLines(lines, lines.size());
}

// What both files describe: nodes 1..8 are the corners of the unit cube, node 100 (the centre)
// belongs to the tetrahedron only; 10 triangles and 1 quadrangle on surfaces 1..6, oriented out.
void CheckCube(const std::string& file, double version)
{
  reader->SetFileName(file.c_str());
  CHECK(RunReader(reader, capture), file << " fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  CHECK(capture->Errors.empty() && capture->Warnings.empty(), "messages while reading " << file);
  CHECK(reader->GetFileVersion() == version, file << ": version " << reader->GetFileVersion());
  vtkPolyData* out = reader->GetOutput();
  CHECK(out->GetNumberOfPoints() == 8, file << ": " << out->GetNumberOfPoints() << " points");
  CHECK(reader->GetNumberOfUnusedPoints() == 1 && reader->GetNumberOfMergedPoints() == 0, file << ": unused/merged");
  CHECK(out->GetNumberOfCells() == 11 && out->GetNumberOfPolys() == 11, file << ": " << out->GetNumberOfCells() << " cells");
  CHECK(reader->GetNumberOfSkippedElements() == 3, file << ": skipped " << reader->GetNumberOfSkippedElements());
  vtkNew<vtkIdList> ids;
  out->GetCellPoints(2, ids);
  CHECK(ids->GetNumberOfIds() == 4, file << ": element 5 is not a quadrangle");
  // Points in node order: point 6 is node 7 = (1,1,1).
  double x[3];
  out->GetPoint(6, x);
  CHECK(x[0] == 1 && x[1] == 1 && x[2] == 1, file << ": point 6");
  std::string why;
  CHECK(ClosedAndCoherent(out, why), file << ": " << why);
  CHECK(std::fabs(EnclosedVolume(out) - 1.0) < 1e-15, file << ": volume " << EnclosedVolume(out));
  CHECK(IntValues(out, "EntityTag") == (std::vector<int>{ 1, 1, 2, 3, 3, 4, 4, 5, 5, 6, 6 }), file << ": EntityTag");
  CHECK(IntValues(out, "PhysicalTag") == (std::vector<int>{ 1, 1, 2, 3, 3, 3, 3, 3, 3, 3, 3 }), file << ": PhysicalTag");
  CHECK(IntValues(out, "FragmentId") == (std::vector<int>{ 0, 0, 1, 2, 2, 2, 2, 2, 2, 2, 2 }), file << ": FragmentId");
  CHECK(reader->GetNumberOfFragments() == 3, file << ": fragments");
  for (const char* name : { "EntityTag", "PhysicalTag", "FragmentId" })
  {
    vtkDataArray* a = out->GetCellData()->GetArray(name);
    CHECK(a && a->GetDataType() == VTK_INT, file << ": " << name << " is not Int32");
  }
  CHECK(!out->GetCellData()->GetArray("RegionPositive"), file << ": region arrays present");
  vtkStringArray* names = vtkStringArray::SafeDownCast(out->GetFieldData()->GetAbstractArray("FragmentName"));
  CHECK(names && names->GetNumberOfValues() == 3 && names->GetValue(0) == "bottom" &&
      names->GetValue(1) == "top" && names->GetValue(2) == "the sides",
    file << ": FragmentName");
  CHECK(vtkGmshSurfaceReader::CanReadFile(file.c_str()) == 1, "CanReadFile(" << file << ")");
}

void TestGood(const std::string& data)
{
  CheckCube(data + "/cube22.msh", 2.2);
  CheckCube(data + "/cube41.msh", 4.1);
  CHECK(vtkGmshSurfaceReader::CanReadFile((data + "/cube.off").c_str()) == 0, "CanReadFile(cube.off)");

  // 2.2 without physical groups (tag 0): FragmentId from the entities, no PhysicalTag.
  std::vector<std::string> lines = SplitLines(ReadText(data + "/cube22.msh"));
  for (std::string& l : lines)
  {
    // "N 2 2 P E ..." and "N 3 2 P E ...": set P to 0.
    if (l.size() > 8 && l.find(" 2 2 ") != std::string::npos && l.find(" 2 2 ") < 3)
    {
      l.replace(l.find(" 2 2 ") + 5, 1, "0");
    }
    else if (l.rfind("5 3 2 2 ", 0) == 0)
    {
      l = "5 3 2 0 2 5 6 7 8";
    }
  }
  reader->SetFileName(Scratch("nophys22.msh", JoinLines(lines, lines.size())).c_str());
  CHECK(RunReader(reader, capture), "nophys22.msh fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  vtkPolyData* out = reader->GetOutput();
  CHECK(!out->GetCellData()->GetArray("PhysicalTag") && !out->GetFieldData()->GetAbstractArray("FragmentName"),
    "nophys22: PhysicalTag present");
  CHECK(IntValues(out, "FragmentId") == (std::vector<int>{ 0, 0, 1, 2, 2, 3, 3, 4, 4, 5, 5 }), "nophys22: FragmentId");
  CHECK(reader->GetNumberOfFragments() == 6, "nophys22: fragments");

  // 2.2: an element listed again (another physical group) is read once; $Nodes may follow
  // $Elements; unknown sections are skipped.
  std::vector<std::string> l22 = SplitLines(ReadText(data + "/cube22.msh"));
  const size_t nodes = LineOf(l22, "$Nodes"), endNodes = LineOf(l22, "$EndNodes");
  const size_t elements = LineOf(l22, "$Elements"), endElements = LineOf(l22, "$EndElements");
  std::vector<std::string> moved(l22.begin(), l22.begin() + static_cast<long>(nodes));
  moved.push_back("$Comments");
  moved.push_back("anything at all, 1 2 3");
  moved.push_back("$EndComments");
  moved.insert(moved.end(), l22.begin() + static_cast<long>(elements), l22.begin() + static_cast<long>(endElements));
  moved[moved.size() - 14 - 1] = "15"; // the element count line
  moved.push_back("3 2 2 3 1 1 4 3");  // element 3 again, in physical group 3
  moved.push_back("$EndElements");
  moved.insert(moved.end(), l22.begin() + static_cast<long>(nodes), l22.begin() + static_cast<long>(endNodes) + 1);
  reader->SetFileName(Scratch("reordered22.msh", JoinLines(moved, moved.size())).c_str());
  CHECK(RunReader(reader, capture), "reordered22.msh fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  CHECK(reader->GetOutput()->GetNumberOfCells() == 11 &&
      IntValues(reader->GetOutput(), "PhysicalTag") == (std::vector<int>{ 1, 1, 2, 3, 3, 3, 3, 3, 3, 3, 3 }),
    "reordered22: the repeated element");

  // 4.1 whose surfaces carry no physical tag: FragmentId from the entity tags.
  std::vector<std::string> l41 = SplitLines(ReadText(data + "/cube41.msh"));
  for (const char* s : { "1 0 0 0 1 1 0 1 1 0", "2 0 0 1 1 1 1 1 2 0", "3 0 0 0 1 0 1 1 3 0",
         "4 1 0 0 1 1 1 1 3 0", "5 0 1 0 1 1 1 1 3 0", "6 0 0 0 0 1 1 1 3 0" })
  {
    size_t i = LineOf(l41, s);
    l41[i] = l41[i].substr(0, l41[i].size() - 5) + "0 0";
  }
  reader->SetFileName(Scratch("nophys41.msh", JoinLines(l41, l41.size())).c_str());
  CHECK(RunReader(reader, capture), "nophys41.msh fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  CHECK(!reader->GetOutput()->GetCellData()->GetArray("PhysicalTag") &&
      IntValues(reader->GetOutput(), "FragmentId") == (std::vector<int>{ 0, 0, 1, 2, 2, 3, 3, 4, 4, 5, 5 }),
    "nophys41: FragmentId from entities");
}

void TestMalformed(const std::string& data)
{
  for (const char* name : { "cube22", "cube41" })
  {
    const std::string good = ReadText(data + "/" + name + ".msh");
    ExpectEveryCorruptionFails(reader, capture, setName, good, false,
      [name](const std::string& tag, const std::string& text) {
        std::string path = Scratch(std::string(name) + "." + tag + ".msh", text);
        return std::make_pair(path, path);
      },
      [](size_t) { return false; }, std::string(name) + ".msh");
  }
  auto at = [](size_t i) { return static_cast<long long>(i) + 1; };
  const std::vector<std::string> l22 = SplitLines(ReadText(data + "/cube22.msh"));
  const std::vector<std::string> l41 = SplitLines(ReadText(data + "/cube41.msh"));
  const size_t v22 = LineOf(l22, "2.2 0 8"), v41 = LineOf(l41, "4.1 0 8");
  ExpectBad("binary22.msh", Replaced(l22, v22, "2.2 1 8"), at(v22), "binary 2.2");
  ExpectBad("binary41.msh", Replaced(l41, v41, "4.1 1 8") + std::string("\x01\x00\x00\x00", 4), at(v41), "binary 4.1");
  ExpectBad("version40.msh", Replaced(l41, v41, "4 0 8"), at(v41), "version 4.0");
  ExpectBad("version3.msh", Replaced(l22, v22, "3.0 0 8"), at(v22), "version 3");
  const size_t tri22 = LineOf(l22, "3 2 2 1 1 1 4 3"), tet22 = LineOf(l22, "14 4 2 10 1 1 2 3 100");
  ExpectBad("node_undefined22.msh", Replaced(l22, tri22, "3 2 2 1 1 1 4 999"), at(tri22), "node 999 of 2.2");
  ExpectBad("tri_short22.msh", Replaced(l22, tri22, "3 2 2 1 1 1 4"), at(tri22), "triangle with 2 nodes");
  ExpectBad("tet_short22.msh", Replaced(l22, tet22, "14 4 2 10 1 1 2 3"), at(tet22), "tetrahedron with 3 nodes");
  ExpectBad("ntags22.msh", Replaced(l22, tri22, "3 2 9 1 1 1 4 3"), at(tri22), "9 tags declared");
  const size_t count22 = LineOf(l22, "14");
  ExpectBad("more_elements22.msh", Replaced(l22, count22, "15"), at(LineOf(l22, "$EndElements")), "element count too large");
  ExpectBad("fewer_elements22.msh", Replaced(l22, count22, "13"), at(LineOf(l22, "$EndElements") - 1), "element count too small");
  const size_t node22 = LineOf(l22, "5 0 0 1");
  ExpectBad("dup_node22.msh", Replaced(l22, node22, "4 0 0 1"), at(node22), "node 4 twice");
  ExpectBad("no_nodes22.msh", Removed(l22, LineOf(l22, "$Nodes"), LineOf(l22, "$EndNodes")),
    at(l22.size() - (LineOf(l22, "$EndNodes") - LineOf(l22, "$Nodes") + 1)), "no $Nodes");
  ExpectBad("no_elements22.msh", Removed(l22, LineOf(l22, "$Elements"), LineOf(l22, "$EndElements")),
    at(l22.size() - (LineOf(l22, "$EndElements") - LineOf(l22, "$Elements") + 1)), "no $Elements");
  ExpectBad("no_format.msh", Removed(l22, 0, 2), 1, "no $MeshFormat");
  ExpectBad("name_unquoted22.msh", Replaced(l22, LineOf(l22, "2 2 \"top\""), "2 2 top"), at(LineOf(l22, "2 2 \"top\"")), "unquoted name");

  const size_t tri41 = LineOf(l41, "3 1 4 3");
  ExpectBad("node_undefined41.msh", Replaced(l41, tri41, "3 1 4 999"), at(tri41), "node 999 of 4.1");
  ExpectBad("tri_long41.msh", Replaced(l41, tri41, "3 1 4 3 2"), at(tri41), "triangle with 4 nodes");
  const size_t head41 = LineOf(l41, "3 9 1 100");
  ExpectBad("node_count41.msh", Replaced(l41, head41, "3 10 1 100"), at(head41), "node count 10 of 9");
  const size_t ehead41 = LineOf(l41, "9 14 1 14");
  ExpectBad("element_count41.msh", Replaced(l41, ehead41, "9 15 1 14"), at(ehead41), "element count 15 of 14");
  const size_t block41 = LineOf(l41, "2 1 1 7");
  ExpectBad("block_count41.msh", Replaced(l41, block41, "2 1 1 8"), -1, "node block with 8 of 7 nodes");
  const size_t param41 = LineOf(l41, "1 0 0 0 0");
  ExpectBad("param41.msh", Replaced(l41, param41, "1 0 0 0"), at(param41), "parametric node without u v");
  const size_t ent41 = LineOf(l41, "3 0 0 0 1 0 1 1 3 0");
  ExpectBad("entity41.msh", Replaced(l41, ent41, "3 0 0 0 1 0 1 2 3 0"), at(ent41), "entity with 2 physical tags declared, 1 given");
  ExpectBad("partitioned41.msh", Replaced(l41, LineOf(l41, "$Entities"), "$PartitionedEntities"),
    at(LineOf(l41, "$Entities")), "partitioned");
  ExpectBad("unterminated.msh", JoinLines(l22, 3) + "$Comments\nno end\n", at(5), "unknown section without end");
  ExpectBad("empty.msh", "", 1, "empty file");
  ExpectBad("stl.msh", "solid x\nendsolid x\n", 1, "not a .msh");
  const std::string missing = scratch + "/does_not_exist.msh";
  std::remove(missing.c_str());
  ExpectFailure(reader, capture, setName, missing, missing, 0, "missing file");
  CheckCube(data + "/cube41.msh", 4.1); // the reader recovers
}
} // namespace

int main(int argc, char* argv[])
{
  if (argc < 3)
  {
    std::cerr << "usage: TestGmshSurfaceReader DATA_DIR SCRATCH_DIR" << std::endl;
    return 1;
  }
  scratch = argv[2];
  QuietOutputWindow();
  vtkNew<vtkGmshSurfaceReader> theReader;
  vtkNew<MessageCapture> theCapture;
  reader = theReader;
  capture = theCapture;
  reader->AddObserver(vtkCommand::ErrorEvent, capture);
  reader->AddObserver(vtkCommand::WarningEvent, capture);
  TestGood(argv[1]);
  TestMalformed(argv[1]);
  std::ostringstream os;
  reader->Print(os);
  CHECK(os.str().find("NumberOfSkippedElements") != std::string::npos, "PrintSelf");
  return Finish("TestGmshSurfaceReader");
}
