/**
 * @class   vtkFragmentMesher
 * @brief   constrained, region-classified tetrahedral mesh of a fragment model
 *
 * vtkFragmentMesher hands a fragment model (shared/data/README.md) to the fragmesh core and
 * returns its tetrahedral mesh. Every meshing decision is the core's; this class converts.
 *
 * Input port 0 (repeatable): vtkPolyData polygons with Int cell arrays FragmentId,
 * RegionPositive, RegionNegative. Several connections are appended, exactly coincident
 * points merged. Without FragmentId each connected patch (split at non-manifold edges and
 * where the region pair changes) is one fragment; without the region arrays the core finds
 * the regions by flood fill (FM_UNLABELLED).
 * Input port 1 (optional): seed points (any vtkPointSet) with point data RegionId and any
 * further arrays, which are copied to every tet of the region the point lies in (located
 * exactly by the core: fm_mesh_apply_region_seeds). For an unlabelled model a seed's RegionId
 * also names the region it lies in; a negative RegionId makes its region a hole. A seed on
 * the interface of two regions, outside every region or after another seed of its region
 * is ignored with a warning.
 *
 * Output port 0: vtkUnstructuredGrid of VTK_TETRA with cell data RegionId (Int32), the seed
 * attributes, MinDihedralAngle and MaxDihedralAngle (degrees), ForcedCause and ForcedCauseIds
 * (fragmeshArrayNames.h); point data InputVertexId (-1 for Steiner points)
 * and PointKind (fm_point_kind); field data with the run statistics (fragmeshArrayNames.h).
 * Output port 1: vtkPolyData of the constrained triangles with cell data FragmentId,
 * RegionPositive, RegionNegative, InputFaceId.
 *
 * Pieces (a distributed pipeline, pvbatch under MPI, or UpdatePiece): every piece reads the
 * whole input; the core's interface stage triangulates every input face once and splits
 * the regions into as many parts of whole regions as there are pieces
 * (fm_interfaces_balance), and piece p holds part p: its tets and their points, and the
 * constrained triangles with one of its regions on a side, so that a triangle between two
 * parts is in both pieces with the same coordinates. Under MPI with one process per piece
 * each process meshes its part alone with the interface triangles frozen (fm_part_build);
 * if any part cannot be built that way, or in one process, each piece is cut from the
 * whole mesh instead (field data MeshedInParts: 1 or 0). Each piece carries the point and
 * cell GlobalIds attributes (GlobalPointIds, GlobalCellIds: dense over the union, the
 * same for a point shared by pieces), its status
 * (field data FragmeshStatus) and its statistics. Seed points are refused in pieces. With
 * one piece the output is the whole mesh, without global ids.
 *
 * Errors of the input or of the core are reported with vtkErrorMacro carrying the core's
 * message; the outputs are then empty and GetLastStatus() returns the fm_status.
 */
#ifndef vtkFragmentMesher_h
#define vtkFragmentMesher_h

#include "fragmeshFilterModule.h" // for export macro
#include "vtkUnstructuredGridAlgorithm.h"

#include <string> // for the last error message

