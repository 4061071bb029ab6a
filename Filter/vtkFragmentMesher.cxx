#include "vtkFragmentMesher.h"

#include "fragmeshArrayNames.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkGenericCell.h"
#include "vtkIdList.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStaticCellLocator.h"
#include "vtkStringArray.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkVersion.h"

#include "fragmesh.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(vtkFragmentMesher);

namespace
{
constexpr uint64_t BytesPerMiB = 1024u * 1024u;

/*
 * Every core option as X(Property, fm_options field, property unit in core units).
 * The constructor takes the defaults from fm_options_default, PrintSelf prints and
 * MakeCoreOptions converts through this table, so a new core option is one line here plus
 * its Set/Get macros and member in the header (and its XML property and CLI flag).
 */
#define FRAGMESH_FILTER_OPTIONS(X)                                                                 \
  X(Lattice, lattice, 1)                                                                           \
  X(Spacing, spacing, 1)                                                                           \
  X(RelativeSpacing, relative_spacing, 1)                                                          \
  X(LatticeCoarse, lattice_coarse, 1)                                                              \
  X(LatticeGuard, lattice_guard, 1)                                                                \
  X(Improve, improve, 1)                                                                           \
  X(BadMinDihedral, bad_min_dihedral, 1)                                                           \
  X(BadMaxDihedral, bad_max_dihedral, 1)                                                           \
  X(ImproveSeconds, improve_seconds, 1)                                                            \
  X(ImprovePasses, improve_passes, 1)                                                              \
  X(MemoryLimit, memory_limit, BytesPerMiB)                                                        \
  X(Seed, seed, 1)

template <typename Core, typename Property>
Core ToCore(Property value, uint64_t unit)
{
  if (unit == 1)
  {
    return static_cast<Core>(value);
  }
  return static_cast<Core>(static_cast<double>(value) * static_cast<double>(unit));
}

template <typename Property, typename Core>
Property FromCore(Core value, uint64_t unit)
{
  if (unit == 1)
  {
    return static_cast<Property>(value);
  }
  return static_cast<Property>(static_cast<double>(value) / static_cast<double>(unit));
}

// The progress the core reports is per stage; these shares of the whole run (measured
// order of magnitude, not a promise) make the overall fraction move forward only.
struct StageShare
{
  double Start;
  double Width;
};
constexpr StageShare StageShares[FM_STAGE_COUNT] = {
  { 0.00, 0.05 }, // FM_STAGE_VALIDATE
  { 0.05, 0.10 }, // FM_STAGE_LATTICE
  { 0.15, 0.25 }, // FM_STAGE_DELAUNAY
  { 0.40, 0.10 }, // FM_STAGE_EDGES
  { 0.50, 0.15 }, // FM_STAGE_FACES
  { 0.65, 0.05 }, // FM_STAGE_CLASSIFY
  { 0.70, 0.30 }, // FM_STAGE_IMPROVE
  { 1.00, 0.00 }, // FM_STAGE_DONE
};

struct ModelDeleter
{
  void operator()(fm_model* m) const { fm_model_free(m); }
};
struct MeshDeleter
{
  void operator()(fm_mesh* m) const { fm_mesh_free(m); }
};

// A vertex key that merges exactly coincident points (with -0.0 == 0.0).
struct PointKey
{
  double X[3];
  bool operator==(const PointKey& o) const
  {
    return this->X[0] == o.X[0] && this->X[1] == o.X[1] && this->X[2] == o.X[2];
  }
};
struct PointKeyHash
{
  size_t operator()(const PointKey& k) const
  {
    size_t h = 1469598103934665603ull;
    for (double v : k.X)
    {
      v = (v == 0.0) ? 0.0 : v;
      uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
    return h;
  }
};

// The model as handed to the core, and how to go back to the input's numbering.
struct ConvertedModel
{
  std::unique_ptr<fm_model, ModelDeleter> Model;
  std::vector<vtkIdType> VertexToInput; // merged vertex -> first input point (all connections)
  std::vector<vtkIdType> FaceToInput;   // model face -> input cell (all connections)
  bool Labelled = false;
};

struct InputFace
{
  std::vector<int64_t> Vertices;
  int32_t Fragment, Positive, Negative;
};

std::string Where(int connection, int numberOfConnections)
{
  if (numberOfConnections <= 1)
  {
    return "the input";
  }
  return "input connection " + std::to_string(connection);
}

// Reads cell value `cell` of a one-component numeric array as an int32, or fails.
bool ReadLabel(vtkDataArray* array, vtkIdType cell, int32_t& out)
{
  const double v = array->GetComponent(cell, 0);
  if (!(v == std::floor(v)) || v < -2147483648.0 || v > 2147483647.0)
  {
    return false;
  }
  out = static_cast<int32_t>(v);
  return true;
}

// Numbers the connected patches of faces: faces sharing an edge used by exactly two faces
// (a manifold edge) with the same region pair belong to one patch. Non-manifold edges are
// where fragments meet, so they separate patches.
void AssignPatchFragments(std::vector<InputFace>& faces)
{
  std::vector<size_t> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](size_t a) {
    while (parent[a] != a)
    {
      a = parent[a] = parent[parent[a]];
    }
    return a;
  };
  std::map<std::pair<int64_t, int64_t>, std::vector<size_t>> edgeFaces;
  for (size_t f = 0; f < faces.size(); ++f)
  {
    const auto& v = faces[f].Vertices;
    for (size_t i = 0; i < v.size(); ++i)
    {
      int64_t a = v[i], b = v[(i + 1) % v.size()];
      edgeFaces[{ std::min(a, b), std::max(a, b) }].push_back(f);
    }
  }
  for (const auto& entry : edgeFaces)
  {
    const auto& fs = entry.second;
    if (fs.size() == 2 && faces[fs[0]].Positive == faces[fs[1]].Positive &&
      faces[fs[0]].Negative == faces[fs[1]].Negative)
    {
      parent[find(fs[0])] = find(fs[1]);
    }
  }
  std::unordered_map<size_t, int32_t> ids;
  for (size_t f = 0; f < faces.size(); ++f)
  {
    auto it = ids.emplace(find(f), static_cast<int32_t>(ids.size())).first;
    faces[f].Fragment = it->second;
  }
}

double MinDihedralDegrees(const double* p[4])
{
  // Outward area vector of the face opposite each vertex.
  static const int faceOf[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };
  double n[4][3];
  for (int i = 0; i < 4; ++i)
  {
    const double* a = p[faceOf[i][0]];
    const double* b = p[faceOf[i][1]];
    const double* c = p[faceOf[i][2]];
    double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    double w[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    vtkMath::Cross(u, w, n[i]);
    double toVertex[3] = { p[i][0] - a[0], p[i][1] - a[1], p[i][2] - a[2] };
    if (vtkMath::Dot(n[i], toVertex) > 0.0) // keep it pointing away from vertex i
    {
      n[i][0] = -n[i][0];
      n[i][1] = -n[i][1];
      n[i][2] = -n[i][2];
    }
  }
  double best = 180.0;
  for (int i = 0; i < 4; ++i)
  {
    for (int j = i + 1; j < 4; ++j)
    {
      const double ni = vtkMath::Norm(n[i]), nj = vtkMath::Norm(n[j]);
      if (ni == 0.0 || nj == 0.0)
      {
        return 0.0;
      }
      double c = -vtkMath::Dot(n[i], n[j]) / (ni * nj);
      c = std::max(-1.0, std::min(1.0, c));
      best = std::min(best, vtkMath::DegreesFromRadians(std::acos(c)));
    }
  }
  return best;
}

template <typename ArrayT, typename T>
vtkSmartPointer<ArrayT> MakeArray(const char* name, const T* values, vtkIdType n, int components)
{
  auto array = vtkSmartPointer<ArrayT>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n * components; ++i)
  {
    array->SetValue(i, static_cast<typename ArrayT::ValueType>(values[i]));
  }
  return array;
}

vtkSmartPointer<vtkCellArray> MakeCells(const int64_t* connectivity, vtkIdType n, int size)
{
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(n + 1);
  for (vtkIdType i = 0; i <= n; ++i)
  {
    offsets->SetValue(i, i * size);
  }
  auto conn = MakeArray<vtkIdTypeArray>("", connectivity, n * size, 1);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, conn);
  return cells;
}

