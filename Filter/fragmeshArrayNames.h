/*
 * fragmeshArrayNames.h -- the names of the arrays the VTK face of fragmesh reads and writes,
 * and the table of run statistics it stores as field data.
 *
 * One place for the names, so that the filter, the writers, the CLI and the tests cannot
 * drift apart (shared/data/README.md is the contract for the input names).
 */
#ifndef fragmeshArrayNames_h
#define fragmeshArrayNames_h

namespace fragmesh
{
// Input (fragment-model encoding) and constrained-triangle output, cell data.
constexpr const char* FragmentIdName = "FragmentId";
constexpr const char* RegionPositiveName = "RegionPositive";
constexpr const char* RegionNegativeName = "RegionNegative";
constexpr const char* InputFaceIdName = "InputFaceId";
// Seed points (point data) and tet output (cell data).
constexpr const char* RegionIdName = "RegionId";
constexpr const char* MinDihedralAngleName = "MinDihedralAngle";
// Tet output, cell data: the largest dihedral angle of each tet (degrees).
constexpr const char* MaxDihedralAngleName = "MaxDihedralAngle";
// Tet output, cell data: the certificate of a forced bad tet, its fm_forced_kind (0 none,
// 1 input face angle, 2 input dihedral) and the cause's ids, 2 components (the input vertex
// and -1, or the input edge's two input vertices, as InputVertexId numbers them; -1 -1).
constexpr const char* ForcedCauseName = "ForcedCause";
constexpr const char* ForcedCauseIdsName = "ForcedCauseIds";
// Tet output, point data.
constexpr const char* InputVertexIdName = "InputVertexId";
constexpr const char* PointKindName = "PointKind";
// Tet output, point data: the input edge (its two input point ids) and the input face (its
// input cell id) a boundary Steiner point was created on, -1 where none; a solver can snap or
// identify boundary nodes by them.
constexpr const char* ConstraintEdgeName = "ConstraintEdge";
constexpr const char* ConstraintFaceName = "ConstraintFace";
// A piece of a distributed output (vtkFragmentMesher.h: pieces), point and cell data: the
// global ids (the GlobalIds attribute), the same for the same point in every piece.
constexpr const char* GlobalPointIdsName = "GlobalPointIds";
constexpr const char* GlobalCellIdsName = "GlobalCellIds";
// Field data of a piece: 1 when its part was meshed alone (frozen interfaces), 0 when it was
// cut from the whole mesh.
constexpr const char* MeshedInPartsName = "MeshedInParts";
// Field data of a piece meshed alone: the builds its part needed (fm_part_report.attempts).
constexpr const char* PartBuildsName = "PartBuilds";
// Field data of the tet output: the core's status of the run (0 = ok) and its message.
constexpr const char* StatusName = "FragmeshStatus";
constexpr const char* StatusMessageName = "FragmeshMessage";
// Field data: the histograms of the core, FM_HISTOGRAM_BINS values each.
constexpr const char* MinDihedralBeforeName = "MinDihedralHistogramBefore";
constexpr const char* MinDihedralAfterName = "MinDihedralHistogramAfter";
constexpr const char* MaxDihedralBeforeName = "MaxDihedralHistogramBefore";
constexpr const char* MaxDihedralAfterName = "MaxDihedralHistogramAfter";
}

/*
 * The scalar statistics, one field-data array (1 tuple) each:
 *   X(FieldDataName, expression on an fm_statistics `s`, kind)
 * kind: 0 a count (Int64), 1 a time in seconds, 2 an angle in degrees (both Double).
 * The filter writes them, the CLI prints and exports them; adding a statistic is one line.
 */
#define FRAGMESH_STATISTICS(X)                                                                     \
  X(InputVertices, s.input_vertices, 0)                                                            \
  X(InputFaces, s.input_faces, 0)                                                                  \
  X(Fragments, s.fragments, 0)                                                                     \
  X(Regions, s.regions, 0)                                                                         \
  X(Points, s.points, 0)                                                                           \
  X(Tets, s.tets, 0)                                                                               \
  X(ConstrainedTriangles, s.constrained_triangles, 0)                                              \
  X(SteinerLattice, s.steiner[FM_POINT_LATTICE], 0)                                                \
  X(SteinerEdge, s.steiner[FM_POINT_EDGE], 0)                                                      \
  X(SteinerFace, s.steiner[FM_POINT_FACE], 0)                                                      \
  X(SteinerVolume, s.steiner[FM_POINT_VOLUME], 0)                                                  \
  X(LatticeProposed, s.lattice_proposed, 0)                                                        \
  X(LatticeRejected, s.lattice_rejected, 0)                                                        \
  X(LatticeInserted, s.lattice_inserted, 0)                                                        \
  X(BadTetsBefore, s.bad_before, 0)                                                                \
  X(BadTetsAfter, s.bad_after, 0)                                                                  \
  X(BadTetsForced, s.bad_forced, 0)                                                                \
  X(BadTetsForcedFaceAngle, s.bad_by_cause[FM_FORCED_FACE_ANGLE], 0)                               \
  X(BadTetsForcedDihedral, s.bad_by_cause[FM_FORCED_DIHEDRAL], 0)                                  \
  X(BadTetsUnforced, s.bad_by_cause[FM_FORCED_NONE], 0)                                            \
  X(MinDihedralUnforced, s.min_dihedral_unforced, 2)                                               \
  X(Orient3dCalls, s.predicates.orient3d_calls, 0)                                                 \
  X(Orient3dExact, s.predicates.orient3d_exact, 0)                                                 \
  X(InsphereCalls, s.predicates.insphere_calls, 0)                                                 \
  X(InsphereExact, s.predicates.insphere_exact, 0)                                                 \
  X(LocalTetTet, s.local_recoveries[0], 0)                                                         \
  X(LocalTetPyramid, s.local_recoveries[1], 0)                                                     \
  X(LocalTetPrism, s.local_recoveries[2], 0)                                                       \
  X(LocalPrismPrism, s.local_recoveries[3], 0)                                                     \
  X(LocalGeneral, s.local_recoveries[4], 0)                                                        \
  X(LocalRestarts, s.local_restarts, 0)                                                            \
  X(SecondsValidate, s.seconds_validate, 1)                                                        \
  X(SecondsLattice, s.seconds_lattice, 1)                                                          \
  X(SecondsDelaunay, s.seconds_delaunay, 1)                                                        \
  X(SecondsEdges, s.seconds_edges, 1)                                                              \
  X(SecondsFaces, s.seconds_faces, 1)                                                              \
  X(SecondsClassify, s.seconds_classify, 1)                                                        \
  X(SecondsImprove, s.seconds_improve, 1)                                                          \
  X(SecondsTotal, s.seconds_total, 1)

#endif
