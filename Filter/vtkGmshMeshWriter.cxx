#include "vtkGmshMeshWriter.h"

#include "fragmeshArrayNames.h"

#include "vtkCellData.h"
#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkErrorCode.h"
#include "vtkIdList.h"
#include "vtkInformation.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <vector>

vtkStandardNewMacro(vtkGmshMeshWriter);

namespace
{
// Gmsh element type numbers (Gmsh reference manual, "MSH file format").
constexpr int GmshTriangle = 2;
constexpr int GmshTetrahedron = 4;

struct Entity
{
  std::vector<vtkIdType> Elements; // cell ids in the VTK data set
  double Box[6] = { 1e300, 1e300, 1e300, -1e300, -1e300, -1e300 };
};

using EntityMap = std::map<int, Entity>; // id (region or fragment) -> its elements

void Grow(Entity& e, vtkDataSet* data, vtkIdList* ids)
{
  for (vtkIdType i = 0; i < ids->GetNumberOfIds(); ++i)
  {
    double x[3];
    data->GetPoint(ids->GetId(i), x);
    for (int k = 0; k < 3; ++k)
    {
      e.Box[k] = std::min(e.Box[k], x[k]);
      e.Box[k + 3] = std::max(e.Box[k + 3], x[k]);
    }
  }
}

// Groups the cells of `data` (all of type `vtkType`) by the integer array `name`.
bool Group(vtkDataSet* data, int vtkType, const char* name, EntityMap& out, vtkIdType& bad)
{
  vtkDataArray* label = data->GetCellData()->GetArray(name);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < data->GetNumberOfCells(); ++c)
  {
    if (data->GetCellType(c) != vtkType)
    {
      bad = c;
      return false;
    }
    const int id = label ? static_cast<int>(label->GetComponent(c, 0)) : 0;
    Entity& e = out[id];
    e.Elements.push_back(c);
    data->GetCellPoints(c, ids);
    Grow(e, data, ids);
  }
  return true;
}

void WriteEntities(FILE* f, const EntityMap& entities)
{
  for (const auto& entry : entities)
  {
    const Entity& e = entry.second;
    // tag, bounding box, one physical tag, no bounding entities
    std::fprintf(f, "%d %.17g %.17g %.17g %.17g %.17g %.17g 1 %d 0\n", entry.first + 1, e.Box[0],
      e.Box[1], e.Box[2], e.Box[3], e.Box[4], e.Box[5], entry.first + 1);
  }
}

void WriteElements(FILE* f, vtkDataSet* data, int dim, int type, const EntityMap& entities,
  long long& tag)
{
  vtkNew<vtkIdList> ids;
  for (const auto& entry : entities)
  {
    std::fprintf(f, "%d %d %d %zu\n", dim, entry.first + 1, type, entry.second.Elements.size());
    for (vtkIdType c : entry.second.Elements)
    {
      data->GetCellPoints(c, ids);
      std::fprintf(f, "%lld", tag++);
      for (vtkIdType i = 0; i < ids->GetNumberOfIds(); ++i)
      {
        std::fprintf(f, " %lld", static_cast<long long>(ids->GetId(i)) + 1);
      }
      std::fputc('\n', f);
    }
  }
}
} // namespace

vtkGmshMeshWriter::vtkGmshMeshWriter()
  : FileName(nullptr)
{
  this->SetNumberOfInputPorts(2);
}

vtkGmshMeshWriter::~vtkGmshMeshWriter()
{
  this->SetFileName(nullptr);
}

void vtkGmshMeshWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
}

int vtkGmshMeshWriter::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 0)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkUnstructuredGrid");
  }
  else
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

