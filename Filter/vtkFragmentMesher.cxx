#include "vtkFragmentMesher.h"

#include "fragmeshArrayNames.h"
#include "fragmeshPiece.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkMultiProcessController.h"
#include "vtkCommunicator.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt8Array.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkVersion.h"

#include "fragmesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <unordered_map>
#include <utility>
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
  X(Seed, seed, 1)                                                                                 \
  X(Threads, threads, 1)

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
struct InterfacesDeleter
{
  void operator()(fm_interfaces* i) const { fm_interfaces_free(i); }
};

// An empty piece carries the (empty) global id arrays too, so that every piece has the
// same arrays.
void AddEmptyGlobalIds(vtkUnstructuredGrid* tets, vtkPolyData* triangles)
{
  if (tets->GetNumberOfPoints() > 0 || tets->GetPointData()->GetGlobalIds())
  {
    return;
  }
  vtkNew<vtkIdTypeArray> points, cells;
  points->SetName(fragmesh::GlobalPointIdsName);
  cells->SetName(fragmesh::GlobalCellIdsName);
  tets->GetPointData()->SetGlobalIds(points);
  triangles->GetPointData()->SetGlobalIds(points);
  tets->GetCellData()->SetGlobalIds(cells);
}

// One Int64 value as field data of the tets.
void AddCount(vtkUnstructuredGrid* tets, const char* name, int64_t value)
{
  vtkNew<vtkTypeInt64Array> array;
  array->SetName(name);
  array->SetNumberOfValues(1);
  array->SetValue(0, value);
  tets->GetFieldData()->AddArray(array);
}

// The model as handed to the core, and how to go back to the input's numbering.
struct ConvertedModel
{
  std::unique_ptr<fm_model, ModelDeleter> Model;
  std::vector<vtkIdType> VertexToInput; // merged vertex -> first input point (all connections)
  std::vector<vtkIdType> FaceToInput;   // model face -> input cell (all connections)
  // A mesh point -> the model vertex it is (values below VertexToInput.size()) or a larger
  // id; empty: point i is model vertex i (fm_mesh_build numbers them first).
  std::vector<int64_t> MeshToModelVertex;
  bool Labelled = false;
};

// The core's face -> the input cell it came from (-1 for none).
auto ToInputFace(const ConvertedModel& model)
{
  return [&model](int64_t f) -> vtkIdType {
    return f >= 0 && f < static_cast<int64_t>(model.FaceToInput.size()) ? model.FaceToInput[f]
                                                                          : -1;
  };
}

// The final region id -> the seed point whose attributes the region's tets take.
using RegionSeeds = std::unordered_map<int32_t, vtkIdType>;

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

// A result array of the core, handed over by fm_mesh_take_array, as the storage of a VTK
// array: adopted, not copied (VTK frees it with free()), so that the output does not hold the
// mesh a second time beside the core's result.
static_assert(sizeof(vtkIdType) == sizeof(int64_t), "the core's ids are adopted as vtkIdType");
template <typename ArrayT>
vtkSmartPointer<ArrayT> AdoptArray(
  const char* name, fm_mesh* mesh, fm_mesh_array which, vtkIdType n, int components)
{
  using Value = typename ArrayT::ValueType;
  auto array = vtkSmartPointer<ArrayT>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  Value* values = static_cast<Value*>(fm_mesh_take_array(mesh, which));
  if (values)
  {
    array->SetArray(values, n * components, 0, vtkAbstractArray::VTK_DATA_ARRAY_FREE);
  }
  return array;
}

// A result array of core ids, adopted like AdoptArray after each id is rewritten in place by
// toInput (the core's vertex or face -> the input's point or cell); n tuples.
template <typename ArrayT, typename Map>
vtkSmartPointer<ArrayT> AdoptMapped(
  const char* name, fm_mesh* mesh, fm_mesh_array which, vtkIdType n, int components, Map toInput)
{
  static_assert(sizeof(typename ArrayT::ValueType) == sizeof(int64_t), "ids are 64-bit");
  auto array = AdoptArray<ArrayT>(name, mesh, which, n, components);
  if (array->GetNumberOfValues() == n * components)
  {
    for (vtkIdType i = 0; i < n * components; ++i)
    {
      array->SetValue(i, toInput(array->GetValue(i)));
    }
  }
  else // the core keeps no such array: none of the ids apply
  {
    array->SetNumberOfTuples(n);
    array->Fill(-1);
  }
  return array;
}

