/**
 * @class   vtkGmshSurfaceReader
 * @brief   reads the surface elements of a Gmsh .msh file (2.2 or 4.1, ASCII) as a fragment model
 *
 * Output 0 is a vtkPolyData of the triangles and quadrangles of 2D entities (for second-order
 * and serendipity elements, their corner nodes), in file order and with the file's node order;
 * every other element type (points, lines, volumes) is skipped. Cell arrays (Int32):
 * - `EntityTag`: the elementary (surface entity) tag, when every surface element has one;
 * - `PhysicalTag`: the physical surface tag, when every surface element has one (in 4.1 the
 *   first physical tag of its entity; in 2.2 the first tag of the element, 0 meaning none);
 * - `FragmentId`: the physical tags renumbered densely to 0..F-1 in increasing tag order when
 *   `PhysicalTag` is present, else the entity tags renumbered the same way, else absent.
 * Field data `FragmentName` (strings, indexed by FragmentId) holds the $PhysicalNames of the
 * physical surfaces when FragmentId comes from them. A surface mesh carries no side information,
 * so there are no region arrays: the mesher finds the regions by flood fill.
 *
 * Nodes used by no surface element (curve, volume and isolated nodes) are dropped and exactly
 * coincident nodes merged (GetNumberOfUnusedPoints(), GetNumberOfMergedPoints()). In 2.2 an
 * element listed again with the same number (an element in two physical groups) is read once,
 * with its first physical tag. Unknown sections are skipped. Binary files, other versions,
 * partitioned meshes and malformed files give an error naming the file and the line, an empty
 * output and a failed update.
 */
#ifndef vtkGmshSurfaceReader_h
#define vtkGmshSurfaceReader_h

#include "fragmeshFilterModule.h" // for export macro
#include "vtkFragmentFileReader.h"

class FRAGMESHFILTER_EXPORT vtkGmshSurfaceReader : public vtkFragmentFileReader
{
public:
  static vtkGmshSurfaceReader* New();
  vtkTypeMacro(vtkGmshSurfaceReader, vtkFragmentFileReader)
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * 1 if the file starts with a $MeshFormat section, else 0.
   */
  static int CanReadFile(const char* fileName);

  ///@{
  /**
   * Outcome of the last read, besides vtkFragmentFileReader's: the format version (2.2 or 4.1;
   * 0 before a successful read) and the elements skipped because they are not surface
   * triangles or quadrangles.
   */
  vtkGetMacro(FileVersion, double);
  vtkGetMacro(NumberOfSkippedElements, vtkIdType);
  ///@}

protected:
  vtkGmshSurfaceReader();
  ~vtkGmshSurfaceReader() override;

  void ReadFile(const std::string& path, vtkInformationVector* outputVector) override;
  void ResetOutcome() override;

  double FileVersion = 0;
  vtkIdType NumberOfSkippedElements = 0;

private:
  vtkGmshSurfaceReader(const vtkGmshSurfaceReader&) = delete;
  void operator=(const vtkGmshSurfaceReader&) = delete;
};

#endif
