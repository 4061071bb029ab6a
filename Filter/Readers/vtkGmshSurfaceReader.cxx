#include "vtkGmshSurfaceReader.h"

#include "fragmeshReaderSupport.h"

#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"

#include <map>
#include <unordered_set>

vtkStandardNewMacro(vtkGmshSurfaceReader);

namespace
{
using fragmesh_readers::LineReader;
using fragmesh_readers::ReadError;

constexpr const char* FragmentIdName = "FragmentId";
constexpr const char* PhysicalTagName = "PhysicalTag";
constexpr const char* EntityTagName = "EntityTag";
constexpr const char* FragmentNameName = "FragmentName";

// Nodes per element of the Gmsh element types this reader can check (0 = unknown type, whose
// lines are skipped unchecked).
int NodesOfType(long long type)
{
  static const int table[] = { 0, 2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1, 8, 20, 15, 13,
    9, 10, 0, 0, 0, 0, 4, 5, 6 };
  return (type >= 0 && type < static_cast<long long>(sizeof table / sizeof table[0]))
    ? table[type]
    : 0;
}

// Corner count of the triangle and quadrangle types (any order; Gmsh lists corners first),
// 0 for every other type.
int SurfaceCorners(long long type)
{
  switch (type)
  {
    case 2:  // 3-node triangle
    case 9:  // 6-node triangle
    case 20: // 9-node triangle
    case 21: // 10-node triangle
      return 3;
    case 3:  // 4-node quadrangle
    case 10: // 9-node quadrangle
    case 16: // 8-node quadrangle
      return 4;
    default:
      return 0;
  }
}

constexpr long long NoTag = std::numeric_limits<long long>::min();

struct Mesh
{
  std::unordered_map<long long, vtkIdType> NodeOfTag;
  std::vector<double> Xyz;
  // Surface elements: corner node tags (flat), and per element its line, entity and physical tag.
  std::vector<long long> CornerTags;
  std::vector<vtkIdType> CornerOffsets{ 0 };
  std::vector<long long> Line, Entity, Physical;
  std::vector<long long> Number;
  std::map<long long, std::string> SurfaceNames;  // physical tag -> name (dimension 2)
  std::map<long long, long long> EntityPhysical;  // 4.1: surface entity -> first physical tag
  bool HaveEntities = false;
  vtkIdType Skipped = 0;