// Keeps the cells `keep` of a data set's cell data (the cells themselves are the caller's).
void KeepCellData(vtkCellData* cd, vtkIdList* keep)
{
  for (int a = 0; a < cd->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* old = cd->GetAbstractArray(a);
    auto kept = vtk::TakeSmartPointer(old->NewInstance());
    kept->SetName(old->GetName());
    kept->SetNumberOfComponents(old->GetNumberOfComponents());
    kept->SetNumberOfTuples(keep->GetNumberOfIds());
    old->GetTuples(keep, kept);
    cd->AddArray(kept); // replaces the array of the same name
  }
}

// Drops the tets whose region became exterior (holes) and the triangles that now have the
// exterior on both sides.
void RemoveHoles(vtkUnstructuredGrid* tets, vtkPolyData* triangles)
{
  vtkNew<vtkIdList> keep;
  std::vector<int64_t> connectivity;
  vtkDataArray* region = tets->GetCellData()->GetArray(fragmesh::RegionIdName);
  for (vtkIdType c = 0; c < tets->GetNumberOfCells(); ++c)
  {
    if (region->GetComponent(c, 0) >= 0)
    {
      keep->InsertNextId(c);
      vtkIdType n;
      const vtkIdType* ids;
      tets->GetCellPoints(c, n, ids);
      connectivity.insert(connectivity.end(), ids, ids + n);
    }
  }
  KeepCellData(tets->GetCellData(), keep);
  tets->SetCells(VTK_TETRA, MakeCells(connectivity.data(), keep->GetNumberOfIds(), 4));

  vtkNew<vtkIdList> keepTriangles;
  connectivity.clear();
  vtkDataArray* pos = triangles->GetCellData()->GetArray(fragmesh::RegionPositiveName);
  vtkDataArray* neg = triangles->GetCellData()->GetArray(fragmesh::RegionNegativeName);
  for (vtkIdType c = 0; c < triangles->GetNumberOfCells(); ++c)
  {
    if (pos->GetComponent(c, 0) >= 0 || neg->GetComponent(c, 0) >= 0)
    {
      keepTriangles->InsertNextId(c);
      vtkIdType n;
      const vtkIdType* ids;
      triangles->GetCellPoints(c, n, ids);
      connectivity.insert(connectivity.end(), ids, ids + n);
    }
  }
  KeepCellData(triangles->GetCellData(), keepTriangles);
  triangles->SetPolys(MakeCells(connectivity.data(), keepTriangles->GetNumberOfIds(), 3));
}

