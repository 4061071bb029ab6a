// Shared by the reader tests: a CHECK macro that counts failures, an observer that captures
// the reader's error messages, helpers to write malformed variants of a good file, and
// independent checks of a surface (edge use, orientation, enclosed volume).
#ifndef ReaderTestSupport_h
#define ReaderTestSupport_h

#include "vtkAlgorithm.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkIdList.h"
#include "vtkLogger.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStringOutputWindow.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

static int g_failures = 0;

#define CHECK(cond, msg)                                                                           \
  do                                                                                               \
  {                                                                                                \
    if (!(cond))                                                                                   \
    {                                                                                              \
      ++g_failures;                                                                                \
      std::cerr << __FILE__ << ":" << __LINE__ << ": CHECK failed: " #cond << " -- " << msg        \
                << std::endl;                                                                      \
    }                                                                                              \
  } while (0)

// Collects the messages of ErrorEvent and WarningEvent (observing them also keeps the reader's
// own messages off the output window).
class MessageCapture : public vtkCommand
{
public:
  static MessageCapture* New() { return new MessageCapture; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    const char* text = static_cast<const char*>(data);
    (event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings)
      .push_back(text ? text : "");
  }
  std::vector<std::string> Errors, Warnings;
};

inline std::string ReadText(const std::string& path)
{
  std::ifstream f(path, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

inline void WriteText(const std::string& path, const std::string& text)
{
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// The lines of a file, without their '\n'.
inline std::vector<std::string> SplitLines(const std::string& text)
{
  std::vector<std::string> lines;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line))
  {
    lines.push_back(line);
  }
  return lines;
}

inline std::string JoinLines(const std::vector<std::string>& lines, size_t count)
{
  std::string out;
  for (size_t i = 0; i < count && i < lines.size(); ++i)
  {
    out += lines[i] + "\n";
  }
  return out;
}

// True when a line holds something besides whitespace and (if hashComments) a '#' comment.
inline bool Significant(const std::string& line, bool hashComments)
{
  for (char c : line)
  {
    if (hashComments && c == '#')
    {
      return false;
    }
    if (c != ' ' && c != '\t' && c != '\r')
    {
      return true;
    }
  }
  return false;
}

// Runs the reader; true if the update succeeded.
inline bool RunReader(vtkAlgorithm* reader, MessageCapture* capture)
{
  capture->Errors.clear();
  capture->Warnings.clear();
  return reader->GetExecutive()->Update() != 0;
}

// Expects the read of `file` to fail with one error message that names the file and, if
// line > 0, that line ("FILE:LINE:"), and expects every output to be empty.
inline void ExpectFailure(vtkAlgorithm* reader, MessageCapture* capture,
  const std::function<void(const char*)>& setFileName, const std::string& file,
  const std::string& namedFile, long long line, const std::string& why)
{
  setFileName(file.c_str());
  bool ok = RunReader(reader, capture);
  CHECK(!ok, why << ": the update of " << file << " succeeded");
  CHECK(capture->Errors.size() == 1,
    why << ": expected one error message, got " << capture->Errors.size());
  std::string all;
  for (const std::string& e : capture->Errors)
  {
    all += e;
  }
  if (line >= 0)
  {
    const std::string where = line > 0 ? namedFile + ":" + std::to_string(line) + ":" : namedFile;
    CHECK(all.find(where) != std::string::npos,
      why << ": the error does not name '" << where << "': " << all);
  }
  else
  {
    // Some line, whichever it is: "FILE:" followed by a digit.
    size_t at = all.find(namedFile + ":");
    size_t digit = at == std::string::npos ? at : at + namedFile.size() + 1;
    CHECK(digit != std::string::npos && digit < all.size() && std::isdigit(
            static_cast<unsigned char>(all[digit])),
      why << ": the error does not name '" << namedFile << ":LINE': " << all);
  }
  for (int port = 0; port < reader->GetNumberOfOutputPorts(); ++port)
  {
    vtkPolyData* out = vtkPolyData::SafeDownCast(reader->GetOutputDataObject(port));
    CHECK(out && out->GetNumberOfPoints() == 0 && out->GetNumberOfCells() == 0,
      why << ": output " << port << " is not empty after a failed read");
  }
}

// Where a variant is written: returns the path to read and the file the error must name (they
// differ when the variant is a sibling file, such as a TetGen .node).
using VariantWriter =
  std::function<std::pair<std::string, std::string>(const std::string& tag, const std::string& text)>;

// Every corruption of a good file must fail, naming the file and the line:
// - every truncation before its last significant line (unless truncationValid(kept lines)),
//   at the line after the last one kept;
// - every significant line replaced by garbage, at that line;
// - every significant line cut in half with the rest of the file dropped, at some line.
inline void ExpectEveryCorruptionFails(vtkAlgorithm* reader, MessageCapture* capture,
  const std::function<void(const char*)>& setFileName, const std::string& goodText,
  bool hashComments, const VariantWriter& write, const std::function<bool(size_t)>& truncationValid,
  const std::string& label)
{
  const std::vector<std::string> lines = SplitLines(goodText);
  size_t lastSignificant = 0;
  for (size_t i = 0; i < lines.size(); ++i)
  {
    if (Significant(lines[i], hashComments))
    {
      lastSignificant = i;
    }
  }
  for (size_t k = 0; k <= lastSignificant; ++k)
  {
    if (truncationValid(k))
    {
      continue;
    }
    auto f = write("trunc" + std::to_string(k), JoinLines(lines, k));
    ExpectFailure(reader, capture, setFileName, f.first, f.second, static_cast<long long>(k) + 1,
      label + " truncated after " + std::to_string(k) + " lines");
  }
  for (size_t i = 0; i < lines.size(); ++i)
  {
    if (!Significant(lines[i], hashComments))
    {
      continue;
    }
    std::vector<std::string> bad(lines);
    bad[i] = "@@ garbage %%";
    auto f = write("garbage" + std::to_string(i + 1), JoinLines(bad, bad.size()));
    ExpectFailure(reader, capture, setFileName, f.first, f.second, static_cast<long long>(i) + 1,
      label + " with garbage on line " + std::to_string(i + 1));

    std::string content = lines[i];
    if (hashComments && content.find('#') != std::string::npos)
    {
      content = content.substr(0, content.find('#'));
    }
    while (!content.empty() && (content.back() == ' ' || content.back() == '\t'))
    {
      content.pop_back();
    }
    std::vector<std::string> cut(lines.begin(), lines.begin() + static_cast<long>(i) + 1);
    cut[i] = content.substr(0, content.size() / 2);
    if (!Significant(cut[i], hashComments) && truncationValid(i))
    {
      continue; // the cut left a blank line where the file may end
    }
    f = write("cut" + std::to_string(i + 1), JoinLines(cut, cut.size()));
    ExpectFailure(reader, capture, setFileName, f.first, f.second, -1,
      label + " cut in the middle of line " + std::to_string(i + 1));
  }
}

inline std::vector<int> IntValues(vtkPolyData* pd, const char* name)
{
  std::vector<int> v;
  vtkDataArray* a = pd->GetCellData()->GetArray(name);
  if (!a)
  {
    return v;
  }
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    v.push_back(static_cast<int>(a->GetTuple1(i)));
  }
  return v;
}