class FRAGMESHFILTER_EXPORT vtkFragmentMesher : public vtkUnstructuredGridAlgorithm
{
public:
  static vtkFragmentMesher* New();
  vtkTypeMacro(vtkFragmentMesher, vtkUnstructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Values of Lattice (the same numbers as the core's fm_lattice).
   */
  enum LatticeType
  {
    LATTICE_NONE = 0,
    LATTICE_CUBIC = 1,
    LATTICE_HEXAGONAL = 2,
    LATTICE_ADAPTIVE = 3
  };

  ///@{
  /**
   * Auxiliary lattice of Steiner points inserted before the Delaunay step.
   */
  vtkSetClampMacro(Lattice, int, LATTICE_NONE, LATTICE_ADAPTIVE);
  vtkGetMacro(Lattice, int);
  void SetLatticeToNone() { this->SetLattice(LATTICE_NONE); }
  void SetLatticeToCubic() { this->SetLattice(LATTICE_CUBIC); }
  void SetLatticeToHexagonal() { this->SetLattice(LATTICE_HEXAGONAL); }
  void SetLatticeToAdaptive() { this->SetLattice(LATTICE_ADAPTIVE); }
  ///@}

  ///@{
  /**
   * Lattice spacing in model units (adaptive lattice: its smallest spacing, the floor);
   * 0 means RelativeSpacing is used.
   */
  vtkSetClampMacro(Spacing, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(Spacing, double);
  ///@}

  ///@{
  /**
   * Lattice spacing (adaptive: floor) as a fraction of the bounding-box diagonal, used when
   * Spacing is 0. 0 means automatic: cubic and hexagonal take the median input edge
   * length; adaptive follows the local input edge length near the surfaces, with a floor
   * of 0.002 x the diagonal.
   */
  vtkSetClampMacro(RelativeSpacing, double, 0.0, 1.0);
  vtkGetMacro(RelativeSpacing, double);
  ///@}

  ///@{
  /**
   * Adaptive lattice: the largest spacing, in model units (0 means 0.1 x the bounding-box
   * diagonal).
   */
  vtkSetClampMacro(LatticeCoarse, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(LatticeCoarse, double);
  ///@}

  ///@{
  /**
   * Lattice points closer to an input face than this fraction of the local spacing are not
   * inserted (0 means 0.5).
   */
  vtkSetClampMacro(LatticeGuard, double, 0.0, 1.0);
  vtkGetMacro(LatticeGuard, double);
  ///@}

  ///@{
  /**
   * Run the mesh improvement after the constrained mesh is built.
   */
  vtkSetMacro(Improve, vtkTypeBool);
  vtkGetMacro(Improve, vtkTypeBool);
  vtkBooleanMacro(Improve, vtkTypeBool);
  ///@}

  ///@{
  /**
   * A tet with a dihedral angle below BadMinDihedral or above BadMaxDihedral (degrees) is bad.
   */
  vtkSetClampMacro(BadMinDihedral, double, 0.0, 180.0);
  vtkGetMacro(BadMinDihedral, double);
  vtkSetClampMacro(BadMaxDihedral, double, 0.0, 180.0);
  vtkGetMacro(BadMaxDihedral, double);
  ///@}

  ///@{
  /**
   * Time budget (seconds, 0 = no limit) and pass budget of the improvement.
   */
  vtkSetClampMacro(ImproveSeconds, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(ImproveSeconds, double);
  vtkSetClampMacro(ImprovePasses, int, 0, VTK_INT_MAX);
  vtkGetMacro(ImprovePasses, int);
  ///@}

  ///@{
  /**
   * Memory limit of the core in MiB (0 = no limit).
   */
  vtkSetClampMacro(MemoryLimit, int, 0, VTK_INT_MAX);
  vtkGetMacro(MemoryLimit, int);
  ///@}

  ///@{
  /**
   * Randomisation seed of the core; the mesh is deterministic for a given seed.
   */
  vtkSetClampMacro(Seed, vtkIdType, 0, VTK_ID_MAX);
  vtkGetMacro(Seed, vtkIdType);
  ///@}

  ///@{
  /**
   * Worker threads of the core (0 = the cores present). The mesh is bit-identical for every
   * value.
   */
  vtkSetClampMacro(Threads, int, 0, 64);
  vtkGetMacro(Threads, int);
  ///@}

  /**
   * Convenience for port 1: the seed points.
   */
  void SetSeedConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetSeedData(vtkDataObject* seeds) { this->SetInputData(1, seeds); }

  /**
   * The fm_status of the last execution (0 = ok) and its message ("" when ok).
   */
  vtkGetMacro(LastStatus, int);
  const char* GetLastErrorMessage() { return this->LastErrorMessage.c_str(); }

protected:
  vtkFragmentMesher();
  ~vtkFragmentMesher() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Lattice;
  double Spacing;
  double RelativeSpacing;
  double LatticeCoarse;
  double LatticeGuard;
  vtkTypeBool Improve;
  double BadMinDihedral;
  double BadMaxDihedral;
  double ImproveSeconds;
  int ImprovePasses;
  int MemoryLimit;
  vtkIdType Seed;
  int Threads;

  int LastStatus;
  std::string LastErrorMessage;

private:
  vtkFragmentMesher(const vtkFragmentMesher&) = delete;
  void operator=(const vtkFragmentMesher&) = delete;

  struct Internals;
  friend struct Internals;
  bool Fail(int status, const std::string& message);
  // Called by the core through fm_progress_fn; returns non-zero to abort.
  int ReportProgress(int stage, double fraction);
  bool ShouldAbort();
  double ProgressStart;
  double ProgressWidth;
  double ProgressLast;
  std::string ProgressStage;
};

#endif
