// vtkOFFFragmentReader on the original OFF files of the shared corpus (shared/data/orig/), each
// compared with the corpus's own conversion of it (NAME.vtp, NAME.json, made by an independent
// Python converter): the same points in the same order, bit for bit, the same triangles, the
// number of merged and dropped vertices the sidecar reports, and one fragment per connected
// component as the sidecar's analysis counts them. Exits 77 when the corpus is absent.
// Usage: TestOFFFragmentReaderSharedData SHARED_DATA_DIR
#include "ReaderTestSupport.h"

#include "vtkOFFFragmentReader.h"

#include "vtkCellData.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkXMLPolyDataReader.h"

#include <sys/stat.h>

namespace
{
// The integer after `"key": ` in a JSON text (the sidecars are written one key per line),
// searching from `after` when given; -1 if absent.
long long JsonInt(const std::string& json, const std::string& key, const std::string& after = "")
{
  size_t from = after.empty() ? 0 : json.find(after);
  if (from == std::string::npos)
  {
    return -1;
  }
  size_t at = json.find("\"" + key + "\": ", from);
  return at == std::string::npos ? -1 : std::atoll(json.c_str() + at + key.size() + 4);
}

// The number N in a sidecar problem "...has N <what>...", 0 if there is no such problem.
long long ProblemCount(const std::string& json, const std::string& what)
{
  size_t at = json.find(" " + what);
  if (at == std::string::npos)
  {
    return 0;
  }
  size_t start = json.rfind(' ', at - 1);
  return std::atoll(json.c_str() + start + 1);
}

void Compare(const std::string& dir, const std::string& off, const std::string& model)
{
  vtkNew<vtkOFFFragmentReader> reader;
  vtkNew<MessageCapture> capture;
  reader->AddObserver(vtkCommand::ErrorEvent, capture);
  reader->SetFileName((dir + "/orig/" + off).c_str());
  CHECK(RunReader(reader, capture), off << " fails: " << (capture->Errors.empty() ? "" : capture->Errors[0]));
  vtkPolyData* got = reader->GetOutput();

  vtkNew<vtkXMLPolyDataReader> xml;
  xml->SetFileName((dir + "/" + model + ".vtp").c_str());
  xml->Update();
  vtkPolyData* ref = xml->GetOutput();
  const std::string json = ReadText(dir + "/" + model + ".json");
  CHECK(ref->GetNumberOfPoints() > 0 && !json.empty(), model << ": reference not read");

  CHECK(got->GetNumberOfPoints() == ref->GetNumberOfPoints() &&
      got->GetNumberOfPoints() == JsonInt(json, "n_points"),
    off << ": " << got->GetNumberOfPoints() << " points, the reference has " << ref->GetNumberOfPoints());
  CHECK(got->GetNumberOfCells() == ref->GetNumberOfCells() &&
      got->GetNumberOfCells() == JsonInt(json, "n_triangles"),
    off << ": " << got->GetNumberOfCells() << " cells, the reference has " << ref->GetNumberOfCells());
  vtkIdType differentPoints = 0, differentCells = 0;
  for (vtkIdType p = 0; p < std::min(got->GetNumberOfPoints(), ref->GetNumberOfPoints()); ++p)
  {
    double a[3], b[3];
    got->GetPoint(p, a);
    ref->GetPoint(p, b);
    differentPoints += (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]) ? 1 : 0;
  }
  vtkNew<vtkIdList> ga, rb;
  for (vtkIdType c = 0; c < std::min(got->GetNumberOfCells(), ref->GetNumberOfCells()); ++c)
  {
    got->GetCellPoints(c, ga);
    ref->GetCellPoints(c, rb);
    bool same = ga->GetNumberOfIds() == rb->GetNumberOfIds();
    for (vtkIdType k = 0; same && k < ga->GetNumberOfIds(); ++k)
    {
      same = ga->GetId(k) == rb->GetId(k);
    }
    differentCells += same ? 0 : 1;
  }
  CHECK(differentPoints == 0, off << ": " << differentPoints << " points differ from " << model << ".vtp");
  CHECK(differentCells == 0, off << ": " << differentCells << " cells differ from " << model << ".vtp");
  const long long merged = ProblemCount(json, "duplicated vertices");
  const long long unused = ProblemCount(json, "vertices used by no face");
  CHECK(reader->GetNumberOfMergedPoints() == merged,
    off << ": merged " << reader->GetNumberOfMergedPoints() << ", the sidecar says " << merged);
  CHECK(reader->GetNumberOfUnusedPoints() == unused,
    off << ": unused " << reader->GetNumberOfUnusedPoints() << ", the sidecar says " << unused);
  const long long components = JsonInt(json, "components", "\"analysis\"");
  CHECK(components > 0 && reader->GetNumberOfFragments() == components,
    off << ": " << reader->GetNumberOfFragments() << " fragments, the sidecar counts " << components << " components");
  vtkDataArray* frag = got->GetCellData()->GetArray("FragmentId");
  CHECK(frag && frag->GetRange()[0] == 0 && frag->GetRange()[1] == components - 1, off << ": FragmentId range");
  CHECK(!got->GetCellData()->GetArray("RegionPositive"), off << ": region arrays present");
  std::cout << off << " -> " << got->GetNumberOfPoints() << " points, " << got->GetNumberOfCells()
            << " triangles, " << reader->GetNumberOfFragments() << " fragment(s), "
            << reader->GetNumberOfMergedPoints() << " merged, " << reader->GetNumberOfUnusedPoints()
            << " unused: matches " << model << ".vtp" << std::endl;
}
} // namespace

int main(int argc, char* argv[])
{
  struct stat st;
  if (argc < 2 || stat((std::string(argv[1]) + "/orig").c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
  {
    std::cout << "skipped: the shared corpus (" << (argc > 1 ? argv[1] : "?")
              << "/orig) is not there" << std::endl;
    return 77;
  }
  QuietOutputWindow();
  const std::string dir = argv[1];
  const std::pair<const char*, const char*> models[] = { { "elephant.off", "elephant" },
    { "fandisk.off", "fandisk" }, { "knot1.off", "knot1" }, { "couplingdown.off", "couplingdown" },
    { "ellipe0.003.off", "ellipe0.003" }, { "bear.off", "bear" },
    { "elephant-with-holes.off", "bad_elephant-with-holes" }, { "cube-ouvert.off", "bad_cube-ouvert" },
    { "cow.off", "bad_cow" } };
  for (const auto& m : models)
  {
    Compare(dir, m.first, m.second);
  }
  return Finish("TestOFFFragmentReaderSharedData");
}
