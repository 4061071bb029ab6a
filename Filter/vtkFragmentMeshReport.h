/**
 * @class   vtkFragmentMeshReport
 * @brief   one self-contained HTML page on the quality of a fragmesh tet mesh
 *
 * vtkFragmentMeshReport writes what a person checks after a run: the Table I row of the run
 * (tets, points, bad tets before and after the improvement, the forced ones by cause, the
 * unforced ones, the smallest dihedral angle, the smallest of the tets that are not forced,
 * the largest, the seconds of every stage), the core's histograms of the smallest and of the
 * largest dihedral angle per tet before and after the improvement as inline SVG plots, the
 * tets and the volume of every region (computed here from the mesh), and the forced bad tets
 * with the input entities that force them (at most MaxForcedListed rows, then a count).
 *
 * The mesh is output 0 of vtkFragmentMesher, or that output read back from a .vtu: the counts
 * and histograms come from its field data (fragmeshArrayNames.h), a statistic that is absent
 * (the CLI's .vtu carries no timings) is shown as "-". The page loads nothing (no script, no
 * style sheet, no font from elsewhere), is well-formed XML (XHTML) and holds no clock time:
 * the same mesh and properties give the same bytes.
 *
 * Errors (no mesh, a failed run, a file that cannot be written) go through vtkErrorMacro;
 * Write then returns false and GetLastErrorMessage() says what failed.
 */
#ifndef vtkFragmentMeshReport_h
#define vtkFragmentMeshReport_h

#include "fragmeshFilterModule.h" // for export macro
#include "vtkObject.h"

#include <string> // for the last error message

class vtkFragmentMesher;
class vtkUnstructuredGrid;

class FRAGMESHFILTER_EXPORT vtkFragmentMeshReport : public vtkObject
{
public:
  static vtkFragmentMeshReport* New();
  vtkTypeMacro(vtkFragmentMeshReport, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * A name for the run in the page's title and heading (e.g. the input file), "" for none.
   */
  vtkSetStringMacro(Title);
  vtkGetStringMacro(Title);
  ///@}

  ///@{
  /**
   * The thresholds the page names and marks on the plots (degrees). Write(mesher) takes the
   * mesher's; for WriteMesh they default to the core's defaults.
   */
  vtkSetClampMacro(BadMinDihedral, double, 0.0, 180.0);
  vtkGetMacro(BadMinDihedral, double);
  vtkSetClampMacro(BadMaxDihedral, double, 0.0, 180.0);
  vtkGetMacro(BadMaxDihedral, double);
  ///@}

  ///@{
  /**
   * At most this many forced bad tets are listed one per row (the first by cell id); the page
   * gives the count of the others.
   */
  vtkSetClampMacro(MaxForcedListed, int, 0, VTK_INT_MAX);
  vtkGetMacro(MaxForcedListed, int);
  ///@}

  /**
   * The report of the mesher's last run (call Update first) to fileName.
   */
  bool Write(vtkFragmentMesher* mesher, const char* fileName);

  /**
   * The report of a tet mesh with the arrays of vtkFragmentMesher's output 0 to fileName.
   */
  bool WriteMesh(vtkUnstructuredGrid* mesh, const char* fileName);

  /**
   * What the last Write or WriteMesh failed on ("" after a success).
   */
  const char* GetLastErrorMessage() { return this->LastErrorMessage.c_str(); }

protected:
  vtkFragmentMeshReport();
  ~vtkFragmentMeshReport() override;

  char* Title;
  double BadMinDihedral;
  double BadMaxDihedral;
  int MaxForcedListed;
  std::string LastErrorMessage;

private:
  vtkFragmentMeshReport(const vtkFragmentMeshReport&) = delete;
  void operator=(const vtkFragmentMeshReport&) = delete;

  bool Fail(const std::string& message);
};

#endif