// For an unlabelled model the core leaves FM_UNLABELLED on the triangles' sides; the regions
// on either side are those of the two tets that share the triangle. Decided combinatorially
// from the tets' positive orientation: a triangle whose vertex order is a rotation of a tet's
// outward face has that tet behind it (negative side).
void SidesFromTets(const fm_mesh* mesh, vtkPolyData* triangles)
{
  auto* pos = vtkTypeInt32Array::SafeDownCast(
    triangles->GetCellData()->GetArray(fragmesh::RegionPositiveName));
  auto* neg = vtkTypeInt32Array::SafeDownCast(
    triangles->GetCellData()->GetArray(fragmesh::RegionNegativeName));
  const vtkIdType n = pos->GetNumberOfValues();
  bool unlabelled = false;
  for (vtkIdType t = 0; t < n && !unlabelled; ++t)
  {
    unlabelled = pos->GetValue(t) == FM_UNLABELLED || neg->GetValue(t) == FM_UNLABELLED;
  }
  if (!unlabelled)
  {
    return;
  }
  using Key = std::array<int64_t, 3>;
  auto key = [](int64_t a, int64_t b, int64_t c) {
    Key k = { a, b, c };
    std::sort(k.begin(), k.end());
    return k;
  };
  const int64_t* tri = fm_mesh_triangles(mesh);
  std::map<Key, vtkIdType> triangleOf;
  for (vtkIdType t = 0; t < n; ++t)
  {
    triangleOf[key(tri[3 * t], tri[3 * t + 1], tri[3 * t + 2])] = t;
    pos->SetValue(t, FM_EXTERIOR);
    neg->SetValue(t, FM_EXTERIOR);
  }
  static const int outward[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };
  const int64_t* tets = fm_mesh_tets(mesh);
  const int32_t* regions = fm_mesh_tet_regions(mesh);
  for (int64_t t = 0; t < fm_mesh_num_tets(mesh); ++t)
  {
    for (const auto& f : outward)
    {
      const int64_t x = tets[4 * t + f[0]], y = tets[4 * t + f[1]], z = tets[4 * t + f[2]];
      auto it = triangleOf.find(key(x, y, z));
      if (it == triangleOf.end())
      {
        continue;
      }
      const int64_t* v = tri + 3 * it->second;
      const bool same = (v[0] == x && v[1] == y) || (v[0] == y && v[1] == z) ||
        (v[0] == z && v[1] == x);
      (same ? neg : pos)->SetValue(it->second, regions[t]);
    }
  }
}
} // namespace

// Conversions between the VTK data sets and the core, each step one function.
struct vtkFragmentMesher::Internals
{
  static int Progress(void* user, fm_stage stage, double fraction)
  {
    return static_cast<vtkFragmentMesher*>(user)->ReportProgress(stage, fraction);
  }

  static bool ConvertInput(vtkFragmentMesher* self, vtkInformationVector* inputs, ConvertedModel& out);
  static fm_options MakeCoreOptions(vtkFragmentMesher* self);
  static void ConvertTets(
    const fm_mesh* mesh, const ConvertedModel& model, vtkUnstructuredGrid* output);
  static void ConvertTriangles(const fm_mesh* mesh, const ConvertedModel& model,
    vtkUnstructuredGrid* tets, vtkPolyData* output);
  static void ApplySeeds(vtkFragmentMesher* self, vtkPointSet* seeds, bool labelled,
    vtkUnstructuredGrid* tets, vtkPolyData* triangles);
  static void AddStatistics(const fm_mesh* mesh, vtkUnstructuredGrid* tets, vtkPolyData* triangles);
  static void MakeEmpty(vtkUnstructuredGrid* tets, vtkPolyData* triangles);
};

