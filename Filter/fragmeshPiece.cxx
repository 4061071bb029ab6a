#include "fragmeshPiece.h"

#include "fragmeshArrayNames.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkUnstructuredGrid.h"


namespace
{
// The tuples `keep` of every array of `from` into `to` (emptied first), in that order.
void CopyTuples(vtkDataSetAttributes* from, vtkDataSetAttributes* to, vtkIdList* keep)
{
  vtkNew<vtkIdList> place;
  place->SetNumberOfIds(keep->GetNumberOfIds());
  for (vtkIdType i = 0; i < keep->GetNumberOfIds(); ++i)
  {
    place->SetId(i, i);
  }
  vtkNew<vtkDataSetAttributes> copy;
  copy->CopyAllocate(from, keep->GetNumberOfIds());
  copy->CopyData(from, keep, place);
  to->ShallowCopy(copy);
}

vtkSmartPointer<vtkIdTypeArray> Ids(const char* name, vtkIdList* keep)
{
  auto ids = vtkSmartPointer<vtkIdTypeArray>::New();
  ids->SetName(name);
  ids->SetNumberOfValues(keep->GetNumberOfIds());
  for (vtkIdType i = 0; i < keep->GetNumberOfIds(); ++i)
  {
    ids->SetValue(i, keep->GetId(i));
  }
  return ids;
}
}

void fragmesh::ExtractPiece(vtkUnstructuredGrid* tets, vtkPolyData* triangles,
  const std::vector<int32_t>& regionPart, int piece)
{
  const vtkIdType np = tets->GetNumberOfPoints();
  vtkDataArray* region = tets->GetCellData()->GetArray(fragmesh::RegionIdName);
  const auto mine = [&regionPart, piece](double r) {
    const int32_t id = static_cast<int32_t>(r);
    return id >= 0 && id < static_cast<int32_t>(regionPart.size()) && regionPart[id] == piece;
  };
  vtkNew<vtkIdList> keptTets;
  std::vector<vtkIdType> newPoint(static_cast<size_t>(np), -1);
  auto tetCells = vtk::TakeSmartPointer(tets->GetCells()->NewIterator());
  vtkIdType t = 0;
  for (tetCells->GoToFirstCell(); !tetCells->IsDoneWithTraversal(); tetCells->GoToNextCell(), ++t)
  {
    if (!mine(region->GetComponent(t, 0)))
    {
      continue;
    }
    keptTets->InsertNextId(t);
    vtkIdType n;
    const vtkIdType* ids;
    tetCells->GetCurrentCell(n, ids);
    for (vtkIdType k = 0; k < n; ++k)
    {
      newPoint[static_cast<size_t>(ids[k])] = 0;
    }
  }
  vtkNew<vtkIdList> keptPoints;
  for (vtkIdType p = 0; p < np; ++p)
  {
    if (newPoint[static_cast<size_t>(p)] == 0)
    {
      newPoint[static_cast<size_t>(p)] = keptPoints->GetNumberOfIds();
      keptPoints->InsertNextId(p);
    }
  }

  vtkNew<vtkPoints> points;
  points->SetDataType(tets->GetPoints()->GetDataType());
  points->SetNumberOfPoints(keptPoints->GetNumberOfIds());
  tets->GetPoints()->GetPoints(keptPoints, points);

  auto cellsOf = [&newPoint](vtkCellArray* from, vtkIdList* keep) {
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    vtkNew<vtkIdList> cell;
    for (vtkIdType i = 0; i < keep->GetNumberOfIds(); ++i)
    {
      from->GetCellAtId(keep->GetId(i), cell);
      for (vtkIdType k = 0; k < cell->GetNumberOfIds(); ++k)
      {
        cell->SetId(k, newPoint[static_cast<size_t>(cell->GetId(k))]);
      }
      cells->InsertNextCell(cell);
    }
    return cells;
  };

  // The triangles with one of this part's regions on a side; their points are points of
  // that region's tets, so they are kept points.
  vtkNew<vtkIdList> keptTriangles;
  vtkDataArray* positive = triangles->GetCellData()->GetArray(fragmesh::RegionPositiveName);
  vtkDataArray* negative = triangles->GetCellData()->GetArray(fragmesh::RegionNegativeName);
  for (vtkIdType c = 0; c < triangles->GetNumberOfCells(); ++c)
  {
    if (mine(positive->GetComponent(c, 0)) || mine(negative->GetComponent(c, 0)))
    {
      keptTriangles->InsertNextId(c);
    }
  }

  vtkNew<vtkUnstructuredGrid> pieceTets;
  pieceTets->SetPoints(points);
  pieceTets->SetCells(VTK_TETRA, cellsOf(tets->GetCells(), keptTets));
  CopyTuples(tets->GetPointData(), pieceTets->GetPointData(), keptPoints);
  CopyTuples(tets->GetCellData(), pieceTets->GetCellData(), keptTets);
  pieceTets->GetPointData()->SetGlobalIds(Ids(fragmesh::GlobalPointIdsName, keptPoints));
  pieceTets->GetCellData()->SetGlobalIds(Ids(fragmesh::GlobalCellIdsName, keptTets));
  pieceTets->GetFieldData()->ShallowCopy(tets->GetFieldData());

  vtkNew<vtkPolyData> pieceTriangles;
  pieceTriangles->SetPoints(points);
  pieceTriangles->SetPolys(cellsOf(triangles->GetPolys(), keptTriangles));
  CopyTuples(triangles->GetPointData(), pieceTriangles->GetPointData(), keptPoints);
  CopyTuples(triangles->GetCellData(), pieceTriangles->GetCellData(), keptTriangles);
  pieceTriangles->GetPointData()->SetGlobalIds(Ids(fragmesh::GlobalPointIdsName, keptPoints));
  pieceTriangles->GetFieldData()->ShallowCopy(triangles->GetFieldData());

  tets->ShallowCopy(pieceTets);
  triangles->ShallowCopy(pieceTriangles);
}