// Directed edge counts of the polygons: a closed, coherently oriented surface uses every
// undirected edge twice, once in each direction.
inline bool ClosedAndCoherent(vtkPolyData* pd, std::string& why)
{
  std::map<std::pair<vtkIdType, vtkIdType>, int> directed;
  vtkCellArray* polys = pd->GetPolys();
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c)
  {
    polys->GetCellAtId(c, ids);
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
    {
      ++directed[{ ids->GetId(k), ids->GetId((k + 1) % ids->GetNumberOfIds()) }];
    }
  }
  for (const auto& e : directed)
  {
    auto back = directed.find({ e.first.second, e.first.first });
    if (e.second != 1 || back == directed.end() || back->second != 1)
    {
      why = "edge " + std::to_string(e.first.first) + "-" + std::to_string(e.first.second) +
        " is used " + std::to_string(e.second) + " times in this direction and " +
        std::to_string(back == directed.end() ? 0 : back->second) + " in the other";
      return false;
    }
  }
  return true;
}

// Volume enclosed by the polygons (fan-triangulated), by the divergence theorem: positive when
// the normals point out.
inline double EnclosedVolume(vtkPolyData* pd)
{
  vtkCellArray* polys = pd->GetPolys();
  vtkNew<vtkIdList> ids;
  double v = 0;
  for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c)
  {
    polys->GetCellAtId(c, ids);
    double a[3], b[3], d[3];
    pd->GetPoint(ids->GetId(0), a);
    for (vtkIdType k = 1; k + 1 < ids->GetNumberOfIds(); ++k)
    {
      pd->GetPoint(ids->GetId(k), b);
      pd->GetPoint(ids->GetId(k + 1), d);
      v += (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) +
             a[2] * (b[0] * d[1] - b[1] * d[0])) /
        6.0;
    }
  }
  return v;
}

// The executive reports every failed update with a long dump of the request; the tests check
// the reader's own messages through MessageCapture, so the output window is silenced.
inline void QuietOutputWindow()
{
  vtkNew<vtkStringOutputWindow> quiet;
  vtkOutputWindow::SetInstance(quiet);
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

inline int Finish(const char* name)
{
  if (g_failures)
  {
    std::cerr << name << ": " << g_failures << " check(s) failed" << std::endl;
    return 1;
  }
  std::cout << name << ": all checks passed" << std::endl;
  return 0;
}

#endif