  void AddSurface(const LineReader& in, size_t first, int corners, long long entity,
    long long physical, long long number)
  {
    for (int k = 0; k < corners; ++k)
    {
      this->CornerTags.push_back(in.Int(first + k, "element node"));
    }
    this->CornerOffsets.push_back(static_cast<vtkIdType>(this->CornerTags.size()));
    this->Line.push_back(in.Line());
    this->Entity.push_back(entity);
    this->Physical.push_back(physical);
    this->Number.push_back(number);
  }
};

void ExpectEnd(LineReader& in, const std::string& section)
{
  const std::string end = "$End" + section;
  in.Require(end);
  if (in.Size() != 1 || in.Token(0) != end)
  {
    in.Fail("expected " + end + ", found '" + LineReader::Shown(in.Token(0)) +
      "' (the counts of the $" + section + " section do not match its content)");
  }
}

void AddNode(LineReader& in, Mesh& mesh, long long tag, const double* xyz)
{
  if (!mesh.NodeOfTag.emplace(tag, static_cast<vtkIdType>(mesh.Xyz.size() / 3)).second)
  {
    in.Fail("node " + std::to_string(tag) + " is defined twice");
  }
  mesh.Xyz.insert(mesh.Xyz.end(), xyz, xyz + 3);
}

void ReadPhysicalNames(LineReader& in, Mesh& mesh)
{
  in.Require("the number of physical names");
  in.ExpectTokens(1, 1, "physical name count");
  const long long n = in.Count(0, "physical name count");
  for (long long k = 0; k < n; ++k)
  {
    in.Require("physical name " + std::to_string(k));
    in.ExpectTokens(3, std::numeric_limits<size_t>::max(), "physical name");
    const long long dim = in.Int(0, "physical name dimension");
    const long long tag = in.Int(1, "physical tag");
    const std::string& raw = in.Raw();
    size_t open = raw.find('"'), close = raw.rfind('"');
    if (open == std::string::npos || close == open)
    {
      in.Fail("physical name: the name must be in double quotes");
    }
    if (dim == 2)
    {
      mesh.SurfaceNames[tag] = raw.substr(open + 1, close - open - 1);
    }
  }
  ExpectEnd(in, "PhysicalNames");
}

// 4.1: only the physical tags of the surfaces matter; the rest is checked for shape.
void ReadEntities(LineReader& in, Mesh& mesh)
{
  in.Require("the entity counts");
  in.ExpectTokens(4, 4, "entity counts");
  long long count[4];
  for (size_t d = 0; d < 4; ++d)
  {
    count[d] = in.Count(d, "entity count");
  }
  for (int dim = 0; dim < 4; ++dim)
  {
    // A point has its coordinates, other entities a bounding box and bounding entities.
    const size_t physAt = dim == 0 ? 4 : 7;
    for (long long k = 0; k < count[dim]; ++k)
    {
      const std::string what = "entity " + std::to_string(k) + " of dimension " + std::to_string(dim);
      in.Require(what);
      in.ExpectTokens(physAt + 1, std::numeric_limits<size_t>::max(), what);
      const long long tag = in.Int(0, what + " tag");
      for (size_t c = 1; c < physAt; ++c)
      {
        in.Real(c, what);
      }
      const long long nphys = in.Count(physAt, what + " physical tag count");
      size_t expected = physAt + 1 + static_cast<size_t>(nphys) + (dim == 0 ? 0 : 1);
      if (in.Size() < expected)
      {
        in.Fail(what + ": expected " + std::to_string(expected) + " values at least, found " +
          std::to_string(in.Size()));
      }
      for (long long p = 0; p < nphys; ++p)
      {
        in.Int(physAt + 1 + p, what + " physical tag");
      }
      if (dim > 0)
      {
        const size_t boundAt = physAt + 1 + static_cast<size_t>(nphys);
        const long long nbound = in.Count(boundAt, what + " bounding entity count");
        expected = boundAt + 1 + static_cast<size_t>(nbound);
        for (size_t b = boundAt + 1; b < std::min(expected, in.Size()); ++b)
        {
          in.Int(b, what + " bounding entity");
        }
      }
      in.ExpectTokens(expected, expected, what);
      if (dim == 2 && nphys > 0)
      {
        mesh.EntityPhysical[tag] = in.Int(physAt + 1, what + " physical tag");
      }
    }
  }
  mesh.HaveEntities = true;
  ExpectEnd(in, "Entities");
}

void ReadNodes2(LineReader& in, Mesh& mesh)
{
  in.Require("the node count");
  in.ExpectTokens(1, 1, "node count");
  const long long n = in.Count(0, "node count");
  for (long long k = 0; k < n; ++k)
  {
    const std::string what = "node " + std::to_string(k);
    in.Require(what + " (the section declares " + std::to_string(n) + " nodes)");
    in.ExpectTokens(4, 4, what);
    const double xyz[3] = { in.Real(1, what), in.Real(2, what), in.Real(3, what) };
    AddNode(in, mesh, in.Int(0, what + " tag"), xyz);
  }
  ExpectEnd(in, "Nodes");
}

void ReadNodes4(LineReader& in, Mesh& mesh)
{
  in.Require("the node section header");
  in.ExpectTokens(4, 4, "node section header");
  const long long nblocks = in.Count(0, "node block count");
  const long long nnodes = in.Count(1, "node count");
  const long long headerLine = in.Line();
  long long seen = 0;
  std::vector<long long> tags;
  for (long long b = 0; b < nblocks; ++b)
  {
    const std::string block = "node block " + std::to_string(b);
    in.Require(block + " header (the section declares " + std::to_string(nblocks) + " blocks)");
    in.ExpectTokens(4, 4, block + " header");
    const long long dim = in.Int(0, block + " entity dimension");
    in.Int(1, block + " entity tag");
    const long long parametric = in.Count(2, block + " parametric flag");
    const long long n = in.Count(3, block + " node count");
    if (dim < 0 || dim > 3 || parametric > 1)
    {
      in.Fail(block + " header: entity dimension must be 0 to 3 and the parametric flag 0 or 1");
    }
    tags.clear();
    for (long long k = 0; k < n; ++k)
    {
      in.Require(block + " node tag " + std::to_string(k));
      in.ExpectTokens(1, 1, block + " node tag");
      tags.push_back(in.Int(0, block + " node tag"));
    }
    const size_t width = static_cast<size_t>(3 + (parametric ? dim : 0));
    for (long long k = 0; k < n; ++k)
    {
      const std::string what = "node " + std::to_string(tags[k]);
      in.Require(block + " coordinates of " + what);
      in.ExpectTokens(width, width, block + " coordinates of " + what);
      const double xyz[3] = { in.Real(0, what), in.Real(1, what), in.Real(2, what) };
      for (size_t c = 3; c < width; ++c)
      {
        in.Real(c, what + " parametric coordinate");
      }
      AddNode(in, mesh, tags[k], xyz);
    }
    seen += n;
  }
  if (seen != nnodes)
  {
    throw ReadError(in.File(), headerLine, "the node section header declares " +
        std::to_string(nnodes) + " nodes but its blocks hold " + std::to_string(seen));
  }
  ExpectEnd(in, "Nodes");
}

void ReadElements2(LineReader& in, Mesh& mesh)
{
  in.Require("the element count");
  in.ExpectTokens(1, 1, "element count");
  const long long n = in.Count(0, "element count");
  std::unordered_set<long long> numbers;
  for (long long k = 0; k < n; ++k)
  {
    const std::string what = "element " + std::to_string(k);
    in.Require(what + " (the section declares " + std::to_string(n) + " elements)");
    in.ExpectTokens(3, std::numeric_limits<size_t>::max(), what);
    const long long number = in.Int(0, what + " number");
    const long long type = in.Int(1, what + " type");
    const long long ntags = in.Count(2, what + " tag count");
    in.ExpectTokens(3 + static_cast<size_t>(ntags), std::numeric_limits<size_t>::max(), what);
    const int nn = NodesOfType(type);
    if (nn > 0)
    {
      const size_t width = 3 + static_cast<size_t>(ntags) + nn;
      in.ExpectTokens(width, width, what + " of type " + std::to_string(type));
    }
    for (size_t t = 3; t < in.Size(); ++t)
    {
      in.Int(t, what + " tag or node");
    }
    const int corners = SurfaceCorners(type);
    if (corners == 0)
    {
      ++mesh.Skipped;
      continue;
    }
    if (!numbers.insert(number).second)
    {
      continue; // listed again for another physical group
    }
    // In 2.2 a physical tag of 0 means "in no physical group".
    long long physical = ntags >= 1 ? in.Int(3, what + " physical tag") : 0;
    physical = physical != 0 ? physical : NoTag;
    const long long entity = ntags >= 2 ? in.Int(4, "entity tag") : NoTag;
    mesh.AddSurface(in, 3 + static_cast<size_t>(ntags), corners, entity, physical, number);
  }
  ExpectEnd(in, "Elements");
}

void ReadElements4(LineReader& in, Mesh& mesh)
{
  in.Require("the element section header");
  in.ExpectTokens(4, 4, "element section header");
  const long long nblocks = in.Count(0, "element block count");
  const long long nelements = in.Count(1, "element count");
  const long long headerLine = in.Line();
  long long seen = 0;
  for (long long b = 0; b < nblocks; ++b)
  {
    const std::string block = "element block " + std::to_string(b);
    in.Require(block + " header (the section declares " + std::to_string(nblocks) + " blocks)");
    in.ExpectTokens(4, 4, block + " header");
    const long long dim = in.Int(0, block + " entity dimension");
    const long long entity = in.Int(1, block + " entity tag");
    const long long type = in.Int(2, block + " element type");
    const long long n = in.Count(3, block + " element count");
    const int nn = NodesOfType(type);
    const int corners = dim == 2 ? SurfaceCorners(type) : 0;
    long long physical = NoTag;
    if (corners > 0)
    {
      auto it = mesh.EntityPhysical.find(entity);
      if (it != mesh.EntityPhysical.end())
      {
        physical = it->second;
      }
    }
    for (long long k = 0; k < n; ++k)
    {
      const std::string what = block + " element " + std::to_string(k);
      in.Require(what + " (the block declares " + std::to_string(n) + " elements)");
      if (nn > 0)
      {
        in.ExpectTokens(1 + nn, 1 + nn, what + " of type " + std::to_string(type));
      }
      for (size_t t = 0; t < in.Size(); ++t)
      {
        in.Int(t, what + " tag or node");
      }
      if (corners == 0)
      {
        ++mesh.Skipped;
        continue;
      }
      mesh.AddSurface(in, 1, corners, entity, physical, in.Int(0, ""));
    }
    seen += n;
  }
  if (seen != nelements)
  {
    throw ReadError(in.File(), headerLine, "the element section header declares " +
        std::to_string(nelements) + " elements but its blocks hold " + std::to_string(seen));
  }
  ExpectEnd(in, "Elements");
}

// Skips an unknown section up to its $End line.
void SkipSection(LineReader& in, const std::string& section)
{
  const std::string end = "$End" + section;
  do
  {
    in.Require(end);
  } while (!(in.Size() == 1 && in.Token(0) == end));
}
} // namespace