// Cells of one size whose connectivity is the core's array `which` (adopted).
vtkSmartPointer<vtkCellArray> AdoptCells(fm_mesh* mesh, fm_mesh_array which, vtkIdType n, int size)
{
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(n + 1);
  for (vtkIdType i = 0; i <= n; ++i)
  {
    offsets->SetValue(i, i * size);
  }
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, AdoptArray<vtkIdTypeArray>("", mesh, which, n * size, 1));
  return cells;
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
  // Each hands the core's arrays it can use as they are over to the output (the mesh keeps
  // the others, which are copied with their ids mapped to the input's).
  static void ConvertTets(fm_mesh* mesh, const ConvertedModel& model, vtkUnstructuredGrid* output);
  static void ConvertTriangles(fm_mesh* mesh, const ConvertedModel& model,
    vtkUnstructuredGrid* tets, vtkPolyData* output);
  static bool ApplySeeds(vtkFragmentMesher* self, vtkPointSet* seeds, bool labelled,
    fm_mesh* mesh, RegionSeeds& seedOf);
  static void CopySeedAttributes(vtkFragmentMesher* self, vtkPointSet* seeds,
    const RegionSeeds& seedOf, vtkUnstructuredGrid* tets);
  static void AddStatistics(const fm_mesh* mesh, vtkUnstructuredGrid* tets);
  // The three above: a built mesh as the two outputs with the run's statistics.
  static void ConvertMesh(fm_mesh* mesh, const ConvertedModel& model, vtkUnstructuredGrid* tets,
    vtkPolyData* triangles)
  {
    ConvertTets(mesh, model, tets);
    ConvertTriangles(mesh, model, tets, triangles);
    AddStatistics(mesh, tets);
  }
  static bool FailCore(vtkFragmentMesher* self, fm_status status, const fm_error& error);
  static void MeshPiece(vtkFragmentMesher* self, ConvertedModel& model, vtkPointSet* seeds,
    int piece, int pieces, vtkUnstructuredGrid* tets, vtkPolyData* triangles);
  static void ConvertPart(fm_mesh* part, const ConvertedModel& model, int64_t base,
    vtkUnstructuredGrid* tets,
    vtkPolyData* triangles);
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
int vtkFragmentMesher::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  for (int port = 0; port < 2; ++port)
  {
    outputVector->GetInformationObject(port)->Set(CAN_HANDLE_PIECE_REQUEST(), 1);
  }
  return 1;
}

