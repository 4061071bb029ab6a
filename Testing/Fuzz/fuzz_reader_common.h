/*
 * fuzz_reader_common.h -- what the three reader harnesses share: the fuzz bytes written to a
 * private temporary file (the readers read files only), and the output invariants every
 * reader promises whatever the file holds.
 */
#ifndef FRAGMESH_FUZZ_READER_COMMON_H
#define FRAGMESH_FUZZ_READER_COMMON_H

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkObject.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

namespace fuzz_readers
{

// A broken invariant is a finding: abort() makes libFuzzer save the input.
[[noreturn]] inline void Broken(const char* what)
{
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

// The directory of this process's input files, made once (libFuzzer -jobs/-fork run
// several processes, so the name carries the pid).
inline const std::string& WorkDir()
{
  static std::string dir;
  if (dir.empty())
  {
    const char* tmp = std::getenv("TMPDIR");
    dir = std::string(tmp && *tmp ? tmp : "/tmp") + "/fragmesh-fuzz-" + std::to_string(getpid());
    std::string cmd = "mkdir -p '" + dir + "'";
    if (std::system(cmd.c_str()) != 0)
      Broken("cannot create the work directory");
    // VTK's error macros would print every rejected file; the status is what is checked.
    vtkObject::GlobalWarningDisplayOff();
  }
  return dir;
}

// Writes bytes to WorkDir()/name and returns the path.
inline std::string WriteFile(const std::string& name, const uint8_t* data, size_t size)
{
  const std::string path = WorkDir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f)
    Broken("cannot write the input file");
  if (size && std::fwrite(data, 1, size, f) != size)
    Broken("short write of the input file");
  std::fclose(f);
  return path;
}

inline void RemoveFile(const std::string& name)
{
  std::remove((WorkDir() + "/" + name).c_str());
}

// Every reader: a failed read leaves an empty output; a successful one has finite points,
// polygons of at least 3 corners that index existing points, and cell arrays with one
// tuple per cell.
inline void CheckPolyData(vtkPolyData* pd, bool ok)
{
  if (!pd)
    Broken("no output");
  const vtkIdType np = pd->GetNumberOfPoints();
  const vtkIdType nc = pd->GetNumberOfCells();
  if (!ok)
  {
    if (np != 0 || nc != 0)
      Broken("a failed read left a non-empty output");
    return;
  }
  for (vtkIdType i = 0; i < np; ++i)
  {
    double p[3];
    pd->GetPoint(i, p);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      Broken("a non-finite point");
  }
  vtkCellArray* polys = pd->GetPolys();
  if (polys->GetNumberOfCells() != nc)
    Broken("cells other than polygons");
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c)
  {
    polys->GetCellAtId(c, n, ids);
    if (n < 3)
      Broken("a polygon with fewer than 3 corners");
    for (vtkIdType k = 0; k < n; ++k)
      if (ids[k] < 0 || ids[k] >= np)
        Broken("a polygon corner out of range");
  }
  vtkCellData* cd = pd->GetCellData();
  for (int a = 0; a < cd->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* arr = cd->GetAbstractArray(a);
    if (arr && arr->GetNumberOfTuples() != nc)
      Broken("a cell array whose length is not the cell count");
  }
  vtkDataArray* frag = cd->GetArray("FragmentId");
  if (frag)
    for (vtkIdType c = 0; c < nc; ++c)
      if (frag->GetTuple1(c) < 0)
        Broken("a negative FragmentId");
}

} // namespace fuzz_readers

#endif
