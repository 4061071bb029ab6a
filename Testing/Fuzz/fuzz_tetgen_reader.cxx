// libFuzzer harness of vtkTetGenPolyReader. The first byte picks the flavour: bit 0 the
// extension (.poly or .smesh); bit 1 splits the rest at the first "\n@@node\n" into the
// file and its sibling .node file (read when the file's node count is 0).
#include <cstring>

#include "fuzz_reader_common.h"
#include "vtkNew.h"
#include "vtkTetGenPolyReader.h"

static const char kSplit[] = "\n@@node\n";

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  if (size < 1)
    return 0;
  const bool smesh = data[0] & 1;
  const bool sibling = data[0] & 2;
  ++data;
  --size;
  size_t mainSize = size;
  const uint8_t* node = nullptr;
  size_t nodeSize = 0;
  if (sibling)
  {
    const size_t k = std::strlen(kSplit);
    for (size_t i = 0; i + k <= size; ++i)
      if (std::memcmp(data + i, kSplit, k) == 0)
      {
        mainSize = i + 1; // keep the newline
        node = data + i + k;
        nodeSize = size - i - k;
        break;
      }
  }
  const std::string name = smesh ? "in.smesh" : "in.poly";
  const std::string path = fuzz_readers::WriteFile(name, data, mainSize);
  if (node)
    fuzz_readers::WriteFile("in.node", node, nodeSize);
  else
    fuzz_readers::RemoveFile("in.node");

  vtkNew<vtkTetGenPolyReader> reader;
  reader->SetFileName(path.c_str());
  const bool ok = reader->GetExecutive()->Update() != 0;
  fuzz_readers::CheckPolyData(reader->GetOutput(0), ok);
  vtkPolyData* seeds = reader->GetOutput(1);
  if (!ok && seeds->GetNumberOfPoints() != 0)
    fuzz_readers::Broken("a failed read left seed points");
  if (ok)
  {
    vtkPointData* pd = seeds->GetPointData();
    for (int a = 0; a < pd->GetNumberOfArrays(); ++a)
      if (pd->GetAbstractArray(a)->GetNumberOfTuples() != seeds->GetNumberOfPoints())
        fuzz_readers::Broken("a seed array whose length is not the seed count");
  }
  (void)vtkTetGenPolyReader::CanReadFile(path.c_str());
  return 0;
}
