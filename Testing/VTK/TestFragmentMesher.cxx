/*
 * TestFragmentMesher -- vtkFragmentMesher on hand-made fragment models.
 *
 *   TestFragmentMesher CASE      (CASE: see the table at the end)
 *
 * Every expected value is computed here from the input (divergence-theorem volumes, face
 * areas and normals, dihedral angles by an edge-projection formula), never taken from the
 * filter or the core.
 */
#include "fragmeshArrayNames.h"
#include "vtkFragmentMesher.h"

#include "fragmesh.h"

#include "vtkCallbackCommand.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCellType.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkXMLPolyDataWriter.h"
#include "vtkXMLUnstructuredGridWriter.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace
{
int Failures = 0;

#define CHECK(condition, ...)                                                                      \
  do                                                                                               \
  {                                                                                                \
    if (!(condition))                                                                              \
    {                                                                                              \
      ++Failures;                                                                                  \
      std::printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #condition);                            \
      std::printf(__VA_ARGS__);                                                                    \
      std::printf("\n");                                                                           \
    }                                                                                              \
  } while (0)

using Vec = std::array<double, 3>;

Vec Sub(const Vec& a, const Vec& b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}
double Dot(const Vec& a, const Vec& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec Cross(const Vec& a, const Vec& b)
{
  return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
}
double Det(const Vec& a, const Vec& b, const Vec& c)
{
  return Dot(a, Cross(b, c));
}
bool Near(double a, double b, double relative)
{
  return std::fabs(a - b) <= relative * std::max(1.0, std::max(std::fabs(a), std::fabs(b)));
}

// Builds a fragment model from quads and triangles on merged points.
struct ModelBuilder
{
  std::map<Vec, vtkIdType> Index;
  vtkNew<vtkPoints> Points;
  vtkNew<vtkCellArray> Polys;
  std::vector<int> Fragment, Positive, Negative;

  vtkIdType Point(double x, double y, double z)
  {
    auto it = this->Index.find({ x, y, z });
    if (it != this->Index.end())
    {
      return it->second;
    }
    const vtkIdType id = this->Points->InsertNextPoint(x, y, z);
    this->Index[{ x, y, z }] = id;
    return id;
  }
  void Triangle(vtkIdType a, vtkIdType b, vtkIdType c, int f, int pos, int neg)
  {
    const vtkIdType ids[3] = { a, b, c };
    this->Polys->InsertNextCell(3, ids);
    this->Fragment.push_back(f);
    this->Positive.push_back(pos);
    this->Negative.push_back(neg);
  }
  // Quad a-b-c-d (right-hand rule gives the normal, which points to region pos).
  void Quad(const Vec& a, const Vec& b, const Vec& c, const Vec& d, int f, int pos, int neg)
  {
    const vtkIdType ia = this->Point(a[0], a[1], a[2]), ib = this->Point(b[0], b[1], b[2]),
                    ic = this->Point(c[0], c[1], c[2]), id = this->Point(d[0], d[1], d[2]);
    this->Triangle(ia, ib, ic, f, pos, neg);
    this->Triangle(ia, ic, id, f, pos, neg);
  }
  // The six sides of the box [x0,x1]x[y0,y1]x[z0,z1], normals outwards, region `inside`,
  // `outside` beyond each side (per side: -x +x -y +y -z +z), fragments first..first+5.
  void Box(double x0, double x1, double y0, double y1, double z0, double z1, int inside,
    const std::array<int, 6>& outside, int first, const std::array<bool, 6>& skip = {})
  {
    const Vec p[8] = { { x0, y0, z0 }, { x1, y0, z0 }, { x1, y1, z0 }, { x0, y1, z0 },
      { x0, y0, z1 }, { x1, y0, z1 }, { x1, y1, z1 }, { x0, y1, z1 } };
    const int sides[6][4] = { { 0, 4, 7, 3 }, { 1, 2, 6, 5 }, { 0, 1, 5, 4 }, { 3, 7, 6, 2 },
      { 0, 3, 2, 1 }, { 4, 5, 6, 7 } };
    for (int s = 0; s < 6; ++s)
    {
      if (!skip[s])
      {
        this->Quad(p[sides[s][0]], p[sides[s][1]], p[sides[s][2]], p[sides[s][3]], first + s,
          outside[s], inside);
      }
    }
  }
  vtkSmartPointer<vtkPolyData> Build(bool fragments = true, bool regions = true)
  {
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(this->Points);
    pd->SetPolys(this->Polys);
    auto add = [&pd](const char* name, const std::vector<int>& values) {
      vtkNew<vtkIntArray> a;
      a->SetName(name);
      for (int v : values)
      {
        a->InsertNextValue(v);
      }
      pd->GetCellData()->AddArray(a);
    };
    if (fragments)
    {
      add(fragmesh::FragmentIdName, this->Fragment);
    }
    if (regions)
    {
      add(fragmesh::RegionPositiveName, this->Positive);
      add(fragmesh::RegionNegativeName, this->Negative);
    }
    return pd;
  }
};

Vec PointOf(vtkPointSet* data, vtkIdType i)
{
  Vec p;
  data->GetPoint(i, p.data());
  return p;
}

// V_r of shared/data/README.md §1.2 (bounding-box centre subtracted, dangling faces skipped).
std::map<int, double> DivergenceVolumes(vtkPolyData* model)
{
  double b[6];
  model->GetBounds(b);
  const Vec centre = { (b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2 };
  vtkDataArray* pos = model->GetCellData()->GetArray(fragmesh::RegionPositiveName);
  vtkDataArray* neg = model->GetCellData()->GetArray(fragmesh::RegionNegativeName);
  std::map<int, double> v;
  for (vtkIdType c = 0; c < model->GetNumberOfCells(); ++c)
  {
    vtkIdType n;
    const vtkIdType* ids;
    model->GetCellPoints(c, n, ids);
    const double d = Det(Sub(PointOf(model, ids[0]), centre), Sub(PointOf(model, ids[1]), centre),
                       Sub(PointOf(model, ids[2]), centre)) /
      6.0;
    const int p = static_cast<int>(pos->GetTuple1(c)), q = static_cast<int>(neg->GetTuple1(c));
    if (p == q)
    {
      continue;
    }
    if (q >= 0)
    {
      v[q] += d;
    }
    if (p >= 0)
    {
      v[p] -= d;
    }
  }
  return v;
}

std::map<int, double> TetVolumes(vtkUnstructuredGrid* mesh)
{
  std::map<int, double> v;
  vtkDataArray* region = mesh->GetCellData()->GetArray(fragmesh::RegionIdName);
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
  {
    vtkIdType n;
    const vtkIdType* ids;
    mesh->GetCellPoints(c, n, ids);
    const Vec a = PointOf(mesh, ids[0]);
    v[static_cast<int>(region->GetTuple1(c))] +=
      Det(Sub(PointOf(mesh, ids[1]), a), Sub(PointOf(mesh, ids[2]), a), Sub(PointOf(mesh, ids[3]), a)) /
      6.0;
  }
  return v;
}

// The smallest angle between the two faces at each edge, from the projections of the two
// opposite vertices onto the plane normal to the edge.
double MinDihedral(vtkUnstructuredGrid* mesh, vtkIdType c)
{
  vtkIdType n;
  const vtkIdType* ids;
  mesh->GetCellPoints(c, n, ids);
  Vec p[4];
  for (int i = 0; i < 4; ++i)
  {
    p[i] = PointOf(mesh, ids[i]);
  }
  const int edges[6][4] = { { 0, 1, 2, 3 }, { 0, 2, 1, 3 }, { 0, 3, 1, 2 }, { 1, 2, 0, 3 },
    { 1, 3, 0, 2 }, { 2, 3, 0, 1 } };
  double best = 180.0;
  for (const auto& e : edges)
  {
    Vec axis = Sub(p[e[1]], p[e[0]]);
    const double len = std::sqrt(Dot(axis, axis));
    axis = { axis[0] / len, axis[1] / len, axis[2] / len };
    auto project = [&](const Vec& q) {
      Vec r = Sub(q, p[e[0]]);
      const double t = Dot(r, axis);
      return Vec{ r[0] - t * axis[0], r[1] - t * axis[1], r[2] - t * axis[2] };
    };
    const Vec u = project(p[e[2]]), w = project(p[e[3]]);
    const double angle =
      std::atan2(std::sqrt(Dot(Cross(u, w), Cross(u, w))), Dot(u, w)) * 180.0 / vtkMath::Pi();
    best = std::min(best, angle);
  }
  return best;
}

struct Run
{
  vtkNew<vtkFragmentMesher> Mesher;
  std::vector<std::string> Errors;
  vtkUnstructuredGrid* Mesh() { return vtkUnstructuredGrid::SafeDownCast(this->Mesher->GetOutputDataObject(0)); }
  vtkPolyData* Triangles() { return vtkPolyData::SafeDownCast(this->Mesher->GetOutputDataObject(1)); }

  static void OnError(vtkObject*, unsigned long, void* self, void* text)
  {
    static_cast<Run*>(self)->Errors.push_back(text ? static_cast<const char*>(text) : "");
  }
  vtkNew<vtkCallbackCommand> ErrorObserver;
  Run()
  {
    this->ErrorObserver->SetCallback(&Run::OnError);
    this->ErrorObserver->SetClientData(this);
    this->Mesher->AddObserver(vtkCommand::ErrorEvent, this->ErrorObserver);
  }
  bool Execute(vtkPolyData* model, vtkPointSet* seeds = nullptr)
  {
    this->Mesher->SetInputData(0, model);
    if (seeds)
    {
      this->Mesher->SetInputData(1, seeds);
    }
    this->Mesher->Update();
    if (this->Mesher->GetLastStatus() != 0)
    {
      std::printf("mesher failed: %s\n", this->Mesher->GetLastErrorMessage());
    }
    return this->Mesher->GetLastStatus() == 0;
  }
};

// The checks every successful run must pass, against the input `model`.
void CheckMesh(Run& run, vtkPolyData* model)
{
  vtkUnstructuredGrid* mesh = run.Mesh();
  vtkPolyData* tri = run.Triangles();
  CHECK(mesh->GetNumberOfCells() > 0, "no tets");
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
  {
    if (mesh->GetCellType(c) != VTK_TETRA)
    {
      CHECK(false, "cell %lld is of type %d", static_cast<long long>(c), mesh->GetCellType(c));
      break;
    }
  }
  // Region volumes equal the input's.
  const auto expected = DivergenceVolumes(model);
  const auto got = TetVolumes(mesh);
  CHECK(expected.size() == got.size(), "%zu regions expected, %zu meshed", expected.size(), got.size());
  for (const auto& e : expected)
  {
    const auto it = got.find(e.first);
    CHECK(it != got.end() && Near(it->second, e.second, 1e-9), "region %d: volume %.17g, expected %.17g",
      e.first, it == got.end() ? 0.0 : it->second, e.second);
  }
  // Arrays and their types.
  auto* region = mesh->GetCellData()->GetArray(fragmesh::RegionIdName);
  CHECK(region && region->GetDataType() == VTK_INT && region->GetNumberOfComponents() == 1,
    "RegionId is not a one-component Int32 cell array");
  auto* angle = mesh->GetCellData()->GetArray(fragmesh::MinDihedralAngleName);
  CHECK(angle != nullptr, "no MinDihedralAngle");
  for (vtkIdType c = 0; angle && c < mesh->GetNumberOfCells(); ++c)
  {
    const double mine = MinDihedral(mesh, c);
    if (!Near(angle->GetTuple1(c), mine, 1e-7))
    {
      CHECK(false, "tet %lld: MinDihedralAngle %.12g, computed here %.12g",
        static_cast<long long>(c), angle->GetTuple1(c), mine);
      break;
    }
  }
  // InputVertexId: input vertices keep their coordinates, Steiner points are -1, and every
  // input vertex used by a face is in the mesh.
  auto* vid = mesh->GetPointData()->GetArray(fragmesh::InputVertexIdName);
  CHECK(vid != nullptr, "no InputVertexId");
  std::set<vtkIdType> seen;
  for (vtkIdType i = 0; vid && i < mesh->GetNumberOfPoints(); ++i)
  {
    const vtkIdType v = static_cast<vtkIdType>(vid->GetTuple1(i));
    if (v < 0)
    {
      CHECK(v == -1, "InputVertexId %lld", static_cast<long long>(v));
      continue;
    }
    CHECK(v < model->GetNumberOfPoints() && PointOf(mesh, i) == PointOf(model, v),
      "mesh point %lld says input vertex %lld but has other coordinates", static_cast<long long>(i),
      static_cast<long long>(v));
    seen.insert(v);
  }
  for (vtkIdType c = 0; c < model->GetNumberOfCells(); ++c)
  {
    vtkIdType n;
    const vtkIdType* ids;
    model->GetCellPoints(c, n, ids);
    for (vtkIdType k = 0; k < n; ++k)
    {
      CHECK(seen.count(ids[k]), "input vertex %lld is missing from the mesh", static_cast<long long>(ids[k]));
    }
  }
  // Constrained triangles: each one lies in its input face with the same orientation and
  // labels, and the areas per input face add up.
  auto* face = tri->GetCellData()->GetArray(fragmesh::InputFaceIdName);
  auto* frag = tri->GetCellData()->GetArray(fragmesh::FragmentIdName);
  auto* pos = tri->GetCellData()->GetArray(fragmesh::RegionPositiveName);
  auto* neg = tri->GetCellData()->GetArray(fragmesh::RegionNegativeName);
  CHECK(face && frag && pos && neg, "the triangle output lacks an array");
  if (!(face && frag && pos && neg))
  {
    return;
  }
  vtkDataArray* inFrag = model->GetCellData()->GetArray(fragmesh::FragmentIdName);
  vtkDataArray* inPos = model->GetCellData()->GetArray(fragmesh::RegionPositiveName);
  vtkDataArray* inNeg = model->GetCellData()->GetArray(fragmesh::RegionNegativeName);
  std::map<vtkIdType, double> area;
  for (vtkIdType t = 0; t < tri->GetNumberOfCells(); ++t)
  {
    const vtkIdType f = static_cast<vtkIdType>(face->GetTuple1(t));
    if (f < 0 || f >= model->GetNumberOfCells())
    {
      CHECK(false, "triangle %lld: InputFaceId %lld", static_cast<long long>(t), static_cast<long long>(f));
      continue;
    }
    vtkIdType n, m;
    const vtkIdType *ids, *in;
    tri->GetCellPoints(t, n, ids);
    model->GetCellPoints(f, m, in);
    const Vec normal = Cross(Sub(PointOf(tri, ids[1]), PointOf(tri, ids[0])),
      Sub(PointOf(tri, ids[2]), PointOf(tri, ids[0])));
    const Vec inNormal = Cross(Sub(PointOf(model, in[1]), PointOf(model, in[0])),
      Sub(PointOf(model, in[2]), PointOf(model, in[0])));
    CHECK(Dot(normal, inNormal) > 0, "triangle %lld is not oriented like input face %lld",
      static_cast<long long>(t), static_cast<long long>(f));
    area[f] += std::sqrt(Dot(normal, normal)) / 2;
    if (inFrag)
    {
      CHECK(frag->GetTuple1(t) == inFrag->GetTuple1(f), "triangle %lld: FragmentId", static_cast<long long>(t));
    }
    if (inPos)
    {
      CHECK(pos->GetTuple1(t) == inPos->GetTuple1(f) && neg->GetTuple1(t) == inNeg->GetTuple1(f),
        "triangle %lld: region sides differ from input face %lld", static_cast<long long>(t),
        static_cast<long long>(f));
    }
  }
  for (vtkIdType f = 0; f < model->GetNumberOfCells(); ++f)
  {
    vtkIdType m;
    const vtkIdType* in;
    model->GetCellPoints(f, m, in);
    const Vec normal = Cross(Sub(PointOf(model, in[1]), PointOf(model, in[0])),
      Sub(PointOf(model, in[2]), PointOf(model, in[0])));
    const double expectedArea = std::sqrt(Dot(normal, normal)) / 2;
    CHECK(Near(area[f], expectedArea, 1e-9), "input face %lld: constrained area %.17g, expected %.17g",
      static_cast<long long>(f), area[f], expectedArea);
  }
  // Statistics in the field data agree with the data set.
  vtkDataArray* tets = mesh->GetFieldData()->GetArray("Tets");
  CHECK(tets && tets->GetTuple1(0) == mesh->GetNumberOfCells(), "field data Tets");
  vtkDataArray* points = mesh->GetFieldData()->GetArray("Points");
  CHECK(points && points->GetTuple1(0) == mesh->GetNumberOfPoints(), "field data Points");
}

ModelBuilder UnitCube()
{
  ModelBuilder b;
  b.Box(0, 1, 0, 1, 0, 1, 0, { -1, -1, -1, -1, -1, -1 }, 0);
  return b;
}

// Two unit boxes stacked in z: region 0 below, region 1 above, one shared interface.
ModelBuilder TwoBoxes()
{
  ModelBuilder b;
  b.Box(0, 1, 0, 1, 0, 1, 0, { -1, -1, -1, -1, -1, 1 }, 0, { false, false, false, false, false, true });
  b.Box(0, 1, 0, 1, 1, 2, 1, { -1, -1, -1, -1, 0, -1 }, 6);
  return b;
}

// A unit cube (region 0) inside the box [-1,2]^3 (region 1, volume 26): every edge manifold.
ModelBuilder NestedCubes()
{
  ModelBuilder b;
  b.Box(0, 1, 0, 1, 0, 1, 0, { 1, 1, 1, 1, 1, 1 }, 0);
  b.Box(-1, 2, -1, 2, -1, 2, 1, { -1, -1, -1, -1, -1, -1 }, 6);
  return b;
}

bool InUnitCube(const Vec& c)
{
  return c[0] > 0 && c[0] < 1 && c[1] > 0 && c[1] < 1 && c[2] > 0 && c[2] < 1;
}

//------------------------------------------------------------------------------
void OneRegion()
{
  ModelBuilder b = UnitCube();
  auto model = b.Build();
  Run run;
  CHECK(run.Execute(model), "meshing a cube failed");
  CheckMesh(run, model);
  const auto v = TetVolumes(run.Mesh());
  CHECK(v.size() == 1 && Near(v.begin()->second, 1.0, 1e-12), "unit cube volume");
}

void SeveralRegions()
{
  ModelBuilder b = TwoBoxes();
  auto model = b.Build();
  Run run;
  CHECK(run.Execute(model), "meshing two boxes failed");
  CheckMesh(run, model);
  // Every tet lies on the side of the interface its region says.
  auto* mesh = run.Mesh();
  auto* region = mesh->GetCellData()->GetArray(fragmesh::RegionIdName);
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
  {
    double centre[3] = { 0, 0, 0 };
    vtkIdType n;
    const vtkIdType* ids;
    mesh->GetCellPoints(c, n, ids);
    for (int i = 0; i < 4; ++i)
    {
      centre[2] += PointOf(mesh, ids[i])[2] / 4;
    }
    CHECK((centre[2] < 1.0) == (region->GetTuple1(c) == 0), "tet %lld at z=%g in region %g",
      static_cast<long long>(c), centre[2], region->GetTuple1(c));
  }
}

void DanglingFace()
{
  ModelBuilder b = UnitCube();
  // A square fault inside the cube, region 0 on both sides.
  b.Quad({ 0.25, 0.25, 0.5 }, { 0.75, 0.25, 0.5 }, { 0.75, 0.75, 0.5 }, { 0.25, 0.75, 0.5 }, 6, 0, 0);
  auto model = b.Build();
  Run run;
  CHECK(run.Execute(model), "meshing a cube with a dangling face failed");
  CheckMesh(run, model);
  double dangling = 0;
  auto* tri = run.Triangles();
  auto* frag = tri->GetCellData()->GetArray(fragmesh::FragmentIdName);
  for (vtkIdType t = 0; t < tri->GetNumberOfCells(); ++t)
  {
    if (frag->GetTuple1(t) == 6)
    {
      vtkIdType n;
      const vtkIdType* ids;
      tri->GetCellPoints(t, n, ids);
      const Vec c = Cross(Sub(PointOf(tri, ids[1]), PointOf(tri, ids[0])),
        Sub(PointOf(tri, ids[2]), PointOf(tri, ids[0])));
      dangling += std::sqrt(Dot(c, c)) / 2;
      CHECK(PointOf(tri, ids[0])[2] == 0.5 && PointOf(tri, ids[1])[2] == 0.5 && PointOf(tri, ids[2])[2] == 0.5,
        "a dangling-fragment triangle leaves the plane z = 0.5");
    }
  }
  CHECK(Near(dangling, 0.25, 1e-12), "dangling fragment area %.17g", dangling);
}

vtkSmartPointer<vtkPolyData> Seeds(const Vec& first = { 0.5, 0.5, 0.5 }, const Vec& second = { 0.3, 0.6, 1.7 })
{
  auto seeds = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> p;
  p->InsertNextPoint(first.data());
  p->InsertNextPoint(second.data());
  seeds->SetPoints(p);
  vtkNew<vtkIntArray> id;
  id->SetName(fragmesh::RegionIdName);
  id->InsertNextValue(7);
  id->InsertNextValue(3);
  vtkNew<vtkDoubleArray> porosity;
  porosity->SetName("Porosity");
  porosity->InsertNextValue(0.1);
  porosity->InsertNextValue(0.3);
  vtkNew<vtkStringArray> material;
  material->SetName("Material");
  material->InsertNextValue("sand");
  material->InsertNextValue("clay");
  seeds->GetPointData()->AddArray(id);
  seeds->GetPointData()->AddArray(porosity);
  seeds->GetPointData()->AddArray(material);
  return seeds;
}

// Attributes reach every tet of the seed's region; for an unlabelled model the seed's
// RegionId names the region.
void CheckSeedAttributes(Run& run, int lowerId, int upperId,
  const std::function<bool(const Vec&)>& inFirst = [](const Vec& c) { return c[2] < 1.0; })
{
  auto* mesh = run.Mesh();
  auto* region = mesh->GetCellData()->GetArray(fragmesh::RegionIdName);
  auto* porosity = mesh->GetCellData()->GetArray("Porosity");
  auto* material = vtkStringArray::SafeDownCast(mesh->GetCellData()->GetAbstractArray("Material"));
  CHECK(porosity && material, "seed arrays not copied");
  if (!porosity || !material)
  {
    return;
  }
  CHECK(porosity->GetDataType() == VTK_DOUBLE, "Porosity changed type");
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
  {
    vtkIdType n;
    const vtkIdType* ids;
    mesh->GetCellPoints(c, n, ids);
    Vec centre = { 0, 0, 0 };
    for (int i = 0; i < 4; ++i)
    {
      for (int k = 0; k < 3; ++k)
      {
        centre[k] += PointOf(mesh, ids[i])[k] / 4;
      }
    }
    const bool lower = inFirst(centre);
    CHECK(region->GetTuple1(c) == (lower ? lowerId : upperId), "tet %lld: RegionId %g",
      static_cast<long long>(c), region->GetTuple1(c));
    CHECK(porosity->GetTuple1(c) == (lower ? 0.1 : 0.3), "tet %lld: Porosity %g",
      static_cast<long long>(c), porosity->GetTuple1(c));
    CHECK(material->GetValue(c) == (lower ? "sand" : "clay"), "tet %lld: Material %s",
      static_cast<long long>(c), material->GetValue(c).c_str());
  }
}

void SeedsLabelled()
{
  ModelBuilder b = TwoBoxes();
  auto model = b.Build();
  auto seeds = Seeds();
  // Labelled input: the model's regions stay, the attributes follow the seeds' positions.
  vtkIntArray::SafeDownCast(seeds->GetPointData()->GetArray(fragmesh::RegionIdName))->SetValue(0, 0);
  vtkIntArray::SafeDownCast(seeds->GetPointData()->GetArray(fragmesh::RegionIdName))->SetValue(1, 1);
  Run run;
  CHECK(run.Execute(model, seeds), "meshing with seeds failed");
  CheckMesh(run, model);
  CheckSeedAttributes(run, 0, 1);
}

void SeedsUnlabelled()
{
  // No region arrays: the core finds the two regions, the seeds name them.
  ModelBuilder b = NestedCubes();
  auto model = b.Build(true, false);
  Run run;
  CHECK(run.Execute(model, Seeds({ 0.5, 0.5, 0.5 }, { -0.5, 0.25, 1.5 })),
    "meshing an unlabelled model with seeds failed");
  CheckSeedAttributes(run, 7, 3, InUnitCube);
  auto volumes = TetVolumes(run.Mesh());
  CHECK(volumes.size() == 2 && Near(volumes[7], 1.0, 1e-9) && Near(volumes[3], 26.0, 1e-9),
    "volumes of regions 7 and 3: %g %g", volumes[7], volumes[3]);
  // The triangle sides follow the renaming: the inner cube's normals point to 3, away from 7.
  auto* tri = run.Triangles();
  auto* pos = tri->GetCellData()->GetArray(fragmesh::RegionPositiveName);
  auto* neg = tri->GetCellData()->GetArray(fragmesh::RegionNegativeName);
  int inner = 0;
  for (vtkIdType t = 0; t < tri->GetNumberOfCells(); ++t)
  {
    vtkIdType n;
    const vtkIdType* ids;
    tri->GetCellPoints(t, n, ids);
    const Vec p = PointOf(tri, ids[0]);
    if (p[0] >= 0 && p[0] <= 1 && p[1] >= 0 && p[1] <= 1 && p[2] >= 0 && p[2] <= 1)
    {
      ++inner;
      CHECK(pos->GetTuple1(t) == 3 && neg->GetTuple1(t) == 7, "inner triangle sides %g/%g",
        pos->GetTuple1(t), neg->GetTuple1(t));
    }
  }
  CHECK(inner >= 12, "%d inner-cube triangles", inner);
}

void SeedHole()
{
  // A seed with RegionId -1 (a TetGen volume hole) makes its region exterior.
  ModelBuilder b = NestedCubes();
  auto model = b.Build();
  auto seeds = Seeds({ 0.5, 0.5, 0.5 }, { -0.5, 0.25, 1.5 });
  vtkIntArray::SafeDownCast(seeds->GetPointData()->GetArray(fragmesh::RegionIdName))->SetValue(0, -1);
  vtkIntArray::SafeDownCast(seeds->GetPointData()->GetArray(fragmesh::RegionIdName))->SetValue(1, 1);
  Run run;
  CHECK(run.Execute(model, seeds), "meshing with a hole failed");
  auto volumes = TetVolumes(run.Mesh());
  CHECK(volumes.size() == 1 && Near(volumes[1], 26.0, 1e-9), "after the hole: %zu regions, shell %g",
    volumes.size(), volumes[1]);
  auto* tri = run.Triangles();
  auto* pos = tri->GetCellData()->GetArray(fragmesh::RegionPositiveName);
  auto* neg = tri->GetCellData()->GetArray(fragmesh::RegionNegativeName);
  for (vtkIdType t = 0; t < tri->GetNumberOfCells(); ++t)
  {
    CHECK(pos->GetTuple1(t) >= 0 || neg->GetTuple1(t) >= 0, "triangle %lld exterior on both sides",
      static_cast<long long>(t));
    CHECK(neg->GetTuple1(t) != 0 && pos->GetTuple1(t) != 0, "triangle %lld still touches the hole",
      static_cast<long long>(t));
  }
  vtkDataArray* tets = run.Mesh()->GetFieldData()->GetArray("Tets");
  CHECK(tets && tets->GetTuple1(0) == run.Mesh()->GetNumberOfCells(), "field data Tets after holes");
  vtkDataArray* triangles = run.Mesh()->GetFieldData()->GetArray("ConstrainedTriangles");
  CHECK(triangles && triangles->GetTuple1(0) == tri->GetNumberOfCells(),
    "field data ConstrainedTriangles after holes");
  vtkDataArray* regions = run.Mesh()->GetFieldData()->GetArray("Regions");
  CHECK(regions && regions->GetTuple1(0) == 1, "field data Regions after the hole: %g",
    regions ? regions->GetTuple1(0) : -1.0);
  auto* porosity = run.Mesh()->GetCellData()->GetArray("Porosity");
  for (vtkIdType c = 0; porosity && c < porosity->GetNumberOfTuples(); ++c)
  {
    CHECK(porosity->GetTuple1(c) == 0.3, "shell tet %lld Porosity %g", static_cast<long long>(c),
      porosity->GetTuple1(c));
  }
}

void SeedWarnings()
{
  // Seeds the core ignores are named in warnings: one on the interface of the two boxes
  // (z = 1, exactly), one outside, one after another seed of its region.
  ModelBuilder b = TwoBoxes();
  auto model = b.Build();
  auto seeds = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> p;
  for (const Vec& x : { Vec{ 0.5, 0.5, 1.0 }, Vec{ 0.5, 0.5, 0.5 }, Vec{ 5, 5, 5 }, Vec{ 0.4, 0.5, 0.5 } })
  {
    p->InsertNextPoint(x.data());
  }
  seeds->SetPoints(p);
  vtkNew<vtkIntArray> id;
  id->SetName(fragmesh::RegionIdName);
  vtkNew<vtkDoubleArray> porosity;
  porosity->SetName("Porosity");
  for (int s = 0; s < 4; ++s)
  {
    id->InsertNextValue(0);
    porosity->InsertNextValue(0.1 * (s + 1));
  }
  seeds->GetPointData()->AddArray(id);
  seeds->GetPointData()->AddArray(porosity);
  Run run;
  std::vector<std::string> warnings;
  vtkNew<vtkCallbackCommand> observer;
  observer->SetCallback([](vtkObject*, unsigned long, void* list, void* text) {
    static_cast<std::vector<std::string>*>(list)->push_back(static_cast<const char*>(text));
  });
  observer->SetClientData(&warnings);
  run.Mesher->AddObserver(vtkCommand::WarningEvent, observer);
  CHECK(run.Execute(model, seeds), "meshing with seeds failed");
  const char* expected[] = { "seed point 0 at (0.5, 0.5, 1) lies on the interface between regions",
    "seed point 2 at (5, 5, 5) lies outside every region; ignored",
    "seed points 1 and 3 lie in the same region 0; seed point 3 is ignored" };
  CHECK(warnings.size() == 3, "%zu warnings, expected 3", warnings.size());
  for (const char* e : expected)
  {
    bool found = false;
    for (const auto& w : warnings)
    {
      found = found || w.find(e) != std::string::npos;
    }
    CHECK(found, "no warning '%s'", e);
  }
  // Only seed 1 gives attributes: the lower box has its Porosity, the upper none (NaN).
  auto* mesh = run.Mesh();
  auto* got = mesh->GetCellData()->GetArray("Porosity");
  CHECK(got != nullptr, "Porosity not copied");
  for (vtkIdType c = 0; got && c < mesh->GetNumberOfCells(); ++c)
  {
    vtkIdType n;
    const vtkIdType* ids;
    mesh->GetCellPoints(c, n, ids);
    double z = 0;
    for (int i = 0; i < 4; ++i)
    {
      z += PointOf(mesh, ids[i])[2] / 4;
    }
    const double v = got->GetTuple1(c);
    CHECK(z < 1.0 ? v == 0.2 : std::isnan(v), "tet %lld (centroid z %g): Porosity %g",
      static_cast<long long>(c), z, v);
  }
}

void Unlabelled()
{
  // No region arrays and no FragmentId: regions by flood fill, fragments by patches.
  ModelBuilder b = NestedCubes();
  auto model = b.Build(false, false);
  Run run;
  CHECK(run.Execute(model), "meshing an unlabelled model failed");
  auto volumes = TetVolumes(run.Mesh());
  std::multiset<long long> got;
  for (const auto& v : volumes)
  {
    got.insert(std::llround(v.second * 1e6));
  }
  CHECK(volumes.size() == 2 && got == std::multiset<long long>({ 1000000, 26000000 }),
    "%zu regions", volumes.size());
  for (const auto& v : volumes)
  {
    CHECK(Near(v.second, 1.0, 1e-9) || Near(v.second, 26.0, 1e-9), "region %d volume %.17g",
      v.first, v.second);
  }
  std::set<int> fragments;
  auto* frag = run.Triangles()->GetCellData()->GetArray(fragmesh::FragmentIdName);
  for (vtkIdType t = 0; frag && t < frag->GetNumberOfTuples(); ++t)
  {
    fragments.insert(static_cast<int>(frag->GetTuple1(t)));
  }
  CHECK(fragments.size() == 2, "%zu fragments found, expected 2 (the two surfaces)", fragments.size());
}

void UnlabelledInterface()
{
  // Two boxes sharing a face, no region arrays, no FragmentId: the rim of the interface is a
  // non-manifold edge (3 faces), which splits the patches, and the flood fill finds 2 regions.
  ModelBuilder b = TwoBoxes();
  auto model = b.Build(false, false);
  Run run;
  CHECK(run.Execute(model), "meshing an unlabelled two-region model failed");
  auto volumes = TetVolumes(run.Mesh());
  CHECK(volumes.size() == 2, "%zu regions", volumes.size());
  for (const auto& v : volumes)
  {
    CHECK(Near(v.second, 1.0, 1e-9), "region %d volume %.17g", v.first, v.second);
  }
  std::set<int> fragments;
  auto* frag = run.Triangles()->GetCellData()->GetArray(fragmesh::FragmentIdName);
  for (vtkIdType t = 0; frag && t < frag->GetNumberOfTuples(); ++t)
  {
    fragments.insert(static_cast<int>(frag->GetTuple1(t)));
  }
  CHECK(fragments.size() == 3, "%zu fragments found, expected 3", fragments.size());
}

void SeveralConnections()
{
  // The two boxes as two inputs (each with its own copy of the shared points).
  ModelBuilder lower, upper;
  lower.Box(0, 1, 0, 1, 0, 1, 0, { -1, -1, -1, -1, -1, 1 }, 0);
  upper.Box(0, 1, 0, 1, 1, 2, 1, { -1, -1, -1, -1, 0, -1 }, 6, { false, false, false, false, true, false });
  auto a = lower.Build(), c = upper.Build();
  Run run;
  run.Mesher->AddInputData(0, a);
  run.Mesher->AddInputData(0, c);
  run.Mesher->Update();
  CHECK(run.Mesher->GetLastStatus() == 0, "two connections: %s", run.Mesher->GetLastErrorMessage());
  auto volumes = TetVolumes(run.Mesh());
  CHECK(volumes.size() == 2 && Near(volumes[0], 1.0, 1e-9) && Near(volumes[1], 1.0, 1e-9),
    "two connections: volumes %g %g", volumes[0], volumes[1]);
  // InputFaceId numbers the faces of the connections one after the other.
  auto* face = run.Triangles()->GetCellData()->GetArray(fragmesh::InputFaceIdName);
  double largest = -1;
  for (vtkIdType t = 0; face && t < face->GetNumberOfTuples(); ++t)
  {
    largest = std::max(largest, face->GetTuple1(t));
  }
  CHECK(largest == a->GetNumberOfCells() + c->GetNumberOfCells() - 1, "largest InputFaceId %g", largest);
}

// A bad input gives an error naming the problem and empty outputs.
void ExpectFailure(vtkPolyData* model, const char* what, const char* expectedText)
{
  Run run;
  run.Execute(model);
  CHECK(run.Mesher->GetLastStatus() != 0, "%s: no failure status", what);
  CHECK(!run.Errors.empty(), "%s: no ErrorEvent", what);
  const std::string message = run.Mesher->GetLastErrorMessage();
  CHECK(!message.empty(), "%s: empty message", what);
  CHECK(!expectedText || message.find(expectedText) != std::string::npos,
    "%s: message '%s' lacks '%s'", what, message.c_str(), expectedText);
  CHECK(!run.Errors.empty() && run.Errors[0].find(message) != std::string::npos,
    "%s: the ErrorEvent does not carry the message", what);
  CHECK(run.Mesh()->GetNumberOfCells() == 0 && run.Mesh()->GetNumberOfPoints() == 0,
    "%s: tet output not empty", what);
  CHECK(run.Triangles()->GetNumberOfCells() == 0, "%s: triangle output not empty", what);
  // The empty outputs are still writable (VTK 9.1's XML writer crashes on a grid without a
  // cell array).
  vtkNew<vtkXMLUnstructuredGridWriter> tetWriter;
  tetWriter->WriteToOutputStringOn();
  tetWriter->SetInputData(run.Mesh());
  CHECK(tetWriter->Write() == 1, "%s: the empty tet output cannot be written", what);
  vtkNew<vtkXMLPolyDataWriter> triWriter;
  triWriter->WriteToOutputStringOn();
  triWriter->SetInputData(run.Triangles());
  CHECK(triWriter->Write() == 1, "%s: the empty triangle output cannot be written", what);
  std::printf("%s -> %s\n", what, message.c_str());
}

void BadInput()
{
  vtkNew<vtkPolyData> empty;
  ExpectFailure(empty, "empty input", "no polygons");

  ModelBuilder half = UnitCube();
  auto oneSide = half.Build();
  oneSide->GetCellData()->RemoveArray(fragmesh::RegionNegativeName);
  ExpectFailure(oneSide, "RegionPositive alone", "RegionNegative");

  ModelBuilder open;
  open.Box(0, 1, 0, 1, 0, 1, 0, { -1, -1, -1, -1, -1, -1 }, 0, { false, false, false, false, false, true });
  ExpectFailure(open.Build(), "open box", "fragmesh core");

  ModelBuilder crossing = UnitCube();
  // A square that pokes out of the cube through its +x side, labelled as inside.
  crossing.Quad({ 0.5, 0.25, 0.5 }, { 1.5, 0.25, 0.5 }, { 1.5, 0.75, 0.5 }, { 0.5, 0.75, 0.5 }, 6, 0, 0);
  ExpectFailure(crossing.Build(), "intersecting faces", "fragmesh core");

  ModelBuilder nan = UnitCube();
  auto nanModel = nan.Build();
  nanModel->GetPoints()->SetPoint(0, std::nan(""), 0, 0);
  ExpectFailure(nanModel, "NaN coordinate", "fragmesh core");

  // After a failure the same filter meshes a good model.
  Run run;
  run.Execute(empty);
  ModelBuilder good = UnitCube();
  auto goodModel = good.Build();
  CHECK(run.Execute(goodModel), "no recovery after a failure");
  CHECK(run.Mesh()->GetNumberOfCells() > 0, "no tets after recovery");
}

void ProgressAndAbort()
{
  ModelBuilder b = TwoBoxes();
  auto model = b.Build();
  struct Seen
  {
    std::vector<double> Values;
    std::set<std::string> Stages;
    bool Abort = false;
  } seen;
  auto onProgress = [](vtkObject* caller, unsigned long, void* data, void* value) {
    auto* s = static_cast<Seen*>(data);
    auto* m = static_cast<vtkFragmentMesher*>(caller);
    s->Values.push_back(*static_cast<double*>(value));
    if (m->GetProgressText())
    {
      s->Stages.insert(m->GetProgressText());
    }
    if (s->Abort)
    {
      m->SetAbortExecute(1);
    }
  };
  Run run;
  vtkNew<vtkCallbackCommand> observer;
  observer->SetCallback(onProgress);
  observer->SetClientData(&seen);
  run.Mesher->AddObserver(vtkCommand::ProgressEvent, observer);
  CHECK(run.Execute(model), "meshing failed");
  CHECK(!seen.Values.empty() && seen.Values.back() == 1.0, "progress does not end at 1");
  for (size_t i = 1; i < seen.Values.size(); ++i)
  {
    CHECK(seen.Values[i] >= seen.Values[i - 1], "progress went back from %g to %g",
      seen.Values[i - 1], seen.Values[i]);
  }
  CHECK(seen.Stages.size() >= 2, "%zu stage names reported", seen.Stages.size());
  for (const auto& s : seen.Stages)
  {
    std::printf("stage: %s\n", s.c_str());
  }

  // Abort at the first report inside the core: an error, empty output, no crash.
  seen = Seen();
  seen.Abort = true;
  run.Mesher->Modified();
  run.Mesher->Update();
  CHECK(run.Mesher->GetLastStatus() == FM_ERR_ABORTED, "abort gave status %d (%s)",
    run.Mesher->GetLastStatus(), run.Mesher->GetLastErrorMessage());
  CHECK(run.Mesh()->GetNumberOfCells() == 0, "aborted run has tets");
}

void Properties()
{
  vtkNew<vtkFragmentMesher> m;
  m->SetLattice(vtkFragmentMesher::LATTICE_HEXAGONAL);
  m->SetSpacing(0.125);
  m->SetRelativeSpacing(0.0625);
  m->SetLatticeCoarse(0.75);
  m->SetLatticeGuard(0.375);
  m->SetImprove(0);
  m->SetBadMinDihedral(11.5);
  m->SetBadMaxDihedral(161.5);
  m->SetImproveSeconds(2.5);
  m->SetImprovePasses(17);
  m->SetMemoryLimit(333);
  m->SetSeed(4242);
  m->SetThreads(3);
  std::ostringstream os;
  m->Print(os);
  const std::string text = os.str();
  const char* expected[] = { "Lattice: 2", "Spacing: 0.125", "RelativeSpacing: 0.0625",
    "LatticeCoarse: 0.75", "LatticeGuard: 0.375",
    "Improve: 0", "BadMinDihedral: 11.5", "BadMaxDihedral: 161.5", "ImproveSeconds: 2.5",
    "ImprovePasses: 17", "MemoryLimit: 333", "Seed: 4242", "Threads: 3" };
  for (const char* e : expected)
  {
    CHECK(text.find(e) != std::string::npos, "PrintSelf lacks '%s'", e);
  }
  m->SetBadMinDihedral(-5);
  CHECK(m->GetBadMinDihedral() == 0.0, "BadMinDihedral not clamped");
  m->SetLattice(9);
  CHECK(m->GetLattice() == vtkFragmentMesher::LATTICE_ADAPTIVE, "Lattice not clamped");
}

const std::map<std::string, std::function<void()>> Cases = {
  { "one_region", OneRegion },
  { "several_regions", SeveralRegions },
  { "dangling_face", DanglingFace },
  { "seeds_labelled", SeedsLabelled },
  { "seeds_unlabelled", SeedsUnlabelled },
  { "seed_hole", SeedHole },
  { "seed_warnings", SeedWarnings },
  { "unlabelled", Unlabelled },
  { "unlabelled_interface", UnlabelledInterface },
  { "several_connections", SeveralConnections },
  { "bad_input", BadInput },
  { "progress_abort", ProgressAndAbort },
  { "properties", Properties },
};
} // namespace

int main(int argc, char* argv[])
{
  if (argc != 2 || !Cases.count(argv[1]))
  {
    std::printf("usage: %s CASE; cases:", argv[0]);
    for (const auto& c : Cases)
    {
      std::printf(" %s", c.first.c_str());
    }
    std::printf("\n");
    return 2;
  }
  Cases.at(argv[1])();
  std::printf("%s: %d failure(s)\n", argv[1], Failures);
  return Failures ? 1 : 0;
}
