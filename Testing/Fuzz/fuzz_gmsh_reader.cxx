// libFuzzer harness of vtkGmshSurfaceReader: the fuzz bytes are the .msh file.
#include "fuzz_reader_common.h"
#include "vtkFieldData.h"
#include "vtkGmshSurfaceReader.h"
#include "vtkNew.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string path = fuzz_readers::WriteFile("in.msh", data, size);
  vtkNew<vtkGmshSurfaceReader> reader;
  reader->SetFileName(path.c_str());
  const bool ok = reader->GetExecutive()->Update() != 0;
  vtkPolyData* out = reader->GetOutput();
  fuzz_readers::CheckPolyData(out, ok);
  if (ok)
  {
    vtkDataArray* frag = out->GetCellData()->GetArray("FragmentId");
    vtkAbstractArray* names = out->GetFieldData()->GetAbstractArray("FragmentName");
    if (frag && names)
      for (vtkIdType c = 0; c < out->GetNumberOfCells(); ++c)
        if (frag->GetTuple1(c) >= names->GetNumberOfValues())
          fuzz_readers::Broken("a FragmentId without a FragmentName");
  }
  (void)vtkGmshSurfaceReader::CanReadFile(path.c_str());
  return 0;
}