//------------------------------------------------------------------------------
vtkFragmentMesher::vtkFragmentMesher()
  : LastStatus(FM_OK)
  , ProgressStart(0.0)
  , ProgressWidth(0.0)
  , ProgressLast(0.0)
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(2);
  fm_options defaults;
  fm_options_default(&defaults);
#define FRAGMESH_DEFAULT(Name, field, unit)                                                        \
  this->Name = FromCore<decltype(this->Name)>(defaults.field, unit);
  FRAGMESH_FILTER_OPTIONS(FRAGMESH_DEFAULT)
#undef FRAGMESH_DEFAULT
}

vtkFragmentMesher::~vtkFragmentMesher() = default;

//------------------------------------------------------------------------------
void vtkFragmentMesher::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
#define FRAGMESH_PRINT(Name, field, unit) os << indent << #Name ": " << this->Name << "\n";
  FRAGMESH_FILTER_OPTIONS(FRAGMESH_PRINT)
#undef FRAGMESH_PRINT
  os << indent << "LastStatus: " << this->LastStatus << "\n";
  os << indent << "LastErrorMessage: " << this->LastErrorMessage << "\n";
}

//------------------------------------------------------------------------------
int vtkFragmentMesher::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 0)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
    info->Set(vtkAlgorithm::INPUT_IS_REPEATABLE(), 1);
  }
  else
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPointSet");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

int vtkFragmentMesher::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 0 ? "vtkUnstructuredGrid" : "vtkPolyData");
  return 1;
}

//------------------------------------------------------------------------------
int vtkFragmentMesher::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkUnstructuredGrid* tets = vtkUnstructuredGrid::GetData(outputVector, 0);
  vtkPolyData* triangles = vtkPolyData::GetData(outputVector, 1);
  vtkPointSet* seeds = vtkPointSet::GetData(inputVector[1], 0);
  this->LastStatus = FM_OK;
  this->LastErrorMessage.clear();
  this->ProgressStart = this->ProgressWidth = this->ProgressLast = 0.0;
  this->ProgressStage.clear();

  Internals::MakeEmpty(tets, triangles);

  ConvertedModel model;
  if (!Internals::ConvertInput(this, inputVector[0], model))
  {
    return 1;
  }
  fm_options options = Internals::MakeCoreOptions(this);
  fm_mesh* built = nullptr;
  fm_error error;
  std::memset(&error, 0, sizeof error);
  const fm_status status = fm_mesh_build(model.Model.get(), &options, &built, &error);
  std::unique_ptr<fm_mesh, MeshDeleter> mesh(built);
  if (status != FM_OK || !mesh)
  {
    const std::string message = error.message[0] ? error.message : "(no message)";
    this->Fail(status != FM_OK ? status : FM_ERR_INTERNAL,
      std::string("fragmesh core: ") + fm_status_name(status) + ": " + message);
    return 1;
  }
  Internals::ConvertTets(mesh.get(), model, tets);
  Internals::ConvertTriangles(mesh.get(), model, tets, triangles);
  Internals::ApplySeeds(this, seeds, model.Labelled, tets, triangles);
  Internals::AddStatistics(mesh.get(), tets, triangles);
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
bool vtkFragmentMesher::Fail(int status, const std::string& message)
{
  this->LastStatus = status;
  this->LastErrorMessage = message;
  vtkErrorMacro(<< message);
  return false;
}

bool vtkFragmentMesher::ShouldAbort()
{
#if VTK_VERSION_NUMBER >= VTK_VERSION_CHECK(9, 2, 0)
  return this->CheckAbort();
#else
  return this->GetAbortExecute() != 0;
#endif
}

int vtkFragmentMesher::ReportProgress(int stage, double fraction)
{
  const std::string name = fm_stage_name(static_cast<fm_stage>(stage));
  if (name != this->ProgressStage)
  {
    this->ProgressStage = name;
    if (stage >= 0 && stage < FM_STAGE_COUNT)
    {
      this->ProgressStart = StageShares[stage].Start;
      this->ProgressWidth = StageShares[stage].Width;
    }
    this->SetProgressText(name.c_str());
  }
  fraction = std::max(0.0, std::min(1.0, fraction));
  const double overall = this->ProgressStart + fraction * this->ProgressWidth;
  if (overall > this->ProgressLast || fraction == 0.0)
  {
    this->ProgressLast = std::max(this->ProgressLast, overall);
    this->UpdateProgress(this->ProgressLast);
  }
  return this->ShouldAbort() ? 1 : 0;
}