// Every piece meshes the whole model, so each input is asked for whole.
int vtkFragmentMesher::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  for (int port = 0; port < 2; ++port)
  {
    for (int c = 0; c < inputVector[port]->GetNumberOfInformationObjects(); ++c)
    {
      vtkInformation* info = inputVector[port]->GetInformationObject(c);
      info->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
      info->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
      info->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
    }
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkFragmentMesher::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int pieces = std::max(1,
    outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())
      ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())
      : 1);
  const int piece = outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
    ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
    : 0;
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
  if (pieces > 1)
  {
    Internals::MeshPiece(this, model, seeds, piece, pieces, tets, triangles);
    AddCount(tets, fragmesh::StatusName, this->LastStatus);
    this->UpdateProgress(1.0);
    return 1;
  }
  fm_options options = Internals::MakeCoreOptions(this);
  fm_mesh* built = nullptr;
  fm_error error;
  std::memset(&error, 0, sizeof error);
  const fm_status status = fm_mesh_build(model.Model.get(), &options, &built, &error);
  std::unique_ptr<fm_mesh, MeshDeleter> mesh(built);
  model.Model.reset(); // the core keeps no reference to it; the id maps are what is left to use
  if (status != FM_OK || !mesh)
  {
    Internals::FailCore(this, status, error);
    return 1;
  }
  RegionSeeds seedOf;
  if (!Internals::ApplySeeds(this, seeds, model.Labelled, mesh.get(), seedOf))
  {
    return 1;
  }
  Internals::ConvertMesh(mesh.get(), model, tets, triangles);
  Internals::CopySeedAttributes(this, seeds, seedOf, tets);
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
// Piece `piece` of `pieces`. The interface stage (every face triangulated once, the same on
// every process) splits the regions into parts of about equal work (fm_interfaces_balance).
// Under MPI with one process per piece, each process meshes its part alone with its
// interface triangles frozen (fm_part_build); interface points keep their interface-stage
// index as global id, interior points and tets follow part after part (one gather of every
// process's counts), so the ids are dense. When a part cannot be built that way (a
// frozen edge that recovery had to split), every process learns it (one reduction) and all
// fall back to the whole mesh, of which each keeps its part (fragmeshPiece.h) - as a single
// process asked for pieces one by one always does, since it could not share the work.
void vtkFragmentMesher::Internals::MeshPiece(vtkFragmentMesher* self, ConvertedModel& model,
  vtkPointSet* seeds, int piece, int pieces, vtkUnstructuredGrid* tets, vtkPolyData* triangles)
{
  if (seeds && seeds->GetNumberOfPoints() > 0)
  {
    self->Fail(FM_ERR_ARGUMENT,
      "seed points are not supported when the mesh is built in pieces (" +
        std::to_string(pieces) + " here): label the model's regions instead");
    return;
  }
  fm_options options = MakeCoreOptions(self);
  fm_error error;
  std::memset(&error, 0, sizeof error);
  fm_interfaces* built = nullptr;
  fm_status status = fm_interfaces_build(model.Model.get(), &options, nullptr, 0, &built, &error);
  std::unique_ptr<fm_interfaces, InterfacesDeleter> ifc(built);
  if (status == FM_OK)
  {
    status = fm_interfaces_balance(ifc.get(), pieces, &error);
  }
  if (status != FM_OK)
  {
    FailCore(self, status, error);
    return;
  }
  const int32_t* partOf = fm_interfaces_part_of_region(ifc.get());
  const std::vector<int32_t> regionPart(partOf, partOf + fm_interfaces_num_regions(ifc.get()));
  const bool empty =
    std::find(regionPart.begin(), regionPart.end(), piece) == regionPart.end();

  vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
  if (controller && controller->GetNumberOfProcesses() == pieces &&
    controller->GetLocalProcessId() == piece)
  {
    fm_part_report report;
    std::memset(&report, 0, sizeof report);
    fm_mesh* part = nullptr;
    status = empty ? FM_OK : fm_part_build(ifc.get(), piece, &options, &report, &part, &error);
    std::unique_ptr<fm_mesh, MeshDeleter> mesh(part);
    // every process's outcome and counts, so that all agree on the fallback and number the
    // interior points and the tets densely, part after part
    vtkIdType mine[3] = { status == FM_OK ? 1 : 0,
      part ? fm_mesh_num_points(part) - fm_part_num_shared_points(ifc.get(), piece) : 0,
      part ? fm_mesh_num_tets(part) : 0 };
    std::vector<vtkIdType> all(3 * static_cast<size_t>(pieces));
    controller->AllGather(mine, all.data(), 3);
    int everyOk = 1;
    int64_t firstInterior = fm_interfaces_num_points(ifc.get()), firstTet = 0;
    for (int p = 0; p < pieces; ++p)
    {
      everyOk &= all[3 * p] == 1;
      firstInterior += p < piece ? all[3 * p + 1] : 0;
      firstTet += p < piece ? all[3 * p + 2] : 0;
    }
    std::vector<int64_t> ids(static_cast<size_t>(part ? fm_mesh_num_points(part) : 0));
    if (everyOk && part)
    {
      status = fm_part_global_ids(ifc.get(), piece, part, firstInterior, ids.data(), &error);
      if (status != FM_OK)
      {
        FailCore(self, status, error); // the part's own mesh: cannot fail once it was built
        return;
      }
    }
    const int ok = static_cast<int>(mine[0]);
    if (everyOk)
    {
      if (part)
      {
        model.MeshToModelVertex = std::move(ids);
        ConvertPart(part, model, firstTet, tets, triangles);
        AddCount(tets, fragmesh::PartBuildsName, report.attempts);
      }
      AddCount(tets, fragmesh::MeshedInPartsName, 1);
      AddEmptyGlobalIds(tets, triangles);
      return;
    }
    if (!ok)
    {
      vtkWarningWithObjectMacro(self,
        << "part " << piece << " of " << pieces << " cannot be meshed alone: " << error.message
        << "; every piece is cut from the whole mesh instead");
    }
  }
  if (!empty)
  {
    fm_mesh* whole = nullptr;
    status = fm_mesh_build(model.Model.get(), &options, &whole, &error);
    std::unique_ptr<fm_mesh, MeshDeleter> mesh(whole);
    if (status != FM_OK || !mesh)
    {
      FailCore(self, status, error);
      return;
    }
    ConvertMesh(whole, model, tets, triangles);
    fragmesh::ExtractPiece(tets, triangles, regionPart, piece);
  }
  AddCount(tets, fragmesh::MeshedInPartsName, 0);
  AddEmptyGlobalIds(tets, triangles);
}

