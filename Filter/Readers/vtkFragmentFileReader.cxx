#include "vtkFragmentFileReader.h"

#include "fragmeshReaderSupport.h"

#include "vtkErrorCode.h"
#include "vtkInformationVector.h"
#include "vtkPolyData.h"

vtkFragmentFileReader::vtkFragmentFileReader()
{
  this->SetNumberOfInputPorts(0);
}

vtkFragmentFileReader::~vtkFragmentFileReader()
{
  this->SetFileName(nullptr);
}

void vtkFragmentFileReader::ClearOutputs(vtkInformationVector* outputVector)
{
  for (int port = 0; port < this->GetNumberOfOutputPorts(); ++port)
  {
    vtkPolyData::GetData(outputVector, port)->Initialize();
  }
}

int vtkFragmentFileReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  this->ClearOutputs(outputVector);
  this->SetErrorCode(vtkErrorCode::NoError);
  this->NumberOfMergedPoints = 0;
  this->NumberOfUnusedPoints = 0;
  this->NumberOfFragments = 0;
  this->ResetOutcome();
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro("No FileName set.");
    this->SetErrorCode(vtkErrorCode::NoFileNameError);
    return 0;
  }
  const std::string path = this->FileName;
  try
  {
    this->ReadFile(path, outputVector);
    this->UpdateProgress(1.0);
    return 1;
  }
  catch (const std::exception&)
  {
    const fragmesh_readers::ReadFailure failure = fragmesh_readers::CurrentFailure(path);
    vtkErrorMacro(<< failure.Message);
    this->SetErrorCode(failure.Code);
  }
  this->ClearOutputs(outputVector);
  this->NumberOfMergedPoints = 0;
  this->NumberOfUnusedPoints = 0;
  this->NumberOfFragments = 0;
  this->ResetOutcome();
  return 0;
}

void vtkFragmentFileReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "NumberOfMergedPoints: " << this->NumberOfMergedPoints << "\n";
  os << indent << "NumberOfUnusedPoints: " << this->NumberOfUnusedPoints << "\n";
  os << indent << "NumberOfFragments: " << this->NumberOfFragments << "\n";
}