//------------------------------------------------------------------------------
fm_options vtkFragmentMesher::Internals::MakeCoreOptions(vtkFragmentMesher* self)
{
  fm_options options;
  fm_options_default(&options);
#define FRAGMESH_TO_CORE(Name, field, unit)                                                        \
  options.field = ToCore<decltype(options.field)>(self->Name, unit);
  FRAGMESH_FILTER_OPTIONS(FRAGMESH_TO_CORE)
#undef FRAGMESH_TO_CORE
  options.progress = &Internals::Progress;
  options.progress_user = self;
  return options;
}

//------------------------------------------------------------------------------
bool vtkFragmentMesher::Internals::ConvertInput(
  vtkFragmentMesher* self, vtkInformationVector* inputs, ConvertedModel& out)
{
  const int connections = inputs->GetNumberOfInformationObjects();
  std::vector<double> xyz;
  std::vector<InputFace> faces;
  std::unordered_map<PointKey, int64_t, PointKeyHash> merged;
  vtkIdType pointOffset = 0, cellOffset = 0;
  int withFragments = 0, withRegions = 0;

  for (int c = 0; c < connections; ++c)
  {
    vtkPolyData* input = vtkPolyData::GetData(inputs, c);
    const std::string where = Where(c, connections);
    if (!input)
    {
      return self->Fail(FM_ERR_ARGUMENT, where + " is not a vtkPolyData");
    }
    vtkCellData* cd = input->GetCellData();
    vtkDataArray* fragment = cd->GetArray(fragmesh::FragmentIdName);
    vtkDataArray* positive = cd->GetArray(fragmesh::RegionPositiveName);
    vtkDataArray* negative = cd->GetArray(fragmesh::RegionNegativeName);
    for (vtkDataArray* a : { fragment, positive, negative })
    {
      if (a && a->GetNumberOfComponents() != 1)
      {
        return self->Fail(FM_ERR_ARGUMENT,
          "cell array " + std::string(a->GetName()) + " of " + where + " has " +
            std::to_string(a->GetNumberOfComponents()) + " components, expected 1");
      }
    }
    if (!positive != !negative)
    {
      return self->Fail(FM_ERR_ARGUMENT,
        where + " has only one of the cell arrays RegionPositive and RegionNegative");
    }
    withFragments += fragment ? 1 : 0;
    withRegions += positive ? 1 : 0;
    if (input->GetNumberOfStrips() > 0)
    {
      return self->Fail(FM_ERR_ARGUMENT,
        where + " has triangle strips; triangulate them first (vtkTriangleFilter)");
    }

    // Points, merged across connections when exactly coincident.
    std::vector<int64_t> localToVertex(input->GetNumberOfPoints());
    for (vtkIdType i = 0; i < input->GetNumberOfPoints(); ++i)
    {
      PointKey key;
      input->GetPoint(i, key.X);
      auto it = merged.emplace(key, static_cast<int64_t>(out.VertexToInput.size()));
      if (it.second)
      {
        out.VertexToInput.push_back(pointOffset + i);
        xyz.insert(xyz.end(), key.X, key.X + 3);
      }
      localToVertex[i] = it.first->second;
    }

    // Polygons with their labels; cell ids of polygons follow the verts and lines.
    const vtkIdType firstPoly = input->GetNumberOfVerts() + input->GetNumberOfLines();
    auto polys = vtk::TakeSmartPointer(input->GetPolys()->NewIterator());
    vtkIdType k = 0;
    for (polys->GoToFirstCell(); !polys->IsDoneWithTraversal(); polys->GoToNextCell(), ++k)
    {
      vtkIdType n;
      const vtkIdType* ids;
      polys->GetCurrentCell(n, ids);
      const vtkIdType cell = firstPoly + k;
      InputFace face;
      face.Fragment = 0;
      face.Positive = face.Negative = FM_UNLABELLED;
      if (n < 3)
      {
        return self->Fail(FM_ERR_ARGUMENT,
          "cell " + std::to_string(cell) + " of " + where + " is a polygon with " +
            std::to_string(n) + " points");
      }
      for (vtkIdType j = 0; j < n; ++j)
      {
        face.Vertices.push_back(localToVertex[ids[j]]);
      }
      if ((fragment && !ReadLabel(fragment, cell, face.Fragment)) ||
        (positive && !ReadLabel(positive, cell, face.Positive)) ||
        (negative && !ReadLabel(negative, cell, face.Negative)))
      {
        return self->Fail(FM_ERR_ARGUMENT,
          "cell " + std::to_string(cell) + " of " + where +
            " has a FragmentId/RegionPositive/RegionNegative value that is not an integer");
      }
      faces.push_back(std::move(face));
      out.FaceToInput.push_back(cellOffset + cell);
    }
    pointOffset += input->GetNumberOfPoints();
    cellOffset += input->GetNumberOfCells();
  }
  if (faces.empty())
  {
    return self->Fail(FM_ERR_EMPTY_MODEL, "the input has no polygons");
  }
  if ((withFragments != 0 && withFragments != connections) ||
    (withRegions != 0 && withRegions != connections))
  {
    return self->Fail(FM_ERR_ARGUMENT,
      "some input connections carry FragmentId/RegionPositive/RegionNegative and others do not");
  }
  out.Labelled = withRegions > 0;
  if (withFragments == 0)
  {
    AssignPatchFragments(faces);
  }

  fm_model* model = nullptr;
  fm_status status = fm_model_create(&model);
  out.Model.reset(model);
  if (status == FM_OK)
  {
    status = fm_model_add_vertices(model, xyz.data(), static_cast<int64_t>(xyz.size() / 3));
  }
  for (size_t f = 0; status == FM_OK && f < faces.size(); ++f)
  {
    const InputFace& face = faces[f];
    status = fm_model_add_face(model, face.Vertices.data(), static_cast<int>(face.Vertices.size()),
      face.Fragment, face.Positive, face.Negative);
    if (status != FM_OK)
    {
      return self->Fail(status,
        "fragmesh core: " + std::string(fm_status_name(status)) + ": rejected face " +
          std::to_string(f) + " (input cell " + std::to_string(out.FaceToInput[f]) +
          ", fragment " + std::to_string(face.Fragment) + ")");
    }
  }
  if (status != FM_OK)
  {
    return self->Fail(status,
      "fragmesh core: " + std::string(fm_status_name(status)) + ": could not build the model");
  }
  return true;
}