// A part mesh as the two outputs, with its global ids: the points' are model.MeshToModelVertex
// (interface points below the model's vertex count are its vertices), the tets' follow base.
void vtkFragmentMesher::Internals::ConvertPart(fm_mesh* part, const ConvertedModel& model,
  int64_t base, vtkUnstructuredGrid* tets, vtkPolyData* triangles)
{
  ConvertMesh(part, model, tets, triangles);
  vtkNew<vtkIdTypeArray> pointIds;
  pointIds->SetName(fragmesh::GlobalPointIdsName);
  const std::vector<int64_t>& ids = model.MeshToModelVertex; // the global ids
  pointIds->SetNumberOfValues(static_cast<vtkIdType>(ids.size()));
  std::copy(ids.begin(), ids.end(), pointIds->GetPointer(0));
  tets->GetPointData()->SetGlobalIds(pointIds);
  triangles->GetPointData()->SetGlobalIds(pointIds);
  vtkNew<vtkIdTypeArray> cellIds;
  cellIds->SetName(fragmesh::GlobalCellIdsName);
  cellIds->SetNumberOfValues(tets->GetNumberOfCells());
  for (vtkIdType t = 0; t < tets->GetNumberOfCells(); ++t)
  {
    cellIds->SetValue(t, base + t);
  }
  tets->GetCellData()->SetGlobalIds(cellIds);
}

//------------------------------------------------------------------------------
bool vtkFragmentMesher::Internals::FailCore(
  vtkFragmentMesher* self, fm_status status, const fm_error& error)
{
  const std::string message = error.message[0] ? error.message : "(no message)";
  return self->Fail(status != FM_OK ? status : FM_ERR_INTERNAL,
    std::string("fragmesh core: ") + fm_status_name(status) + ": " + message);
}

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
  fm_model* model = nullptr;
  fm_status status = fm_model_create(&model);
  out.Model.reset(model);
  if (status != FM_OK)
  {
    return self->Fail(status, "fragmesh core: " + std::string(fm_status_name(status)));
  }
  vtkIdType pointOffset = 0, cellOffset = 0;
  int withFragments = 0, withRegions = 0;
  std::vector<double> xyz;
  std::vector<int64_t> vertices;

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

    // Every point of every connection, numbered across the connections; the core merges.
    xyz.resize(3 * static_cast<size_t>(input->GetNumberOfPoints()));
    for (vtkIdType i = 0; i < input->GetNumberOfPoints(); ++i)
    {
      input->GetPoint(i, &xyz[3 * i]);
    }
    status = fm_model_add_vertices(model, xyz.data(), input->GetNumberOfPoints());

    // Polygons with their labels; cell ids of polygons follow the verts and lines.
    const vtkIdType firstPoly = input->GetNumberOfVerts() + input->GetNumberOfLines();
    auto polys = vtk::TakeSmartPointer(input->GetPolys()->NewIterator());
    vtkIdType k = 0;
    for (polys->GoToFirstCell(); status == FM_OK && !polys->IsDoneWithTraversal();
         polys->GoToNextCell(), ++k)
    {
      vtkIdType n;
      const vtkIdType* ids;
      polys->GetCurrentCell(n, ids);
      const vtkIdType cell = firstPoly + k;
      int32_t label[3] = { 0, FM_UNLABELLED, FM_UNLABELLED }; // fragment, positive, negative
      if (n < 3)
      {
        return self->Fail(FM_ERR_ARGUMENT,
          "cell " + std::to_string(cell) + " of " + where + " is a polygon with " +
            std::to_string(n) + " points");
      }
      vertices.assign(ids, ids + n);
      for (int64_t& v : vertices)
      {
        v += pointOffset;
      }
      if ((fragment && !ReadLabel(fragment, cell, label[0])) ||
        (positive && !ReadLabel(positive, cell, label[1])) ||
        (negative && !ReadLabel(negative, cell, label[2])))
      {
        return self->Fail(FM_ERR_ARGUMENT,
          "cell " + std::to_string(cell) + " of " + where +
            " has a FragmentId/RegionPositive/RegionNegative value that is not an integer");
      }
      status = fm_model_add_face(
        model, vertices.data(), static_cast<int>(n), label[0], label[1], label[2]);
      if (status != FM_OK)
      {
        return self->Fail(status,
          "fragmesh core: " + std::string(fm_status_name(status)) + ": rejected face " +
            std::to_string(out.FaceToInput.size()) + " (input cell " +
            std::to_string(cellOffset + cell) + ", fragment " + std::to_string(label[0]) + ")");
      }
      out.FaceToInput.push_back(cellOffset + cell);
    }
    if (status != FM_OK)
    {
      return self->Fail(status,
        "fragmesh core: " + std::string(fm_status_name(status)) + ": could not build the model");
    }
    pointOffset += input->GetNumberOfPoints();
    cellOffset += input->GetNumberOfCells();
  }
  if (out.FaceToInput.empty())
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

  // Coincident points become one vertex; the output names each by its first input point.
  std::vector<int64_t> vertexOf(static_cast<size_t>(pointOffset));
  fm_error error;
  status = fm_model_merge_coincident_vertices(model, vertexOf.data(), &error);
  if (status == FM_OK && withFragments == 0)
  {
    status = fm_model_assign_patch_fragments(model, &error);
  }
  if (status != FM_OK)
  {
    return self->Fail(
      status, "fragmesh core: " + std::string(fm_status_name(status)) + ": " + error.message);
  }
  for (vtkIdType i = 0; i < pointOffset; ++i)
  {
    if (vertexOf[i] == static_cast<int64_t>(out.VertexToInput.size()))
    {
      out.VertexToInput.push_back(i);
    }
  }
  return true;
}

