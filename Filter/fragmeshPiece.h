// One piece of a distributed fragmesh output: the tets of the regions a part holds, and the
// constrained triangles with one of those regions on a side (a triangle between two parts
// is in both pieces). Private to the filter module.
#ifndef fragmeshPiece_h
#define fragmeshPiece_h

#include <cstdint>
#include <vector>

class vtkPolyData;
class vtkUnstructuredGrid;

namespace fragmesh
{
// Replaces tets and triangles (the filter's two outputs of the whole mesh, sharing their
// points) by piece `piece`: the tets whose region regionPart maps to piece and the points
// they use, in ascending order of their whole-mesh index; the triangles with a side in a
// region of that part. Every point, cell and field array is kept; the global ids (the
// whole-mesh indices) are added.
void ExtractPiece(vtkUnstructuredGrid* tets, vtkPolyData* triangles,
  const std::vector<int32_t>& regionPart, int piece);
}

#endif