//------------------------------------------------------------------------------
void vtkFragmentMesher::Internals::ConvertTets(
  const fm_mesh* mesh, const ConvertedModel& model, vtkUnstructuredGrid* output)
{
  const vtkIdType np = fm_mesh_num_points(mesh);
  const vtkIdType nt = fm_mesh_num_tets(mesh);
  const double* xyz = fm_mesh_points(mesh);
  const int64_t* tets = fm_mesh_tets(mesh);

  vtkNew<vtkPoints> points;
  points->SetData(MakeArray<vtkDoubleArray>("Points", xyz, np, 3));
  output->SetPoints(points);
  output->SetCells(VTK_TETRA, MakeCells(tets, nt, 4));

  const uint8_t* kinds = fm_mesh_point_kinds(mesh);
  vtkNew<vtkIdTypeArray> inputVertex;
  inputVertex->SetName(fragmesh::InputVertexIdName);
  inputVertex->SetNumberOfValues(np);
  const vtkIdType modelVertices = static_cast<vtkIdType>(model.VertexToInput.size());
  for (vtkIdType i = 0; i < np; ++i)
  {
    const bool input = i < modelVertices && (!kinds || kinds[i] == FM_POINT_INPUT);
    inputVertex->SetValue(i, input ? model.VertexToInput[i] : -1);
  }
  output->GetPointData()->AddArray(inputVertex);
  if (kinds)
  {
    output->GetPointData()->AddArray(
      MakeArray<vtkUnsignedCharArray>(fragmesh::PointKindName, kinds, np, 1));
  }

  output->GetCellData()->AddArray(
    MakeArray<vtkTypeInt32Array>(fragmesh::RegionIdName, fm_mesh_tet_regions(mesh), nt, 1));
  vtkNew<vtkDoubleArray> angle;
  angle->SetName(fragmesh::MinDihedralAngleName);
  angle->SetNumberOfValues(nt);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    const double* p[4];
    for (int i = 0; i < 4; ++i)
    {
      p[i] = xyz + 3 * tets[4 * t + i];
    }
    angle->SetValue(t, MinDihedralDegrees(p));
  }
  output->GetCellData()->AddArray(angle);
}