//------------------------------------------------------------------------------
void vtkFragmentMesher::Internals::ConvertTets(
  fm_mesh* mesh, const ConvertedModel& model, vtkUnstructuredGrid* output)
{
  const vtkIdType np = fm_mesh_num_points(mesh);
  const vtkIdType nt = fm_mesh_num_tets(mesh);

  const uint8_t* kinds = fm_mesh_point_kinds(mesh);
  vtkNew<vtkIdTypeArray> inputVertex;
  inputVertex->SetName(fragmesh::InputVertexIdName);
  inputVertex->SetNumberOfValues(np);
  const vtkIdType modelVertices = static_cast<vtkIdType>(model.VertexToInput.size());
  const auto modelVertex = [&model](int64_t v) -> int64_t {
    return model.MeshToModelVertex.empty() || v < 0 ? v : model.MeshToModelVertex[v];
  };
  for (vtkIdType i = 0; i < np; ++i)
  {
    const int64_t v = modelVertex(i);
    const bool input = v < modelVertices && (!kinds || kinds[i] == FM_POINT_INPUT);
    inputVertex->SetValue(i, input ? model.VertexToInput[v] : -1);
  }
  output->GetPointData()->AddArray(inputVertex);
  if (kinds)
  {
    output->GetPointData()->AddArray(
      AdoptArray<vtkUnsignedCharArray>(fragmesh::PointKindName, mesh, FM_ARRAY_POINT_KINDS, np, 1));
  }
  // The constraint record and the forced causes name the core's vertices and faces; they
  // are rewritten to the input's point and cell ids (-1 stays -1).
  const auto toInputPoint = [&model, &modelVertex](int64_t point) -> vtkIdType {
    const int64_t v = modelVertex(point);
    return v >= 0 && v < static_cast<int64_t>(model.VertexToInput.size()) ? model.VertexToInput[v]
                                                                            : -1;
  };
  if (fm_mesh_point_edge(mesh) && fm_mesh_point_face(mesh))
  {
    output->GetPointData()->AddArray(AdoptMapped<vtkIdTypeArray>(
      fragmesh::ConstraintEdgeName, mesh, FM_ARRAY_POINT_EDGE, np, 2, toInputPoint));
    output->GetPointData()->AddArray(AdoptMapped<vtkIdTypeArray>(fragmesh::ConstraintFaceName,
      mesh, FM_ARRAY_POINT_FACE, np, 1, ToInputFace(model)));
  }

  output->GetCellData()->AddArray(
    AdoptArray<vtkTypeInt32Array>(fragmesh::RegionIdName, mesh, FM_ARRAY_TET_REGIONS, nt, 1));
  vtkNew<vtkDoubleArray> minAngle;
  minAngle->SetName(fragmesh::MinDihedralAngleName);
  minAngle->SetNumberOfValues(nt);
  vtkNew<vtkDoubleArray> maxAngle;
  maxAngle->SetName(fragmesh::MaxDihedralAngleName);
  maxAngle->SetNumberOfValues(nt);
  fm_mesh_tet_dihedral_range(mesh, minAngle->GetPointer(0), maxAngle->GetPointer(0));
  output->GetCellData()->AddArray(minAngle);
  output->GetCellData()->AddArray(maxAngle);
  // What needs the points and tets is done: hand them over.
  vtkNew<vtkPoints> points;
  points->SetData(AdoptArray<vtkDoubleArray>("Points", mesh, FM_ARRAY_POINTS, np, 3));
  output->SetPoints(points);
  output->SetCells(VTK_TETRA, AdoptCells(mesh, FM_ARRAY_TETS, nt, 4));

  // The certificate of each forced bad tet (fm_forced_kind values 0..2 read the same as
  // Int8); its ids are input point ids like InputVertexId.
  static_assert(sizeof(vtkTypeInt8) == sizeof(uint8_t), "the kinds are adopted as Int8");
  auto cause = AdoptArray<vtkTypeInt8Array>(
    fragmesh::ForcedCauseName, mesh, FM_ARRAY_TET_FORCED_KIND, nt, 1);
  if (cause->GetNumberOfValues() != nt)
  {
    cause->SetNumberOfValues(nt);
    cause->Fill(FM_FORCED_NONE);
  }
  output->GetCellData()->AddArray(cause);
  output->GetCellData()->AddArray(AdoptMapped<vtkTypeInt64Array>(
    fragmesh::ForcedCauseIdsName, mesh, FM_ARRAY_TET_FORCED_IDS, nt, 2, toInputPoint));
}