void vtkGmshMeshWriter::WriteData()
{
  auto* mesh = vtkUnstructuredGrid::SafeDownCast(this->GetInputDataObject(0, 0));
  auto* surface = this->GetNumberOfInputConnections(1) > 0
    ? vtkPolyData::SafeDownCast(this->GetInputDataObject(1, 0))
    : nullptr;
  if (!mesh || !this->FileName)
  {
    vtkErrorMacro(<< (mesh ? "no FileName set" : "no vtkUnstructuredGrid input"));
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  EntityMap volumes, surfaces;
  vtkIdType bad = -1;
  if (!Group(mesh, VTK_TETRA, fragmesh::RegionIdName, volumes, bad))
  {
    vtkErrorMacro(<< "cell " << bad << " of the mesh is not a tetrahedron; " << this->FileName
                  << " not written");
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  if (surface && !Group(surface, VTK_TRIANGLE, fragmesh::FragmentIdName, surfaces, bad))
  {
    vtkErrorMacro(<< "cell " << bad << " of the surface is not a triangle; " << this->FileName
                  << " not written");
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  if (surface && surface->GetPoints() != mesh->GetPoints() &&
    surface->GetNumberOfPoints() != mesh->GetNumberOfPoints())
  {
    vtkErrorMacro(<< "the surface does not share the mesh's points; " << this->FileName
                  << " not written");
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  FILE* f = std::fopen(this->FileName, "w");
  if (!f)
  {
    vtkErrorMacro(<< "cannot open " << this->FileName << " for writing");
    this->SetErrorCode(vtkErrorCode::CannotOpenFileError);
    return;
  }
  std::fprintf(f, "$MeshFormat\n4.1 0 %zu\n$EndMeshFormat\n", sizeof(size_t));
  std::fprintf(f, "$PhysicalNames\n%zu\n", volumes.size() + surfaces.size());
  for (const auto& s : surfaces)
  {
    std::fprintf(f, "2 %d \"fragment_%d\"\n", s.first + 1, s.first);
  }
  for (const auto& v : volumes)
  {
    std::fprintf(f, "3 %d \"region_%d\"\n", v.first + 1, v.first);
  }
  std::fprintf(f, "$EndPhysicalNames\n$Entities\n0 0 %zu %zu\n", surfaces.size(), volumes.size());
  WriteEntities(f, surfaces);
  WriteEntities(f, volumes);
  std::fprintf(f, "$EndEntities\n");

  // All nodes in one block on the first volume: Gmsh needs each node on some entity, and
  // the solver only needs the tags.
  const long long n = mesh->GetNumberOfPoints();
  const int host = volumes.empty() ? 1 : volumes.begin()->first + 1;
  std::fprintf(f, "$Nodes\n%d %lld %lld %lld\n", n > 0 ? 1 : 0, n, n > 0 ? 1LL : 0LL, n);
  if (n > 0)
  {
    std::fprintf(f, "3 %d 0 %lld\n", host, n);
    for (long long i = 1; i <= n; ++i)
    {
      std::fprintf(f, "%lld\n", i);
    }
    for (vtkIdType i = 0; i < n; ++i)
    {
      double x[3];
      mesh->GetPoint(i, x);
      std::fprintf(f, "%.17g %.17g %.17g\n", x[0], x[1], x[2]);
    }
  }
  std::fprintf(f, "$EndNodes\n");
  const long long elements = mesh->GetNumberOfCells() + (surface ? surface->GetNumberOfCells() : 0);
  std::fprintf(f, "$Elements\n%zu %lld %lld %lld\n", volumes.size() + surfaces.size(), elements,
    elements > 0 ? 1LL : 0LL, elements);
  long long tag = 1;
  if (surface)
  {
    WriteElements(f, surface, 2, GmshTriangle, surfaces, tag);
  }
  WriteElements(f, mesh, 3, GmshTetrahedron, volumes, tag);
  std::fprintf(f, "$EndElements\n");
  if (std::fclose(f) != 0)
  {
    vtkErrorMacro(<< "writing " << this->FileName << " failed");
    this->SetErrorCode(vtkErrorCode::OutOfDiskSpaceError);
  }
}