void vtkFragmentMesher::Internals::ConvertTriangles(const fm_mesh* mesh,
  const ConvertedModel& model, vtkUnstructuredGrid* tets, vtkPolyData* output)
{
  const vtkIdType n = fm_mesh_num_triangles(mesh);
  output->SetPoints(tets->GetPoints());
  output->SetPolys(MakeCells(fm_mesh_triangles(mesh), n, 3));
  output->GetPointData()->AddArray(tets->GetPointData()->GetArray(fragmesh::InputVertexIdName));
  vtkCellData* cd = output->GetCellData();
  cd->AddArray(MakeArray<vtkTypeInt32Array>(
    fragmesh::FragmentIdName, fm_mesh_triangle_fragments(mesh), n, 1));
  cd->AddArray(MakeArray<vtkTypeInt32Array>(
    fragmesh::RegionPositiveName, fm_mesh_triangle_region_positive(mesh), n, 1));
  cd->AddArray(MakeArray<vtkTypeInt32Array>(
    fragmesh::RegionNegativeName, fm_mesh_triangle_region_negative(mesh), n, 1));
  const int64_t* faces = fm_mesh_triangle_faces(mesh);
  vtkNew<vtkIdTypeArray> inputFace;
  inputFace->SetName(fragmesh::InputFaceIdName);
  inputFace->SetNumberOfValues(n);
  for (vtkIdType t = 0; t < n; ++t)
  {
    const int64_t f = faces[t];
    inputFace->SetValue(
      t, (f >= 0 && f < static_cast<int64_t>(model.FaceToInput.size())) ? model.FaceToInput[f] : -1);
  }
  cd->AddArray(inputFace);
  SidesFromTets(mesh, output);
}

//------------------------------------------------------------------------------
void vtkFragmentMesher::Internals::ApplySeeds(vtkFragmentMesher* self, vtkPointSet* seeds,
  bool labelled, vtkUnstructuredGrid* tets, vtkPolyData* triangles)
{
  if (!seeds || seeds->GetNumberOfPoints() == 0 || tets->GetNumberOfCells() == 0)
  {
    return;
  }
  vtkPointData* pd = seeds->GetPointData();
  vtkDataArray* seedRegion = pd->GetArray(fragmesh::RegionIdName);
  auto* region = vtkTypeInt32Array::SafeDownCast(
    tets->GetCellData()->GetArray(fragmesh::RegionIdName));

  // The core region each seed lies in: the first seed of each region gives its attributes;
  // a seed with a negative RegionId (a TetGen volume hole) makes its region exterior.
  vtkNew<vtkStaticCellLocator> locator;
  locator->SetDataSet(tets);
  locator->BuildLocator();
  std::map<int32_t, vtkIdType> seedOf;
  std::set<int32_t> holes;
  for (vtkIdType s = 0; s < seeds->GetNumberOfPoints(); ++s)
  {
    double x[3], pcoords[3], weights[4];
    seeds->GetPoint(s, x);
    vtkNew<vtkGenericCell> cell;
    const vtkIdType t = locator->FindCell(x, 0.0, cell, pcoords, weights);
    if (t < 0)
    {
      vtkWarningWithObjectMacro(self,
        << "seed point " << s << " at (" << x[0] << ", " << x[1] << ", " << x[2]
        << ") lies outside every region; ignored");
      continue;
    }
    const int32_t r = region->GetValue(t);
    const double wanted = seedRegion ? seedRegion->GetComponent(s, 0) : 0.0;
    if (wanted < 0.0)
    {
      holes.insert(r);
      continue;
    }
    auto it = seedOf.emplace(r, s);
    if (!it.second)
    {
      vtkWarningWithObjectMacro(self,
        << "seed points " << it.first->second << " and " << s << " lie in the same region " << r
        << "; seed point " << s << " is ignored");
    }
    else if (labelled && seedRegion && wanted != r)
    {
      vtkWarningWithObjectMacro(self,
        << "seed point " << s << " says RegionId " << wanted << " but lies in region " << r
        << " of the labelled input; its attributes go to region " << r);
    }
  }

  // The final id of each core region: holes become exterior; for a model whose regions the
  // core found by flood fill the seeds name the regions, and regions without a seed are
  // numbered after the largest seed id, in the core's order.
  std::map<int32_t, int32_t> relabel;
  for (int32_t r : holes)
  {
    relabel[r] = FM_EXTERIOR;
  }
  int32_t next = 0;
  if (!labelled && seedRegion)
  {
    for (const auto& entry : seedOf)
    {
      const int32_t id = static_cast<int32_t>(seedRegion->GetComponent(entry.second, 0));
      relabel.emplace(entry.first, id);
      next = std::max(next, id + 1);
    }
  }
  const bool renumber = !labelled && seedRegion;
  auto finalId = [&](int32_t r) {
    if (r < 0)
    {
      return r;
    }
    auto it = relabel.emplace(r, renumber ? next : r);
    next += (it.second && renumber) ? 1 : 0;
    return it.first->second;
  };
  std::map<int32_t, vtkIdType> seedOfFinal;
  for (const auto& entry : seedOf)
  {
    if (!holes.count(entry.first))
    {
      seedOfFinal[finalId(entry.first)] = entry.second;
    }
  }
  for (vtkIdType t = 0; t < region->GetNumberOfValues(); ++t)
  {
    region->SetValue(t, finalId(region->GetValue(t)));
  }
  for (const char* name : { fragmesh::RegionPositiveName, fragmesh::RegionNegativeName })
  {
    auto* side = vtkTypeInt32Array::SafeDownCast(triangles->GetCellData()->GetArray(name));
    for (vtkIdType t = 0; side && t < side->GetNumberOfValues(); ++t)
    {
      side->SetValue(t, finalId(side->GetValue(t)));
    }
  }
  seedOf.swap(seedOfFinal);
  if (!holes.empty())
  {
    RemoveHoles(tets, triangles);
    region = vtkTypeInt32Array::SafeDownCast(
      tets->GetCellData()->GetArray(fragmesh::RegionIdName)); // replaced by RemoveHoles
  }

  // Copy every further seed array to the tets of the seed's region.
  vtkCellData* cd = tets->GetCellData();
  for (int a = 0; a < pd->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* source = pd->GetAbstractArray(a);
    const char* name = source ? source->GetName() : nullptr;
    if (!name || !std::strcmp(name, fragmesh::RegionIdName))
    {
      continue;
    }
    if (cd->GetAbstractArray(name))
    {
      vtkWarningWithObjectMacro(
        self, << "seed array " << name << " would replace an output array; ignored");
      continue;
    }
    auto target = vtk::TakeSmartPointer(source->NewInstance());
    target->SetName(name);
    target->SetNumberOfComponents(source->GetNumberOfComponents());
    target->SetNumberOfTuples(tets->GetNumberOfCells());
    if (auto* data = vtkDataArray::SafeDownCast(target))
    {
      // Tets of a region without a seed: NaN where the type has it, else 0.
      const bool real = data->GetDataType() == VTK_FLOAT || data->GetDataType() == VTK_DOUBLE;
      data->Fill(real ? vtkMath::Nan() : 0.0);
    }
    for (vtkIdType t = 0; t < tets->GetNumberOfCells(); ++t)
    {
      auto it = seedOf.find(region->GetValue(t));
      if (it != seedOf.end())
      {
        target->SetTuple(t, it->second, source);
      }
    }
    cd->AddArray(target);
  }
}