void vtkFragmentMesher::Internals::ConvertTriangles(
  fm_mesh* mesh, const ConvertedModel& model, vtkUnstructuredGrid* tets, vtkPolyData* output)
{
  const vtkIdType n = fm_mesh_num_triangles(mesh);
  output->SetPoints(tets->GetPoints());
  output->SetPolys(AdoptCells(mesh, FM_ARRAY_TRIANGLES, n, 3));
  output->GetPointData()->AddArray(tets->GetPointData()->GetArray(fragmesh::InputVertexIdName));
  vtkCellData* cd = output->GetCellData();
  cd->AddArray(AdoptArray<vtkTypeInt32Array>(
    fragmesh::FragmentIdName, mesh, FM_ARRAY_TRIANGLE_FRAGMENTS, n, 1));
  cd->AddArray(AdoptArray<vtkTypeInt32Array>(
    fragmesh::RegionPositiveName, mesh, FM_ARRAY_TRIANGLE_REGION_POSITIVE, n, 1));
  cd->AddArray(AdoptArray<vtkTypeInt32Array>(
    fragmesh::RegionNegativeName, mesh, FM_ARRAY_TRIANGLE_REGION_NEGATIVE, n, 1));
  cd->AddArray(AdoptMapped<vtkIdTypeArray>(
    fragmesh::InputFaceIdName, mesh, FM_ARRAY_TRIANGLE_FACES, n, 1, ToInputFace(model)));
}

