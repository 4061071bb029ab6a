// Private helpers shared by the reader classes of Filter/Readers/ (header only, so that the
// module needs nothing but the class list of readers.cmake). Not part of the module's API and
// not wrapped.
//
// Every reader parses line by line and throws ReadError at the first problem; RequestData
// catches it, reports it with vtkErrorMacro and leaves the output empty. Nothing allocates
// from a count read in the file before the data it announces has been seen, so a file that
// declares 10^15 nodes fails at its end instead of exhausting memory, and every loop consumes a
// line, so no input can make a reader spin.
#ifndef fragmeshReaderSupport_h
#define fragmeshReaderSupport_h

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkErrorCode.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace fragmesh_readers
{

// A parse failure: "FILE:LINE: message" (or "FILE: message" when no line applies).
class ReadError : public std::runtime_error
{
public:
  ReadError(const std::string& file, long long line, const std::string& message)
    : std::runtime_error(Format(file, line, message))
  {
  }

private:
  static std::string Format(const std::string& file, long long line, const std::string& message)
  {
    std::ostringstream os;
    os << file;
    if (line > 0)
    {
      os << ":" << line;
    }
    os << ": " << message;
    return os.str();
  }
};

// The outcome of a RequestData whose parse threw: the message to report with vtkErrorMacro and
// the VTK error code to set. Called inside a catch block; a ReadError is a format error, a
// bad_alloc an out-of-memory one, and any other exception is passed on unchanged.
struct ReadFailure
{
  std::string Message;
  unsigned long Code;
};

inline ReadFailure CurrentFailure(const std::string& path)
{
  try
  {
    throw;
  }
  catch (const ReadError& e)
  {
    return { e.what(), vtkErrorCode::FileFormatError };
  }
  catch (const std::bad_alloc&)
  {
    return { path + ": out of memory", vtkErrorCode::UnknownError };
  }
}

// The progress function of a reader's LineReader: parsing covers 0 to 0.9 of the reader's
// progress (building the output the rest), and an abort request stops the parse.
template <class Algorithm>
std::function<bool(double)> ParseProgress(Algorithm* algorithm)
{
  return [algorithm](double f) {
    algorithm->UpdateProgress(0.9 * f);
    return !algorithm->GetAbortExecute();
  };
}

// Largest count a file may declare: cell arrays are Int32 and ids must fit in them.
constexpr long long MaxCount = std::numeric_limits<int>::max();

// Reads a text file one significant line at a time (blank lines and, if asked, '#' comments
// skipped), split into whitespace-separated tokens, and knows the line number of each.
class LineReader
{
public:
  LineReader(const std::string& path, bool hashComments)
    : Path(path)
    , HashComments(hashComments)
  {
    this->In.open(path, std::ios::in | std::ios::binary);
    if (!this->In)
    {
      throw ReadError(path, 0, std::string("cannot open the file: ") + std::strerror(errno));
    }
    this->In.seekg(0, std::ios::end);
    this->FileSize = static_cast<double>(this->In.tellg());
    this->In.seekg(0, std::ios::beg);
  }

  // Called every few thousand lines with the fraction of the file read; returning false aborts.
  void SetProgress(std::function<bool(double)> progress) { this->Progress = std::move(progress); }

  // Advances to the next significant line; false at the end of the file.
  bool Next()
  {
    if (this->AtEnd)
    {
      return false;
    }
    while (std::getline(this->In, this->Buf))
    {
      ++this->LineNo;
      if ((this->LineNo & 0x3fff) == 0 && this->Progress)
      {
        double f = this->FileSize > 0 ? static_cast<double>(this->In.tellg()) / this->FileSize : 0;
        if (!this->Progress(f))
        {
          this->Fail("reading aborted");
        }
      }
      this->Split();
      if (!this->Tok.empty())
      {
        return true;
      }
    }
    ++this->LineNo; // the end of the file is reported as the line after the last one
    this->AtEnd = true;
    this->Tok.clear();
    return false;
  }

  // Next() that treats the end of the file as an error: `what` says what was expected.
  void Require(const std::string& what)
  {
    if (!this->Next())
    {
      this->Fail("unexpected end of file, expected " + what);
    }
  }

  size_t Size() const { return this->Tok.size(); }
  std::string_view Token(size_t i) const { return this->Tok[i]; }
  const std::string& Raw() const { return this->Buf; }
  long long Line() const { return this->LineNo; }
  bool Eof() const { return this->AtEnd; }
  const std::string& File() const { return this->Path; }

  [[noreturn]] void Fail(const std::string& message) const
  {
    throw ReadError(this->Path, this->LineNo, message);
  }

  void ExpectTokens(size_t lo, size_t hi, const std::string& what) const
  {
    if (this->Tok.size() < lo || this->Tok.size() > hi)
    {
      std::ostringstream os;
      os << what << ": expected ";
      if (lo == hi)
      {
        os << lo;
      }
      else if (hi == std::numeric_limits<size_t>::max())
      {
        os << "at least " << lo;
      }
      else
      {
        os << lo << " to " << hi;
      }
      os << (lo == 1 && hi == 1 ? " value" : " values") << ", found " << this->Tok.size();
      this->Fail(os.str());
    }
  }

  long long Int(size_t i, const std::string& what) const
  {
    long long v = 0;
    if (!ParseInt(this->Tok[i], v))
    {
      this->Fail(what + ": '" + Shown(this->Tok[i]) + "' is not an integer");
    }
    return v;
  }

  // A non-negative count no larger than MaxCount.
  long long Count(size_t i, const std::string& what) const
  {
    long long v = this->Int(i, what);
    if (v < 0 || v > MaxCount)
    {
      this->Fail(what + ": " + std::to_string(v) + " is out of range");
    }
    return v;
  }

  double Real(size_t i, const std::string& what) const
  {
    double v = 0;
    if (!ParseReal(this->Tok[i], v))
    {
      this->Fail(what + ": '" + Shown(this->Tok[i]) + "' is not a number");
    }
    if (!std::isfinite(v))
    {
      this->Fail(what + ": '" + Shown(this->Tok[i]) + "' is not finite");
    }
    return v;
  }

  static bool ParseInt(std::string_view s, long long& v)
  {
    if (!s.empty() && s[0] == '+')
    {
      s.remove_prefix(1);
    }
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
  }

  // Locale-independent (ParaView may run with a decimal comma locale).
  static bool ParseReal(std::string_view s, double& v)
  {
    if (!s.empty() && s[0] == '+')
    {
      s.remove_prefix(1);
    }
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
  }

  // A token as it may be quoted in a message: bounded and printable.
  static std::string Shown(std::string_view s)
  {
    std::string out;
    for (char c : s.substr(0, 40))
    {
      unsigned char u = static_cast<unsigned char>(c);
      out += (u >= 0x20 && u < 0x7f) ? c : '?';
    }
    if (s.size() > 40)
    {
      out += "...";
    }
    return out;
  }

private:
  void Split()
  {
    this->Tok.clear();
    std::string_view line(this->Buf);
    if (this->HashComments)
    {
      size_t hash = line.find('#');
      if (hash != std::string_view::npos)
      {
        line = line.substr(0, hash);
      }
    }
    size_t i = 0;
    const size_t n = line.size();
    while (i < n)
    {
      unsigned char c = static_cast<unsigned char>(line[i]);
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v')
      {
        ++i;
        continue;
      }
      if (c < 0x20 || c == 0x7f)
      {
        // A text format never holds control characters: this is a binary or corrupted file.
        this->Fail("binary or corrupted data (control character " + std::to_string(c) +
          "); only ASCII files are supported");
      }
      size_t j = i;
      while (j < n)
      {
        unsigned char d = static_cast<unsigned char>(line[j]);
        if (d == ' ' || d == '\t' || d == '\r' || d == '\f' || d == '\v' || d < 0x20 || d == 0x7f)
        {
          break;
        }
        ++j;
      }
      this->Tok.push_back(line.substr(i, j - i));
      i = j;
    }
  }

  std::ifstream In;
  std::string Path;
  bool HashComments;
  std::string Buf;
  std::vector<std::string_view> Tok;
  long long LineNo = 0;
  bool AtEnd = false;
  double FileSize = 0;
  std::function<bool(double)> Progress;
};

// Raw polygons: corner indices into the raw point list, and for each polygon the line it came
// from (to name it in a later error).
struct RawPolygons
{
  std::vector<vtkIdType> Connectivity;
  std::vector<vtkIdType> Offsets{ 0 };

  void Add(const std::vector<vtkIdType>& corners)
  {
    this->Connectivity.insert(this->Connectivity.end(), corners.begin(), corners.end());
    this->Offsets.push_back(static_cast<vtkIdType>(this->Connectivity.size()));
  }
  vtkIdType Count() const { return static_cast<vtkIdType>(this->Offsets.size()) - 1; }
};

// Turns raw points and polygons into the output's points and polys. Exactly coincident points
// are merged, as the fragment-model encoding requires (conformity is decided on indices), and
// points no polygon uses are dropped, since the mesher would otherwise insert them. The kept
// points stay in the order of their first occurrence, so a file that needs neither step is
// reproduced index for index.
struct CompactResult
{
  vtkIdType Merged = 0; // raw points equal to an earlier raw point
  vtkIdType Unused = 0; // distinct positions used by no polygon
};

inline CompactResult CompactSurface(const std::vector<double>& xyz, const RawPolygons& polys,
  vtkPolyData* output)
{
  struct Key
  {
    double x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct KeyHash
  {
    size_t operator()(const Key& k) const
    {
      // -0.0 == 0.0, so both must hash alike: hash the value after adding 0.0.
      uint64_t h = 1469598103934665603ull;
      for (double d : { k.x + 0.0, k.y + 0.0, k.z + 0.0 })
      {
        uint64_t b;
        std::memcpy(&b, &d, sizeof b);
        h = (h ^ b) * 1099511628211ull;
        h ^= h >> 29;
      }
      return static_cast<size_t>(h);
    }
  };

  const vtkIdType n = static_cast<vtkIdType>(xyz.size() / 3);
  std::vector<vtkIdType> rep(static_cast<size_t>(n));
  std::unordered_map<Key, vtkIdType, KeyHash> first;
  first.reserve(static_cast<size_t>(n));
  CompactResult result;
  for (vtkIdType i = 0; i < n; ++i)
  {
    Key k{ xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2] };
    auto it = first.emplace(k, i).first;
    rep[i] = it->second;
    if (it->second != i)
    {
      ++result.Merged;
    }
  }
  std::vector<char> used(static_cast<size_t>(n), 0);
  for (vtkIdType c : polys.Connectivity)
  {
    used[rep[c]] = 1;
  }
  std::vector<vtkIdType> newId(static_cast<size_t>(n), -1);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkIdType kept = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    if (rep[i] != i)
    {
      continue;
    }
    if (!used[i])
    {
      ++result.Unused;
      continue;
    }
    newId[i] = kept++;
    points->InsertNextPoint(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  }

  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(polys.Offsets.size()));
  for (size_t k = 0; k < polys.Offsets.size(); ++k)
  {
    offsets->SetValue(static_cast<vtkIdType>(k), polys.Offsets[k]);
  }
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(polys.Connectivity.size()));
  for (size_t k = 0; k < polys.Connectivity.size(); ++k)
  {
    connectivity->SetValue(static_cast<vtkIdType>(k), newId[rep[polys.Connectivity[k]]]);
  }
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, connectivity);
  output->SetPoints(points);
  output->SetPolys(cells);
  return result;
}