//------------------------------------------------------------------------------
// An empty output that downstream filters and writers accept: VTK 9.1's XML writer
// dereferences the cell array of a grid that has none.
void vtkFragmentMesher::Internals::MakeEmpty(vtkUnstructuredGrid* tets, vtkPolyData* triangles)
{
  tets->Initialize();
  triangles->Initialize();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  tets->SetPoints(points);
  tets->SetCells(VTK_TETRA, vtkNew<vtkCellArray>());
  triangles->SetPoints(points);
  triangles->SetPolys(vtkNew<vtkCellArray>());
}

//------------------------------------------------------------------------------
void vtkFragmentMesher::Internals::AddStatistics(
  const fm_mesh* mesh, vtkUnstructuredGrid* tets, vtkPolyData* triangles)
{
  vtkFieldData* field = tets->GetFieldData();
  fm_statistics s;
  std::memset(&s, 0, sizeof s);
  fm_mesh_statistics(mesh, &s);
#define FRAGMESH_STAT(Name, expression, isTime)                                                    \
  {                                                                                                \
    auto array = isTime ? vtkSmartPointer<vtkDataArray>(vtkSmartPointer<vtkDoubleArray>::New())   \
                        : vtkSmartPointer<vtkDataArray>(vtkSmartPointer<vtkTypeInt64Array>::New()); \
    array->SetName(#Name);                                                                         \
    array->SetNumberOfTuples(1);                                                                   \
    array->SetTuple1(0, static_cast<double>(expression));                                         \
    field->AddArray(array);                                                                        \
  }
  FRAGMESH_STATISTICS(FRAGMESH_STAT)
#undef FRAGMESH_STAT
  // Holes (seed points) remove tets after the core: the counts describe the output.
  field->GetArray("Tets")->SetTuple1(0, static_cast<double>(tets->GetNumberOfCells()));
  field->GetArray("ConstrainedTriangles")
    ->SetTuple1(0, static_cast<double>(triangles->GetNumberOfCells()));
  const std::pair<const char*, const int64_t*> histograms[] = {
    { fragmesh::MinDihedralBeforeName, s.min_dihedral_before },
    { fragmesh::MinDihedralAfterName, s.min_dihedral_after },
    { fragmesh::MaxDihedralBeforeName, s.max_dihedral_before },
    { fragmesh::MaxDihedralAfterName, s.max_dihedral_after },
  };
  for (const auto& h : histograms)
  {
    field->AddArray(MakeArray<vtkTypeInt64Array>(h.first, h.second, FM_HISTOGRAM_BINS, 1));
  }
}
