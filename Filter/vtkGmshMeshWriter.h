/**
 * @class   vtkGmshMeshWriter
 * @brief   writes a fragmesh tet mesh as a Gmsh 4.1 ASCII .msh file
 *
 * Input port 0: vtkUnstructuredGrid of tets with cell data RegionId (all region 0 when
 * absent). Input port 1 (optional): the constrained triangles (vtkPolyData, cell data
 * FragmentId), as produced by vtkFragmentMesher's second output.
 *
 * Each region r becomes volume entity r+1 and physical volume r+1 named "region_r"; each
 * fragment f becomes surface entity f+1 and physical surface f+1 named "fragment_f", so a
 * Gmsh-based solver can address both by tag or name. Node tags are point index + 1.
 * Cells other than VTK_TETRA (and triangles on port 1) are an error.
 */
#ifndef vtkGmshMeshWriter_h
#define vtkGmshMeshWriter_h

#include "fragmeshFilterModule.h" // for export macro
#include "vtkWriter.h"

class vtkPolyData;
class vtkUnstructuredGrid;

class FRAGMESHFILTER_EXPORT vtkGmshMeshWriter : public vtkWriter
{
public:
  static vtkGmshMeshWriter* New();
  vtkTypeMacro(vtkGmshMeshWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The .msh file to write.
   */
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  /**
   * Convenience for port 1: the constrained triangles.
   */
  void SetSurfaceConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetSurfaceData(vtkDataObject* surface) { this->SetInputData(1, surface); }

protected:
  vtkGmshMeshWriter();
  ~vtkGmshMeshWriter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  void WriteData() override;

  char* FileName;

private:
  vtkGmshMeshWriter(const vtkGmshMeshWriter&) = delete;
  void operator=(const vtkGmshMeshWriter&) = delete;
};

#endif
