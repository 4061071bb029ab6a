#include "vtkOFFFragmentReader.h"

#include "fragmeshReaderSupport.h"

#include "vtkCellData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"

#include <numeric>

vtkStandardNewMacro(vtkOFFFragmentReader);

namespace
{
using fragmesh_readers::LineReader;

constexpr const char* FragmentIdName = "FragmentId";

// The header keyword is [ST][C][N][4][n]OFF. Returns false if `word` is not one; throws for
// the variants this reader does not handle.
bool ParseKeyword(const LineReader& in, std::string_view word)
{
  if (word.size() < 3 || word.substr(word.size() - 3) != "OFF")
  {
    return false;
  }
  std::string_view prefix = word.substr(0, word.size() - 3);
  if (prefix.substr(0, 2) == "ST")
  {
    prefix.remove_prefix(2);
  }
  if (!prefix.empty() && prefix[0] == 'C')
  {
    prefix.remove_prefix(1);
  }
  if (!prefix.empty() && prefix[0] == 'N')
  {
    prefix.remove_prefix(1);
  }
  if (!prefix.empty() && (prefix[0] == '4' || prefix[0] == 'n'))
  {
    in.Fail("'" + std::string(word) + "': only 3D OFF files are supported (no 4OFF or nOFF)");
  }
  if (!prefix.empty())
  {
    in.Fail("unknown OFF header keyword '" + LineReader::Shown(word) + "'");
  }
  return true;
}

// Each connected component of faces (through shared edges) is one fragment; fragments are
// numbered in the order of their first face.
std::vector<int> EdgeComponents(vtkPolyData* surface, int& count)
{
  vtkCellArray* polys = surface->GetPolys();
  const vtkIdType nf = polys->GetNumberOfCells();
  struct Edge
  {
    vtkIdType a, b, face;
  };
  std::vector<Edge> edges;
  edges.reserve(static_cast<size_t>(polys->GetNumberOfConnectivityIds()));
  vtkIdType npts;
  const vtkIdType* pts;
  for (vtkIdType f = 0; f < nf; ++f)
  {
    polys->GetCellAtId(f, npts, pts);
    for (vtkIdType k = 0; k < npts; ++k)
    {
      vtkIdType a = pts[k], b = pts[(k + 1) % npts];
      edges.push_back({ std::min(a, b), std::max(a, b), f });
    }
  }
  std::sort(edges.begin(), edges.end(),
    [](const Edge& u, const Edge& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });

  std::vector<vtkIdType> parent(static_cast<size_t>(nf));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](vtkIdType x) {
    while (parent[x] != x)
    {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  for (size_t k = 1; k < edges.size(); ++k)
  {
    if (edges[k].a == edges[k - 1].a && edges[k].b == edges[k - 1].b)
    {
      vtkIdType r = find(edges[k].face), s = find(edges[k - 1].face);
      if (r != s)
      {
        parent[std::max(r, s)] = std::min(r, s);
      }
    }
  }
  std::vector<int> idOfRoot(static_cast<size_t>(nf), -1);
  std::vector<int> fragment(static_cast<size_t>(nf));
  count = 0;
  for (vtkIdType f = 0; f < nf; ++f)
  {
    vtkIdType r = find(f);
    if (idOfRoot[r] < 0)
    {
      idOfRoot[r] = count++;
    }
    fragment[f] = idOfRoot[r];
  }
  return fragment;
}

// Numbers after the leading ones (colours, normals...) must still be numbers.
void CheckTrailingNumbers(const LineReader& in, size_t from, const std::string& what)
{
  for (size_t i = from; i < in.Size(); ++i)
  {
    in.Real(i, what);
  }
}
} // namespace

vtkOFFFragmentReader::vtkOFFFragmentReader()
{
  this->SetNumberOfOutputPorts(1);
}

vtkOFFFragmentReader::~vtkOFFFragmentReader() = default;

int vtkOFFFragmentReader::CanReadFile(const char* fileName)
{
  return fragmesh_readers::FirstLinePasses(fileName, true, [](const LineReader& in) {
    const std::string_view w = in.Token(0);
    return w.size() >= 3 && w.substr(w.size() - 3) == "OFF";
  });
}

void vtkOFFFragmentReader::ReadFile(const std::string& path, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  LineReader in(path, true);
  in.SetProgress(fragmesh_readers::ParseProgress(this));

  in.Require("the OFF header");
  size_t first = 0;
  if (ParseKeyword(in, in.Token(0)))
  {
    if (in.Size() > 1 && in.Token(1) == "BINARY")
    {
      in.Fail("binary OFF is not supported, only ASCII");
    }
    first = 1;
    if (in.Size() == 1)
    {
      in.Require("the vertex, face and edge counts");
      first = 0;
    }
  }
  else if (long long unused = 0; in.Size() > 3 || !LineReader::ParseInt(in.Token(0), unused))
  {
    in.Fail("not an OFF file: expected a header keyword (OFF, COFF, NOFF...) or the counts, found '" +
      LineReader::Shown(in.Token(0)) + "'");
  }
  // The edge count is optional and means nothing.
  if (in.Size() - first < 2 || in.Size() - first > 3)
  {
    in.Fail("expected the vertex, face and edge counts, found " +
      std::to_string(in.Size() - first) + " values");
  }
  const long long nv = in.Count(first, "vertex count");
  const long long nf = in.Count(first + 1, "face count");
  if (in.Size() - first == 3)
  {
    in.Count(first + 2, "edge count");
  }

  std::vector<double> xyz;
  for (long long v = 0; v < nv; ++v)
  {
    const std::string what = "vertex " + std::to_string(v);
    in.Require(what + " (the header declares " + std::to_string(nv) + " vertices)");
    in.ExpectTokens(3, std::numeric_limits<size_t>::max(), what);
    for (size_t c = 0; c < 3; ++c)
    {
      xyz.push_back(in.Real(c, what));
    }
    CheckTrailingNumbers(in, 3, what);
  }

  fragmesh_readers::RawPolygons polys;
  std::vector<vtkIdType> corners;
  for (long long f = 0; f < nf; ++f)
  {
    const std::string what = "face " + std::to_string(f);
    in.Require(what + " (the header declares " + std::to_string(nf) + " faces)");
    const long long n = in.Count(0, what + " corner count");
    if (n < 3)
    {
      in.Fail(what + " has " + std::to_string(n) + " corners; a face needs at least 3");
    }
    // A face line may end with a colour: a colour-map index, RGB or RGBA.
    const size_t extra = in.Size() - 1 < static_cast<size_t>(n) ? 0 : in.Size() - 1 - n;
    if (in.Size() - 1 < static_cast<size_t>(n) || extra == 2 || extra > 4)
    {
      in.Fail(what + " declares " + std::to_string(n) + " corners but the line holds " +
        std::to_string(in.Size() - 1) + " values after the count");
    }
    corners.clear();
    for (long long k = 0; k < n; ++k)
    {
      long long idx = in.Int(1 + k, what + " corner " + std::to_string(k));
      if (idx < 0 || idx >= nv)
      {
        in.Fail(what + " corner " + std::to_string(k) + ": vertex index " + std::to_string(idx) +
          " is out of range (the file has " + std::to_string(nv) + " vertices)");
      }
      corners.push_back(static_cast<vtkIdType>(idx));
    }
    CheckTrailingNumbers(in, 1 + n, what + " colour");
    polys.Add(corners);
  }
  if (in.Next())
  {
    in.Fail("unexpected data after the last face (the header declares " + std::to_string(nv) +
      " vertices and " + std::to_string(nf) + " faces)");
  }

  vtkNew<vtkPolyData> result;
  fragmesh_readers::CompactResult c = fragmesh_readers::CompactSurface(xyz, polys, result);
  int nfrag = 0;
  std::vector<int> fragment = EdgeComponents(result, nfrag);
  fragmesh_readers::AddCellArray(result, FragmentIdName, fragment);
  result->GetCellData()->SetActiveScalars(FragmentIdName);

  output->ShallowCopy(result);
  this->NumberOfMergedPoints = c.Merged;
  this->NumberOfUnusedPoints = c.Unused;
  this->NumberOfFragments = nfrag;
}