vtkGmshSurfaceReader::vtkGmshSurfaceReader()
{
  this->SetNumberOfOutputPorts(1);
}

vtkGmshSurfaceReader::~vtkGmshSurfaceReader() = default;

void vtkGmshSurfaceReader::ResetOutcome()
{
  this->FileVersion = 0;
  this->NumberOfSkippedElements = 0;
}

int vtkGmshSurfaceReader::CanReadFile(const char* fileName)
{
  return fragmesh_readers::FirstLinePasses(
    fileName, false, [](const LineReader& in) { return in.Token(0) == "$MeshFormat"; });
}

void vtkGmshSurfaceReader::ReadFile(const std::string& path, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  LineReader in(path, false);
  in.SetProgress(fragmesh_readers::ParseProgress(this));

  in.Require("$MeshFormat");
  if (in.Size() != 1 || in.Token(0) != "$MeshFormat")
  {
    in.Fail("not a Gmsh .msh file: expected $MeshFormat, found '" +
      LineReader::Shown(in.Token(0)) + "'");
  }
  in.Require("the format version line");
  in.ExpectTokens(3, 3, "format version line");
  const double version = in.Real(0, "format version");
  if (in.Int(1, "file type") != 0)
  {
    in.Fail("binary .msh files are not supported, only ASCII (file type " +
      std::string(in.Token(1)) + ")");
  }
  in.Int(2, "data size");
  const bool v4 = version == 4.1;
  if (!v4 && !(version >= 2 && version < 3))
  {
    in.Fail("format version " + std::string(in.Token(0)) +
      " is not supported (2.2 and 4.1 are)");
  }
  ExpectEnd(in, "MeshFormat");

  Mesh mesh;
  bool haveNodes = false, haveElements = false;
  while (in.Next())
  {
    std::string_view head = in.Token(0);
    if (in.Size() != 1 || head.size() < 2 || head[0] != '$' || head.substr(0, 4) == "$End")
    {
      in.Fail("expected a section ($Nodes, $Elements...), found '" + LineReader::Shown(head) + "'");
    }
    const std::string section(head.substr(1));
    auto once = [&in, &section](bool& seen) {
      if (seen)
      {
        in.Fail("a second $" + section + " section");
      }
      seen = true;
    };
    if (section == "PhysicalNames")
    {
      ReadPhysicalNames(in, mesh);
    }
    else if (section == "Entities" && v4)
    {
      if (mesh.HaveEntities)
      {
        in.Fail("a second $Entities section");
      }
      if (haveElements)
      {
        in.Fail("$Entities must come before $Elements");
      }
      ReadEntities(in, mesh);
    }
    else if (section == "PartitionedEntities")
    {
      in.Fail("partitioned meshes are not supported");
    }
    else if (section == "Nodes")
    {
      once(haveNodes);
      v4 ? ReadNodes4(in, mesh) : ReadNodes2(in, mesh);
    }
    else if (section == "Elements")
    {
      once(haveElements);
      v4 ? ReadElements4(in, mesh) : ReadElements2(in, mesh);
    }
    else
    {
      SkipSection(in, section);
    }
  }
  if (!haveNodes || !haveElements)
  {
    in.Fail(std::string("the file has no $") + (haveNodes ? "Elements" : "Nodes") + " section");
  }

  // Resolve node tags now: Gmsh allows $Nodes after $Elements.
  fragmesh_readers::RawPolygons polys;
  std::vector<vtkIdType> corners;
  const size_t nsurf = mesh.Line.size();
  bool allPhysical = nsurf > 0, allEntity = nsurf > 0;
  for (size_t e = 0; e < nsurf; ++e)
  {
    corners.clear();
    for (vtkIdType k = mesh.CornerOffsets[e]; k < mesh.CornerOffsets[e + 1]; ++k)
    {
      auto it = mesh.NodeOfTag.find(mesh.CornerTags[k]);
      if (it == mesh.NodeOfTag.end())
      {
        throw ReadError(path, mesh.Line[e],
          "element " + std::to_string(mesh.Number[e]) + " refers to node " +
            std::to_string(mesh.CornerTags[k]) + ", which $Nodes does not define");
      }
      corners.push_back(it->second);
    }
    polys.Add(corners);
    allPhysical = allPhysical && mesh.Physical[e] != NoTag;
    allEntity = allEntity && mesh.Entity[e] != NoTag;
  }

  vtkNew<vtkPolyData> result;
  fragmesh_readers::CompactResult c = fragmesh_readers::CompactSurface(mesh.Xyz, polys, result);
  auto toInt = [&](const std::vector<long long>& tags) {
    std::vector<int> v(tags.size());
    for (size_t e = 0; e < tags.size(); ++e)
    {
      if (tags[e] < std::numeric_limits<int>::min() || tags[e] > std::numeric_limits<int>::max())
      {
        throw ReadError(path, mesh.Line[e], "tag " + std::to_string(tags[e]) +
            " does not fit in a 32-bit integer");
      }
      v[e] = static_cast<int>(tags[e]);
    }
    return v;
  };
  int nfrag = 0;
  if (allEntity)
  {
    fragmesh_readers::AddCellArray(result, EntityTagName, toInt(mesh.Entity));
  }
  if (allPhysical || allEntity)
  {
    std::vector<int> source = toInt(allPhysical ? mesh.Physical : mesh.Entity);
    std::vector<int> distinct;
    fragmesh_readers::AddCellArray(
      result, FragmentIdName, fragmesh_readers::DenseRenumber(source, &distinct));
    result->GetCellData()->SetActiveScalars(FragmentIdName);
    nfrag = static_cast<int>(distinct.size());
    if (allPhysical)
    {
      fragmesh_readers::AddCellArray(result, PhysicalTagName, source);
      vtkNew<vtkStringArray> names;
      names->SetName(FragmentNameName);
      for (int tag : distinct)
      {
        auto it = mesh.SurfaceNames.find(tag);
        names->InsertNextValue(it == mesh.SurfaceNames.end() ? std::string() : it->second);
      }
      result->GetFieldData()->AddArray(names);
    }
  }

  output->ShallowCopy(result);
  this->FileVersion = v4 ? 4.1 : version;
  this->NumberOfMergedPoints = c.Merged;
  this->NumberOfUnusedPoints = c.Unused;
  this->NumberOfFragments = nfrag;
  this->NumberOfSkippedElements = mesh.Skipped;
}

void vtkGmshSurfaceReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileVersion: " << this->FileVersion << "\n";
  os << indent << "NumberOfSkippedElements: " << this->NumberOfSkippedElements << "\n";
}