//------------------------------------------------------------------------------
bool vtkFragmentMesher::Internals::ApplySeeds(
  vtkFragmentMesher* self, vtkPointSet* seeds, bool labelled, fm_mesh* mesh, RegionSeeds& seedOf)
{
  const vtkIdType n = seeds ? seeds->GetNumberOfPoints() : 0;
  if (n == 0)
  {
    return true;
  }
  vtkDataArray* seedRegion = seeds->GetPointData()->GetArray(fragmesh::RegionIdName);
  std::vector<double> xyz(3 * static_cast<size_t>(n));
  std::vector<int32_t> ids(static_cast<size_t>(n));
  for (vtkIdType s = 0; s < n; ++s)
  {
    seeds->GetPoint(s, &xyz[3 * s]);
    const double id = seedRegion ? seedRegion->GetComponent(s, 0) : 0.0;
    ids[s] = id < 0.0 ? -1 : static_cast<int32_t>(std::min(id, 2147483647.0));
  }
  std::vector<fm_seed_result> results(static_cast<size_t>(n));
  fm_error error;
  const fm_status status = fm_mesh_apply_region_seeds(mesh, xyz.data(),
    seedRegion ? ids.data() : nullptr, n, labelled ? 0 : 1, results.data(), &error);
  if (status != FM_OK)
  {
    return self->Fail(
      status, "fragmesh core: " + std::string(fm_status_name(status)) + ": " + error.message);
  }

  // The warnings name the seeds by their index and the regions as the core found them.
  for (vtkIdType s = 0; s < n; ++s)
  {
    const fm_seed_result& r = results[s];
    const double* x = &xyz[3 * s];
    switch (r.outcome)
    {
      case FM_SEED_APPLIED:
      case FM_SEED_HOLE:
        break;
      case FM_SEED_OTHER_REGION:
        vtkWarningWithObjectMacro(self,
          << "seed point " << s << " says RegionId " << seedRegion->GetComponent(s, 0)
          << " but lies in region " << r.found_region
          << " of the labelled input; its attributes go to region " << r.found_region);
        break;
      case FM_SEED_IN_HOLE:
        vtkWarningWithObjectMacro(self,
          << "seed point " << s << " lies in region " << r.found_region << ", which seed point "
          << r.other_seed << " makes a hole; seed point " << s << " is ignored");
        break;
      case FM_SEED_REPEATED:
        vtkWarningWithObjectMacro(self,
          << "seed points " << r.other_seed << " and " << s << " lie in the same region "
          << r.found_region << "; seed point " << s << " is ignored");
        break;
      case FM_SEED_SHARED_ID:
        vtkWarningWithObjectMacro(self,
          << "seed points " << s << " and " << r.other_seed << " give regions the same RegionId "
          << r.region << "; the merged region takes the attributes of seed point "
          << r.other_seed);
        break;
      case FM_SEED_ON_INTERFACE:
        vtkWarningWithObjectMacro(self,
          << "seed point " << s << " at (" << x[0] << ", " << x[1] << ", " << x[2]
          << ") lies on the interface between regions " << r.found_region << " and "
          << r.other_region << "; ignored");
        break;
      case FM_SEED_OUTSIDE:
      default:
        vtkWarningWithObjectMacro(self,
          << "seed point " << s << " at (" << x[0] << ", " << x[1] << ", " << x[2]
          << ") lies outside every region; ignored");
        break;
    }
    if (r.outcome == FM_SEED_APPLIED || r.outcome == FM_SEED_OTHER_REGION)
    {
      seedOf.emplace(r.region, s); // one seed per region (the core's contract)
    }
  }
  return true;
}

// Copies every further seed array to the tets of the region the seed names.
void vtkFragmentMesher::Internals::CopySeedAttributes(
  vtkFragmentMesher* self, vtkPointSet* seeds, const RegionSeeds& seedOf, vtkUnstructuredGrid* tets)
{
  if (seedOf.empty())
  {
    return;
  }
  vtkPointData* pd = seeds->GetPointData();
  vtkCellData* cd = tets->GetCellData();
  auto* region = vtkTypeInt32Array::SafeDownCast(cd->GetArray(fragmesh::RegionIdName));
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
void vtkFragmentMesher::Internals::AddStatistics(const fm_mesh* mesh, vtkUnstructuredGrid* tets)
{
  vtkFieldData* field = tets->GetFieldData();
  fm_statistics s;
  std::memset(&s, 0, sizeof s);
  fm_mesh_statistics(mesh, &s);
#define FRAGMESH_STAT(Name, expression, kind) /* kind 0: a count, else a real */                   \
  {                                                                                                \
    auto array = kind ? vtkSmartPointer<vtkDataArray>(vtkSmartPointer<vtkDoubleArray>::New())      \
                        : vtkSmartPointer<vtkDataArray>(vtkSmartPointer<vtkTypeInt64Array>::New()); \
    array->SetName(#Name);                                                                         \
    array->SetNumberOfTuples(1);                                                                   \
    array->SetTuple1(0, static_cast<double>(expression));                                         \
    field->AddArray(array);                                                                        \
  }
  FRAGMESH_STATISTICS(FRAGMESH_STAT)
#undef FRAGMESH_STAT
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
