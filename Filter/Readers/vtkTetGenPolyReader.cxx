#include "vtkTetGenPolyReader.h"

#include "fragmeshReaderSupport.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include <cctype>

vtkStandardNewMacro(vtkTetGenPolyReader);

namespace
{
using fragmesh_readers::LineReader;

constexpr const char* FragmentIdName = "FragmentId";
constexpr const char* FacetMarkerName = "FacetMarker";
constexpr const char* RegionIdName = "RegionId";
constexpr const char* IsHoleName = "IsHole";
constexpr const char* MaxVolumeName = "MaxVolume";
// TetGen reads a non-positive volume constraint as "none".
constexpr double NoVolumeConstraint = -1.0;

std::string LowerExtension(const std::string& path)
{
  size_t dot = path.find_last_of('.');
  size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
  {
    return std::string();
  }
  std::string ext = path.substr(dot);
  for (char& c : ext)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return ext;
}

std::string NodeFileOf(const std::string& path)
{
  size_t dot = path.find_last_of('.');
  size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
  {
    return path + ".node";
  }
  return path.substr(0, dot) + ".node";
}

struct Nodes
{
  std::vector<double> Xyz;
  long long Base = 0; // number of the first node (0 or 1)
  long long Count() const { return static_cast<long long>(this->Xyz.size() / 3); }
};

// The node list header is on the current line: <#nodes> [dim] [#attributes] [markers].
// Returns the node count (the nodes follow it, unless it is 0).
long long ReadNodeList(LineReader& in, Nodes& nodes)
{
  in.ExpectTokens(1, 4, "node list header");
  const long long n = in.Count(0, "node count");
  if (in.Size() > 1 && in.Int(1, "dimension") != 3)
  {
    in.Fail("dimension " + std::string(in.Token(1)) + ": only 3D files are supported");
  }
  const long long nattr = in.Size() > 2 ? in.Count(2, "node attribute count") : 0;
  const long long nmark = in.Size() > 3 ? in.Count(3, "node boundary marker flag") : 0;
  if (nmark > 1)
  {
    in.Fail("node boundary marker flag must be 0 or 1, found " + std::to_string(nmark));
  }
  if (nattr > 1000)
  {
    in.Fail("node attribute count " + std::to_string(nattr) + " is out of range");
  }
  const size_t width = static_cast<size_t>(4 + nattr + nmark);
  for (long long k = 0; k < n; ++k)
  {
    // Nodes are named by the number they should carry: the first one's, then consecutive.
    const std::string what = "node " + std::to_string((k == 0 ? 0 : nodes.Base) + k);
    in.Require(what + " (the node list declares " + std::to_string(n) + " nodes)");
    in.ExpectTokens(width, width, what);
    long long number = in.Int(0, what + " number");
    if (k == 0)
    {
      if (number != 0 && number != 1)
      {
        in.Fail("the first node is numbered " + std::to_string(number) +
          "; node numbering must start at 0 or 1");
      }
      nodes.Base = number;
    }
    else if (number != nodes.Base + k)
    {
      in.Fail("node " + std::to_string(number) + " is out of sequence: expected node " +
        std::to_string(nodes.Base + k) + " (nodes must be numbered consecutively)");
    }
    for (size_t c = 1; c < width; ++c)
    {
      double v = in.Real(c, what);
      if (c <= 3)
      {
        nodes.Xyz.push_back(v);
      }
    }
  }
  return n;
}

// The index of a node referred to by its number on the current line.
vtkIdType NodeIndex(const LineReader& in, size_t token, const Nodes& nodes, const std::string& what)
{
  long long number = in.Int(token, what);
  if (number < nodes.Base || number >= nodes.Base + nodes.Count())
  {
    std::ostringstream os;
    os << what << ": node " << number << " is out of range (nodes are numbered " << nodes.Base
       << " to " << nodes.Base + nodes.Count() - 1 << ")";
    in.Fail(os.str());
  }
  return static_cast<vtkIdType>(number - nodes.Base);
}

struct Seeds
{
  std::vector<double> Xyz;
  std::vector<int> RegionId;
  std::vector<int> IsHole;
  std::vector<double> MaxVolume;
};

// <#holes> then "<hole #> <x> <y> <z>" lines. The list may be absent at the end of the file.
void ReadVolumeHoles(LineReader& in, Seeds& seeds)
{
  if (!in.Next())
  {
    return;
  }
  in.ExpectTokens(1, 1, "volume hole count");
  const long long n = in.Count(0, "volume hole count");
  for (long long k = 0; k < n; ++k)
  {
    const std::string what = "volume hole " + std::to_string(k);
    in.Require(what + " (the hole list declares " + std::to_string(n) + " holes)");
    in.ExpectTokens(4, 4, what);
    in.Int(0, what + " number");
    for (size_t c = 1; c <= 3; ++c)
    {
      seeds.Xyz.push_back(in.Real(c, what));
    }
    seeds.RegionId.push_back(-1);
    seeds.IsHole.push_back(1);
    seeds.MaxVolume.push_back(NoVolumeConstraint);
  }
}

// <#regions> then "<region #> <x> <y> <z> <attribute> [<max volume>]" lines; may be absent.
void ReadRegions(LineReader& in, Seeds& seeds)
{
  if (!in.Next())
  {
    return;
  }
  in.ExpectTokens(1, 1, "region count");
  const long long n = in.Count(0, "region count");
  for (long long k = 0; k < n; ++k)
  {
    const std::string what = "region " + std::to_string(k);
    in.Require(what + " (the region list declares " + std::to_string(n) + " regions)");
    in.ExpectTokens(5, 6, what);
    in.Int(0, what + " number");
    for (size_t c = 1; c <= 3; ++c)
    {
      seeds.Xyz.push_back(in.Real(c, what));
    }
    const double attribute = in.Real(4, what + " attribute");
    if (attribute != std::floor(attribute) || std::fabs(attribute) > 2147483647.0)
    {
      in.Fail(what + ": the region attribute " + std::string(in.Token(4)) +
        " is not a 32-bit integer (it becomes the RegionId)");
    }
    seeds.RegionId.push_back(static_cast<int>(attribute));
    seeds.IsHole.push_back(0);
    const double volume = in.Size() > 5 ? in.Real(5, what + " volume constraint") : 0.0;
    seeds.MaxVolume.push_back(volume > 0 ? volume : NoVolumeConstraint);
  }
}

vtkSmartPointer<vtkPolyData> SeedPolyData(const Seeds& seeds)
{
  auto out = vtkSmartPointer<vtkPolyData>::New();
  const vtkIdType n = static_cast<vtkIdType>(seeds.RegionId.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkIntArray> region, hole;
  vtkNew<vtkDoubleArray> volume;
  region->SetName(RegionIdName);
  hole->SetName(IsHoleName);
  volume->SetName(MaxVolumeName);
  for (vtkIdType k = 0; k < n; ++k)
  {
    points->InsertNextPoint(&seeds.Xyz[3 * k]);
    verts->InsertNextCell(1, &k);
    region->InsertNextValue(seeds.RegionId[k]);
    hole->InsertNextValue(seeds.IsHole[k]);
    volume->InsertNextValue(seeds.MaxVolume[k]);
  }
  out->SetPoints(points);
  out->SetVerts(verts);
  out->GetPointData()->AddArray(region);
  out->GetPointData()->AddArray(hole);
  out->GetPointData()->AddArray(volume);
  out->GetPointData()->SetActiveScalars(RegionIdName);
  return out;
}
} // namespace

vtkTetGenPolyReader::vtkTetGenPolyReader()
{
  this->SetNumberOfOutputPorts(2);
}

vtkTetGenPolyReader::~vtkTetGenPolyReader() = default;

void vtkTetGenPolyReader::ResetOutcome()
{
  this->NumberOfSkippedPolygons = 0;
  this->NumberOfFacetHoles = 0;
}

int vtkTetGenPolyReader::CanReadFile(const char* fileName)
{
  if (!fileName)
  {
    return 0;
  }
  std::string ext = LowerExtension(fileName);
  if (ext != ".poly" && ext != ".smesh")
  {
    return 0;
  }
  std::ifstream f(fileName);
  return f.good() ? 1 : 0;
}

void vtkTetGenPolyReader::ReadFile(const std::string& path, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  vtkPolyData* seedOutput = vtkPolyData::GetData(outputVector, 1);
  const bool smesh = LowerExtension(path) == ".smesh";
  const auto progress = fragmesh_readers::ParseProgress(this);
  LineReader in(path, true);
  in.SetProgress(progress);

  Nodes nodes;
  in.Require("the node list header");
  if (ReadNodeList(in, nodes) == 0)
  {
    LineReader nodeFile(NodeFileOf(path), true);
    nodeFile.SetProgress(progress);
    nodeFile.Require("the node list header");
    ReadNodeList(nodeFile, nodes);
    if (nodeFile.Next())
    {
      nodeFile.Fail("unexpected data after the last node");
    }
  }

  in.Require("the facet list header");
  in.ExpectTokens(1, 2, "facet list header");
  const long long nfacets = in.Count(0, "facet count");
  const long long markers = in.Size() > 1 ? in.Count(1, "facet boundary marker flag") : 0;
  if (markers > 1)
  {
    in.Fail("facet boundary marker flag must be 0 or 1, found " + std::to_string(markers));
  }

  fragmesh_readers::RawPolygons polys;
  std::vector<int> polygonMarker;
  std::vector<vtkIdType> corners;
  // Reads "<#corners> <corner>..." from the current line, starting at token `at`.
  auto readPolygon = [&](size_t at, const std::string& what) {
    const long long n = in.Count(at, what + " corner count");
    if (in.Size() < at + 1 + static_cast<size_t>(n))
    {
      in.Fail(what + " declares " + std::to_string(n) + " corners but the line holds " +
        std::to_string(in.Size() - at - 1));
    }
    corners.clear();
    for (long long k = 0; k < n; ++k)
    {
      corners.push_back(NodeIndex(in, at + 1 + k, nodes, what + " corner " + std::to_string(k)));
    }
    return static_cast<size_t>(at + 1 + n);
  };

  for (long long f = 0; f < nfacets; ++f)
  {
    const std::string facet = "facet " + std::to_string(f);
    in.Require(facet + " (the facet list declares " + std::to_string(nfacets) + " facets)");
    if (smesh)
    {
      // <#corners> <corner>... [marker]
      size_t end = readPolygon(0, facet);
      if (in.Size() > end + static_cast<size_t>(markers))
      {
        in.Fail(facet + ": " + std::to_string(in.Size() - end) +
          " values after the corners, expected " + (markers ? "at most 1 (the marker)" : "none"));
      }
      int marker = in.Size() > end
        ? fragmesh_readers::TagValue(in, in.Int(end, facet + " marker"), "facet marker")
        : 0;
      if (corners.size() < 3)
      {
        ++this->NumberOfSkippedPolygons;
        continue;
      }
      polys.Add(corners);
      polygonMarker.push_back(marker);
      continue;
    }
    // <#polygons> [#holes] [marker], then the polygons, then the hole points.
    in.ExpectTokens(1, 2 + static_cast<size_t>(markers), facet + " header");
    const long long npoly = in.Count(0, facet + " polygon count");
    const long long nholes = in.Size() > 1 ? in.Count(1, facet + " hole count") : 0;
    const int marker = in.Size() > 2
      ? fragmesh_readers::TagValue(in, in.Int(2, facet + " marker"), "facet marker")
      : 0;
    for (long long p = 0; p < npoly; ++p)
    {
      const std::string what = facet + " polygon " + std::to_string(p);
      in.Require(what + " (the facet declares " + std::to_string(npoly) + " polygons)");
      size_t end = readPolygon(0, what);
      if (in.Size() != end)
      {
        in.Fail(what + " declares " + std::to_string(corners.size()) +
          " corners but the line holds " + std::to_string(in.Size() - 1));
      }
      if (corners.size() < 3)
      {
        ++this->NumberOfSkippedPolygons;
        continue;
      }
      polys.Add(corners);
      polygonMarker.push_back(marker);
    }
    for (long long h = 0; h < nholes; ++h)
    {
      const std::string what = facet + " hole " + std::to_string(h);
      in.Require(what + " (the facet declares " + std::to_string(nholes) + " holes)");
      in.ExpectTokens(4, 4, what);
      in.Int(0, what + " number");
      for (size_t c = 1; c <= 3; ++c)
      {
        in.Real(c, what);
      }
      ++this->NumberOfFacetHoles;
    }
  }

  Seeds seeds;
  ReadVolumeHoles(in, seeds);
  ReadRegions(in, seeds);
  if (in.Next())
  {
    in.Fail("unexpected data after the region list");
  }

  vtkNew<vtkPolyData> result;
  fragmesh_readers::CompactResult c =
    fragmesh_readers::CompactSurface(nodes.Xyz, polys, result);
  int nfrag = 0;
  if (markers)
  {
    std::vector<int> distinct;
    fragmesh_readers::AddCellArray(
      result, FragmentIdName, fragmesh_readers::DenseRenumber(polygonMarker, &distinct));
    fragmesh_readers::AddCellArray(result, FacetMarkerName, polygonMarker);
    result->GetCellData()->SetActiveScalars(FragmentIdName);
    nfrag = static_cast<int>(distinct.size());
  }
  output->ShallowCopy(result);
  seedOutput->ShallowCopy(SeedPolyData(seeds));
  this->NumberOfMergedPoints = c.Merged;
  this->NumberOfUnusedPoints = c.Unused;
  this->NumberOfFragments = nfrag;
}

void vtkTetGenPolyReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfSkippedPolygons: " << this->NumberOfSkippedPolygons << "\n";
  os << indent << "NumberOfFacetHoles: " << this->NumberOfFacetHoles << "\n";
}
