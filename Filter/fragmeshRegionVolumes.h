/*
 * fragmeshRegionVolumes.h -- per region of a tet mesh, its tets and their volume: what the
 * CLI's table and the quality report both print, computed one way.
 */
#ifndef fragmeshRegionVolumes_h
#define fragmeshRegionVolumes_h

#include "fragmeshArrayNames.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkTetra.h"
#include "vtkUnstructuredGrid.h"

#include <map>
#include <utility>

namespace fragmesh
{
// RegionId -> (tets, volume); each tet's volume from its corners (vtkTetra::ComputeVolume, a
// cell that is not a tet adds 0). A mesh without RegionId is one region, 0.
inline std::map<int, std::pair<vtkIdType, double>> RegionTetsAndVolumes(vtkUnstructuredGrid* mesh)
{
  std::map<int, std::pair<vtkIdType, double>> regions;
  vtkDataArray* region = mesh->GetCellData()->GetArray(RegionIdName);
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
  {
    vtkIdType n;
    const vtkIdType* ids;
    mesh->GetCellPoints(c, n, ids);
    double p[4][3];
    for (int i = 0; i < 4 && i < n; ++i)
    {
      mesh->GetPoint(ids[i], p[i]);
    }
    auto& entry = regions[region ? static_cast<int>(region->GetComponent(c, 0)) : 0];
    entry.first += 1;
    entry.second += n == 4 ? vtkTetra::ComputeVolume(p[0], p[1], p[2], p[3]) : 0.0;
  }
  return regions;
}
} // namespace fragmesh

#endif
