// libFuzzer harness of vtkOFFFragmentReader: the fuzz bytes are the .off file.
#include "fuzz_reader_common.h"
#include "vtkNew.h"
#include "vtkOFFFragmentReader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string path = fuzz_readers::WriteFile("in.off", data, size);
  vtkNew<vtkOFFFragmentReader> reader;
  reader->SetFileName(path.c_str());
  const bool ok = reader->GetExecutive()->Update() != 0;
  vtkPolyData* out = reader->GetOutput();
  fuzz_readers::CheckPolyData(out, ok);
  if (ok)
  {
    // points = distinct used vertices; fragments number the cells' components
    if (reader->GetNumberOfMergedPoints() < 0 || reader->GetNumberOfUnusedPoints() < 0)
      fuzz_readers::Broken("negative merged/unused counts");
    if (out->GetNumberOfCells() > 0 && reader->GetNumberOfFragments() < 1)
      fuzz_readers::Broken("cells without a fragment");
  }
  // CanReadFile must not crash on anything either.
  (void)vtkOFFFragmentReader::CanReadFile(path.c_str());
  return 0;
}
