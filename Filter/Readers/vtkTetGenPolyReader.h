/**
 * @class   vtkTetGenPolyReader
 * @brief   reads a TetGen piecewise linear complex (.poly or .smesh) as a fragment model
 *
 * Output 0 is a vtkPolyData of the facets' polygons. When the facet list carries boundary
 * markers, the Int32 cell arrays are `FragmentId` (the markers renumbered densely to 0..F-1 in
 * increasing marker order) and `FacetMarker` (the marker as written); without markers there is
 * neither, and the mesher makes each connected patch a fragment. TetGen carries no side
 * information, so there are no region arrays: the mesher finds the regions by flood fill.
 * Polygons of 1 or 2 corners (points and segments constrained into a facet) cannot be a face of
 * the encoding and are skipped (GetNumberOfSkippedPolygons()), as are the hole points of facets
 * (GetNumberOfFacetHoles()); the polygons of a facet with holes are kept as they are.
 *
 * Output 1 is a vtkPolyData of seed points (one vertex cell each): first the volume holes, then
 * the region attribute points, in file order, with Int32 point data `RegionId` (the region
 * attribute, which must be an integer; -1 for a hole), `IsHole` (1 for a hole, else 0) and
 * double `MaxVolume` (the region's volume constraint; -1 when there is none, and for holes).
 *
 * Nodes come from the file itself, or from the sibling `.node` file (same name, extension
 * replaced) when the file's node count is 0. Node numbering starts at 0 or 1, as the first node
 * says, and must be consecutive. Exactly coincident nodes are merged and nodes used by no polygon
 * dropped (GetNumberOfMergedPoints(), GetNumberOfUnusedPoints()). The volume hole and region
 * lists may be absent. A malformed file gives an error naming the file and the line, empty
 * outputs and a failed update.
 */
#ifndef vtkTetGenPolyReader_h
#define vtkTetGenPolyReader_h

#include "fragmeshFilterModule.h" // for export macro
#include "vtkFragmentFileReader.h"

class FRAGMESHFILTER_EXPORT vtkTetGenPolyReader : public vtkFragmentFileReader
{
public:
  static vtkTetGenPolyReader* New();
  vtkTypeMacro(vtkTetGenPolyReader, vtkFragmentFileReader)
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * 1 if the name ends in .poly or .smesh and the file opens, else 0.
   */
  static int CanReadFile(const char* fileName);

  ///@{
  /**
   * Outcome of the last read (see the class description).
   */
  vtkGetMacro(NumberOfSkippedPolygons, vtkIdType);
  vtkGetMacro(NumberOfFacetHoles, vtkIdType);
  ///@}

protected:
  vtkTetGenPolyReader();
  ~vtkTetGenPolyReader() override;

  void ReadFile(const std::string& path, vtkInformationVector* outputVector) override;
  void ResetOutcome() override;

  vtkIdType NumberOfSkippedPolygons = 0;
  vtkIdType NumberOfFacetHoles = 0;

private:
  vtkTetGenPolyReader(const vtkTetGenPolyReader&) = delete;
  void operator=(const vtkTetGenPolyReader&) = delete;
};

#endif