// An Int32 cell array for the output (the encoding's type for ids and markers).
inline void AddCellArray(vtkPolyData* output, const char* name, const std::vector<int>& values)
{
  vtkNew<vtkIntArray> array;
  array->SetName(name);
  array->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  for (size_t k = 0; k < values.size(); ++k)
  {
    array->SetValue(static_cast<vtkIdType>(k), values[k]);
  }
  output->GetCellData()->AddArray(array);
}

// Maps arbitrary tags to 0..F-1 in increasing tag order; returns the id of each input value.
inline std::vector<int> DenseRenumber(const std::vector<int>& tags, std::vector<int>* distinct)
{
  std::vector<int> sorted(tags);
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::vector<int> ids(tags.size());
  for (size_t k = 0; k < tags.size(); ++k)
  {
    ids[k] = static_cast<int>(std::lower_bound(sorted.begin(), sorted.end(), tags[k]) - sorted.begin());
  }
  if (distinct)
  {
    *distinct = sorted;
  }
  return ids;
}

// Converts a tag or marker read as long long to the Int32 of the output arrays.
inline int TagValue(const LineReader& in, long long v, const std::string& what)
{
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
  {
    in.Fail(what + " " + std::to_string(v) + " does not fit in a 32-bit integer");
  }
  return static_cast<int>(v);
}

// A reader's CanReadFile: 1 when the file's first significant line passes test, 0 when it
// does not or the file cannot be read.
template <class Test>
int FirstLinePasses(const char* fileName, bool comments, Test&& test)
{
  try
  {
    LineReader in(fileName ? fileName : "", comments);
    return (in.Next() && test(in)) ? 1 : 0;
  }
  catch (const std::exception&)
  {
    return 0;
  }
}

} // namespace fragmesh_readers

#endif
