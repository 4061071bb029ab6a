/**
 * @class   vtkOFFFragmentReader
 * @brief   reads an OFF surface (OFF, COFF, NOFF, CNOFF, STOFF...) as a fragment model
 *
 * Output 0 is a vtkPolyData of the file's polygons (any number of corners, kept as they are)
 * with the Int32 cell array `FragmentId`: one fragment per connected component of faces, where
 * two faces are connected when they share an edge; fragments are numbered in the order of their
 * first face. OFF carries no side information, so there are no `RegionPositive` /
 * `RegionNegative` arrays, even for one closed component: the mesher finds the regions by flood
 * fill.
 *
 * Exactly coincident vertices are merged (the encoding requires it) and vertices used by no face
 * are dropped; the kept vertices stay in file order. GetNumberOfMergedPoints() and
 * GetNumberOfUnusedPoints() say how many of each the last read found, so that
 * points = vertices in the file - merged - unused.
 *
 * Only the first three numbers of a vertex line are read (colours, normals and texture
 * coordinates of the variants are skipped) and a face line may end with a colour (1, 3 or 4
 * values). 4OFF, nOFF and binary OFF are rejected. A malformed file gives an error naming the
 * file and the line, an empty output and a failed update.
 */
#ifndef vtkOFFFragmentReader_h
#define vtkOFFFragmentReader_h

#include "fragmeshFilterModule.h" // for export macro
#include "vtkFragmentFileReader.h"

class FRAGMESHFILTER_EXPORT vtkOFFFragmentReader : public vtkFragmentFileReader
{
public:
  static vtkOFFFragmentReader* New();
  vtkTypeMacro(vtkOFFFragmentReader, vtkFragmentFileReader)

  /**
   * 1 if the file starts like an OFF file (a header keyword ending in OFF), else 0.
   * It reads only the first significant line.
   */
  static int CanReadFile(const char* fileName);

protected:
  vtkOFFFragmentReader();
  ~vtkOFFFragmentReader() override;

  void ReadFile(const std::string& path, vtkInformationVector* outputVector) override;

private:
  vtkOFFFragmentReader(const vtkOFFFragmentReader&) = delete;
  void operator=(const vtkOFFFragmentReader&) = delete;
};

#endif
