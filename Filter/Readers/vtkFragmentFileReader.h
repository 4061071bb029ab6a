/**
 * @class   vtkFragmentFileReader
 * @brief   base of the readers of the surface formats VTK lacks
 *
 * What every reader of a fragment model shares: the file name, the outcome every format
 * reports (exactly coincident vertices merged, vertices used by no face dropped, fragments
 * found), and one RequestData. It empties every output, resets the outcome, and calls the
 * format's ReadFile; a malformed file (ReadFile throws, through fragmeshReaderSupport.h's
 * LineReader) becomes an error naming the file and the line, the matching vtkErrorCode, empty
 * outputs, a zero outcome and a failed update, the same for every format.
 */
#ifndef vtkFragmentFileReader_h
#define vtkFragmentFileReader_h

#include "fragmeshFilterModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <string> // for ReadFile's argument

class FRAGMESHFILTER_EXPORT vtkFragmentFileReader : public vtkPolyDataAlgorithm
{
public:
  vtkAbstractTypeMacro(vtkFragmentFileReader, vtkPolyDataAlgorithm)
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The file to read.
   */
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /**
   * Outcome of the last read (all 0 after a failed one): vertices equal to an earlier vertex,
   * distinct vertices used by no face, and the number of fragments; points in the output =
   * vertices in the file - merged - unused.
   */
  vtkGetMacro(NumberOfMergedPoints, vtkIdType);
  vtkGetMacro(NumberOfUnusedPoints, vtkIdType);
  vtkGetMacro(NumberOfFragments, int);
  ///@}

protected:
  vtkFragmentFileReader();
  ~vtkFragmentFileReader() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) final;

  /**
   * Reads path into the outputs (each already empty) and sets the outcome; throws on a
   * malformed file (the exception is turned into the error by fragmesh_readers::CurrentFailure).
   */
  virtual void ReadFile(const std::string& path, vtkInformationVector* outputVector) = 0;

  /**
   * Resets the format's own outcome, before a read and after a failed one.
   */
  virtual void ResetOutcome() {}

  char* FileName = nullptr;
  vtkIdType NumberOfMergedPoints = 0;
  vtkIdType NumberOfUnusedPoints = 0;
  int NumberOfFragments = 0;

private:
  vtkFragmentFileReader(const vtkFragmentFileReader&) = delete;
  void operator=(const vtkFragmentFileReader&) = delete;

  void ClearOutputs(vtkInformationVector* outputVector);
};

#endif
