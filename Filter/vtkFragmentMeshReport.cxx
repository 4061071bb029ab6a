#include "vtkFragmentMeshReport.h"

#include "fragmeshArrayNames.h"
#include "fragmeshRegionVolumes.h"
#include "vtkFragmentMesher.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkUnstructuredGrid.h"

#include "fragmesh.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(vtkFragmentMeshReport);

namespace
{
constexpr int DefaultMaxForcedListed = 200;
constexpr double BinDegrees = 180.0 / FM_HISTOGRAM_BINS;

// What the page shows, read from the mesh's arrays and field data.
struct Summary
{
  vtkIdType Tets = 0;
  vtkIdType Points = 0;
  double MinDihedral = 180.0;         // over every tet
  double MinDihedralUnforced = 180.0; // over the tets with ForcedCause 0
  double MaxDihedral = 0.0;           // over every tet
  bool HasMaxDihedral = false;
  std::map<int, std::pair<vtkIdType, double>> Regions; // RegionId -> tets, volume
  std::vector<vtkIdType> Forced;                       // forced tets, by cell id
  vtkIdType ForcedByKind[FM_FORCED_KIND_COUNT] = { 0, 0, 0 };
};

vtkDataArray* CellArray(vtkUnstructuredGrid* mesh, const char* name)
{
  return mesh->GetCellData()->GetArray(name);
}

Summary Summarise(vtkUnstructuredGrid* mesh)
{
  Summary s;
  s.Tets = mesh->GetNumberOfCells();
  s.Points = mesh->GetNumberOfPoints();
  vtkDataArray* minAngle = CellArray(mesh, fragmesh::MinDihedralAngleName);
  vtkDataArray* maxAngle = CellArray(mesh, fragmesh::MaxDihedralAngleName);
  vtkDataArray* cause = CellArray(mesh, fragmesh::ForcedCauseName);
  s.HasMaxDihedral = maxAngle != nullptr;
  s.Regions = fragmesh::RegionTetsAndVolumes(mesh);
  for (vtkIdType c = 0; c < s.Tets; ++c)
  {
    const int kind = cause ? static_cast<int>(cause->GetComponent(c, 0)) : FM_FORCED_NONE;
    if (kind > FM_FORCED_NONE && kind < FM_FORCED_KIND_COUNT)
    {
      s.Forced.push_back(c);
      s.ForcedByKind[kind] += 1;
    }
    if (minAngle)
    {
      const double a = minAngle->GetComponent(c, 0);
      s.MinDihedral = std::min(s.MinDihedral, a);
      if (kind == FM_FORCED_NONE)
      {
        s.MinDihedralUnforced = std::min(s.MinDihedralUnforced, a);
      }
    }
    if (maxAngle)
    {
      s.MaxDihedral = std::max(s.MaxDihedral, maxAngle->GetComponent(c, 0));
    }
  }
  return s;
}

std::string Escape(const std::string& text)
{
  std::string out;
  for (char c : text)
  {
    switch (c)
    {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// printf-style formatting in the C locale's digits (the page must not depend on the clock or
// on anything but the mesh and the properties).
std::string Format(const char* format, double value)
{
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string Count(long long value)
{
  return std::to_string(value);
}

// A statistic of the field data, or nothing when the mesh does not carry it.
bool Statistic(vtkFieldData* fd, const char* name, double& value)
{
  vtkDataArray* a = fd ? fd->GetArray(name) : nullptr;
  if (!a || a->GetNumberOfTuples() < 1)
  {
    return false;
  }
  value = a->GetTuple1(0);
  return true;
}

std::string StatisticText(vtkFieldData* fd, const char* name, const char* format)
{
  double v;
  if (!Statistic(fd, name, v))
  {
    return "-";
  }
  return format ? Format(format, v) : Count(static_cast<long long>(v));
}

bool Histogram(vtkFieldData* fd, const char* name, std::vector<double>& counts)
{
  vtkDataArray* a = fd ? fd->GetArray(name) : nullptr;
  if (!a || a->GetNumberOfTuples() != FM_HISTOGRAM_BINS)
  {
    return false;
  }
  counts.resize(FM_HISTOGRAM_BINS);
  for (int b = 0; b < FM_HISTOGRAM_BINS; ++b)
  {
    counts[b] = a->GetTuple1(b);
  }
  return true;
}

const char* const Style = "body{font-family:sans-serif;margin:2em;max-width:70em}"
                          "table{border-collapse:collapse;margin:0.5em 0 1.5em 0}"
                          "th,td{border:1px solid #999;padding:0.2em 0.5em;text-align:right}"
                          "th{background:#eee}td.text{text-align:left}"
                          "svg{margin-right:2em}";

// One cell of the Table I row: its header and its value; `key` names it for a reader.
struct Column
{
  std::string Header;
  std::string Key;
  std::string Value;
};

void WriteTableRow(std::ostream& os, const std::vector<Column>& columns)
{
  os << "<table id=\"table-i\">\n<tr>";
  for (const Column& c : columns)
  {
    os << "<th>" << Escape(c.Header) << "</th>";
  }
  os << "</tr>\n<tr>";
  for (const Column& c : columns)
  {
    os << "<td data-key=\"" << c.Key << "\">" << Escape(c.Value) << "</td>";
  }
  os << "</tr>\n</table>\n";
}

/*
 * A bar plot of two histograms over [0, 180] degrees, before (light) and after (dark) side by
 * side per bin, bar heights on a log scale (log10(1 + count)) so that a handful of bad tets
 * stays visible beside the bulk; a dashed line marks the bad threshold. Every bar carries its
 * count (data-count and a tooltip).
 */
void WriteHistogramPlot(std::ostream& os, const std::string& id, const std::string& caption,
  const std::vector<double>& before, const std::vector<double>& after, double threshold)
{
  const int width = 560, height = 240, left = 50, bottom = 30, top = 30;
  const double plotW = width - left - 10, plotH = height - bottom - top;
  double most = 1.0;
  for (const auto* h : { &before, &after })
  {
    for (double c : *h)
    {
      most = std::max(most, c);
    }
  }
  const double scale = plotH / std::log10(1.0 + most);
  const double binW = plotW / FM_HISTOGRAM_BINS;
  const auto x = [&](double degrees) { return left + degrees / 180.0 * plotW; };
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << id << "\" width=\"" << width
     << "\" height=\"" << height << "\" viewBox=\"0 0 " << width << " " << height << "\">\n";
  os << "<text x=\"" << left << "\" y=\"18\" font-size=\"14\">" << Escape(caption) << "</text>\n";
  os << "<line x1=\"" << left << "\" y1=\"" << top + plotH << "\" x2=\"" << left + plotW
     << "\" y2=\"" << top + plotH << "\" stroke=\"black\"/>\n";
  for (int d = 0; d <= 180; d += 30)
  {
    os << "<text x=\"" << Format("%.1f", x(d)) << "\" y=\"" << height - 10
       << "\" font-size=\"11\" text-anchor=\"middle\">" << d << "</text>\n";
  }
  for (long long decade = 1; decade <= most; decade *= 10)
  {
    const double y = top + plotH - std::log10(1.0 + static_cast<double>(decade)) * scale;
    os << "<text x=\"" << left - 4 << "\" y=\"" << Format("%.1f", y + 4)
       << "\" font-size=\"10\" text-anchor=\"end\">" << decade << "</text>\n";
  }
  const std::pair<const std::vector<double>*, const char*> series[] = { { &before, "before" },
    { &after, "after" } };
  for (int k = 0; k < 2; ++k)
  {
    const std::vector<double>& h = *series[k].first;
    for (int b = 0; b < FM_HISTOGRAM_BINS && b < static_cast<int>(h.size()); ++b)
    {
      const double barH = std::log10(1.0 + h[b]) * scale;
      os << "<rect class=\"" << series[k].second << "\" data-bin=\"" << b << "\" data-count=\""
         << Count(static_cast<long long>(h[b])) << "\" x=\""
         << Format("%.1f", left + b * binW + 1 + k * (binW - 2) / 2) << "\" y=\""
         << Format("%.1f", top + plotH - barH) << "\" width=\"" << Format("%.1f", (binW - 2) / 2)
         << "\" height=\"" << Format("%.1f", barH) << "\" fill=\""
         << (k == 0 ? "#9ecae1" : "#08519c") << "\"><title>" << series[k].second << ", "
         << Format("%g", b * BinDegrees) << "-" << Format("%g", (b + 1) * BinDegrees)
         << " degrees: " << Count(static_cast<long long>(h[b])) << " tets</title></rect>\n";
    }
  }
  os << "<line x1=\"" << Format("%.1f", x(threshold)) << "\" y1=\"" << top << "\" x2=\""
     << Format("%.1f", x(threshold)) << "\" y2=\"" << top + plotH
     << "\" stroke=\"#c00\" stroke-dasharray=\"4,3\"/>\n";
  os << "<rect x=\"" << width - 170 << "\" y=\"8\" width=\"10\" height=\"10\" fill=\"#9ecae1\"/>"
     << "<text x=\"" << width - 156 << "\" y=\"17\" font-size=\"11\">before</text>"
     << "<rect x=\"" << width - 100 << "\" y=\"8\" width=\"10\" height=\"10\" fill=\"#08519c\"/>"
     << "<text x=\"" << width - 86 << "\" y=\"17\" font-size=\"11\">after</text>\n";
  os << "</svg>\n";
}

void WriteHistograms(std::ostream& os, vtkFieldData* fd, double badMin, double badMax)
{
  const char* const names[4] = { fragmesh::MinDihedralBeforeName, fragmesh::MinDihedralAfterName,
    fragmesh::MaxDihedralBeforeName, fragmesh::MaxDihedralAfterName };
  std::vector<double> h[4];
  for (int i = 0; i < 4; ++i)
  {
    if (!Histogram(fd, names[i], h[i]))
    {
      os << "<p>The mesh carries no dihedral histograms (field data " << names[i] << ").</p>\n";
      return;
    }
  }
  os << "<p>Tets per " << Format("%g", BinDegrees)
     << "-degree bin of their smallest and of their largest dihedral angle, before and after "
        "the improvement (bar height: log scale; dashed: the bad threshold).</p>\n<div>\n";
  WriteHistogramPlot(os, "plot-min-dihedral", "smallest dihedral angle per tet (degrees)", h[0],
    h[1], badMin);
  WriteHistogramPlot(os, "plot-max-dihedral", "largest dihedral angle per tet (degrees)", h[2],
    h[3], badMax);
  os << "</div>\n<table id=\"histograms\">\n<tr><th>degrees</th>";
  for (int i = 0; i < 4; ++i)
  {
    os << "<th>" << names[i] << "</th>";
  }
  os << "</tr>\n";
  for (int b = 0; b < FM_HISTOGRAM_BINS; ++b)
  {
    os << "<tr><td>" << Format("%g", b * BinDegrees) << "-" << Format("%g", (b + 1) * BinDegrees)
       << "</td>";
    for (int i = 0; i < 4; ++i)
    {
      os << "<td data-histogram=\"" << names[i] << "\" data-bin=\"" << b << "\">"
         << Count(static_cast<long long>(h[i][b])) << "</td>";
    }
    os << "</tr>\n";
  }
  os << "</table>\n";
}

void WriteRegions(std::ostream& os, const Summary& s)
{
  os << "<p>Computed from the mesh: the tets of each RegionId and the sum of their volumes.</p>\n"
     << "<table id=\"regions\">\n<tr><th>region</th><th>tets</th><th>volume</th></tr>\n";
  double total = 0.0;
  for (const auto& r : s.Regions)
  {
    os << "<tr data-region=\"" << r.first << "\"><td>" << r.first << "</td><td class=\"tets\">"
       << r.second.first << "</td><td class=\"volume\">" << Format("%.15g", r.second.second)
       << "</td></tr>\n";
    total += r.second.second;
  }
  os << "<tr><th>all</th><th>" << s.Tets << "</th><th>" << Format("%.15g", total)
     << "</th></tr>\n</table>\n";
}

// The input entities of a cause, with the coordinates of the input vertices they name.
std::string CauseEntities(int kind, const long long ids[2],
  const std::unordered_map<long long, vtkIdType>& pointOf, vtkUnstructuredGrid* mesh)
{
  const auto at = [&](long long v) {
    auto it = pointOf.find(v);
    if (it == pointOf.end())
    {
      return std::string();
    }
    double p[3];
    mesh->GetPoint(it->second, p);
    return " at (" + Format("%.9g", p[0]) + ", " + Format("%.9g", p[1]) + ", " +
      Format("%.9g", p[2]) + ")";
  };
  if (kind == FM_FORCED_FACE_ANGLE)
  {
    return "input vertex " + Count(ids[0]) + at(ids[0]);
  }
  return "input edge " + Count(ids[0]) + "-" + Count(ids[1]) + ", from" + at(ids[0]) + " to" +
    at(ids[1]);
}

void WriteForced(std::ostream& os, vtkUnstructuredGrid* mesh, const Summary& s, int cap)
{
  vtkDataArray* ids = CellArray(mesh, fragmesh::ForcedCauseIdsName);
  vtkDataArray* minAngle = CellArray(mesh, fragmesh::MinDihedralAngleName);
  vtkDataArray* maxAngle = CellArray(mesh, fragmesh::MaxDihedralAngleName);
  vtkDataArray* inputVertex = mesh->GetPointData()->GetArray(fragmesh::InputVertexIdName);
  if (!CellArray(mesh, fragmesh::ForcedCauseName))
  {
    os << "<p>The mesh carries no " << fragmesh::ForcedCauseName << " cell array.</p>\n";
    return;
  }
  os << "<p id=\"forced-count\" data-count=\"" << s.Forced.size() << "\">" << s.Forced.size()
     << " forced bad tets: " << s.ForcedByKind[FM_FORCED_FACE_ANGLE]
     << " at an input vertex with an input face angle below the threshold, "
     << s.ForcedByKind[FM_FORCED_DIHEDRAL]
     << " on an input edge along which two input faces meet at less than the threshold (input "
        "ids as InputVertexId numbers them).</p>\n";
  if (s.Forced.empty())
  {
    return;
  }
  const size_t listed = std::min(s.Forced.size(), static_cast<size_t>(cap));
  // The mesh point of each input vertex a listed cause names.
  std::unordered_map<long long, vtkIdType> pointOf;
  if (inputVertex && ids)
  {
    std::unordered_map<long long, vtkIdType> wanted;
    for (size_t i = 0; i < listed; ++i)
    {
      for (int k = 0; k < 2; ++k)
      {
        wanted.emplace(static_cast<long long>(ids->GetComponent(s.Forced[i], k)), -1);
      }
    }
    for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p)
    {
      const long long v = static_cast<long long>(inputVertex->GetComponent(p, 0));
      if (v >= 0 && wanted.count(v) && !pointOf.count(v))
      {
        pointOf.emplace(v, p);
      }
    }
  }
  vtkDataArray* cause = CellArray(mesh, fragmesh::ForcedCauseName);
  os << "<table id=\"forced\">\n<tr><th>tet</th><th>cause</th><th>input entities</th>"
     << "<th>smallest dihedral</th><th>largest dihedral</th></tr>\n";
  for (size_t i = 0; i < listed; ++i)
  {
    const vtkIdType t = s.Forced[i];
    const int kind = static_cast<int>(cause->GetComponent(t, 0));
    long long cid[2] = { -1, -1 };
    for (int k = 0; k < 2 && ids; ++k)
    {
      cid[k] = static_cast<long long>(ids->GetComponent(t, k));
    }
    os << "<tr data-tet=\"" << t << "\" data-cause=\"" << kind << "\" data-ids=\"" << cid[0]
       << " " << cid[1] << "\"><td>" << t << "</td><td class=\"text\">"
       << (kind == FM_FORCED_FACE_ANGLE ? "input face angle" : "input dihedral")
       << "</td><td class=\"text\">" << Escape(CauseEntities(kind, cid, pointOf, mesh))
       << "</td><td>" << (minAngle ? Format("%.3f", minAngle->GetComponent(t, 0)) : "-")
       << "</td><td>" << (maxAngle ? Format("%.3f", maxAngle->GetComponent(t, 0)) : "-")
       << "</td></tr>\n";
  }
  os << "</table>\n";
  if (listed < s.Forced.size())
  {
    os << "<p id=\"forced-more\" data-count=\"" << s.Forced.size() - listed << "\">and "
       << s.Forced.size() - listed << " more forced bad tets (not listed).</p>\n";
  }
}

std::vector<Column> TableI(vtkFieldData* fd, const Summary& s)
{
  const auto angle = [](double a) { return Format("%.2f", a); };
  std::vector<Column> c = {
    { "tets", "Tets", Count(s.Tets) },
    { "points", "Points", Count(s.Points) },
    { "bad before", "BadTetsBefore", StatisticText(fd, "BadTetsBefore", nullptr) },
    { "bad after", "BadTetsAfter", StatisticText(fd, "BadTetsAfter", nullptr) },
    { "forced: face angle", "BadTetsForcedFaceAngle",
      StatisticText(fd, "BadTetsForcedFaceAngle", nullptr) },
    { "forced: dihedral", "BadTetsForcedDihedral",
      StatisticText(fd, "BadTetsForcedDihedral", nullptr) },
    { "unforced", "BadTetsUnforced", StatisticText(fd, "BadTetsUnforced", nullptr) },
    { "smallest dihedral", "MinDihedral", s.Tets ? angle(s.MinDihedral) : "-" },
    { "smallest unforced dihedral", "MinDihedralUnforced",
      s.Tets && s.MinDihedralUnforced < 180.0 ? angle(s.MinDihedralUnforced) : "-" },
    { "largest dihedral", "MaxDihedral", s.Tets && s.HasMaxDihedral ? angle(s.MaxDihedral) : "-" },
  };
  const std::pair<const char*, const char*> stages[] = { { "validate", "SecondsValidate" },
    { "lattice", "SecondsLattice" }, { "Delaunay", "SecondsDelaunay" },
    { "edges", "SecondsEdges" }, { "faces", "SecondsFaces" }, { "classify", "SecondsClassify" },
    { "improve", "SecondsImprove" }, { "total", "SecondsTotal" } };
  for (const auto& stage : stages)
  {
    c.push_back(
      { std::string(stage.first) + " s", stage.second, StatisticText(fd, stage.second, "%.3f") });
  }
  return c;
}
} // namespace

//------------------------------------------------------------------------------
vtkFragmentMeshReport::vtkFragmentMeshReport()
  : Title(nullptr)
  , MaxForcedListed(DefaultMaxForcedListed)
{
  fm_options defaults;
  fm_options_default(&defaults);
  this->BadMinDihedral = defaults.bad_min_dihedral;
  this->BadMaxDihedral = defaults.bad_max_dihedral;
}

vtkFragmentMeshReport::~vtkFragmentMeshReport()
{
  this->SetTitle(nullptr);
}

void vtkFragmentMeshReport::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Title: " << (this->Title ? this->Title : "(none)") << "\n";
  os << indent << "BadMinDihedral: " << this->BadMinDihedral << "\n";
  os << indent << "BadMaxDihedral: " << this->BadMaxDihedral << "\n";
  os << indent << "MaxForcedListed: " << this->MaxForcedListed << "\n";
  os << indent << "LastErrorMessage: " << this->LastErrorMessage << "\n";
}

bool vtkFragmentMeshReport::Fail(const std::string& message)
{
  this->LastErrorMessage = message;
  vtkErrorMacro(<< message);
  return false;
}

//------------------------------------------------------------------------------
bool vtkFragmentMeshReport::Write(vtkFragmentMesher* mesher, const char* fileName)
{
  if (!mesher)
  {
    return this->Fail("no mesher given");
  }
  if (mesher->GetLastStatus() != FM_OK)
  {
    return this->Fail(std::string("the mesher's last run failed: ") + mesher->GetLastErrorMessage());
  }
  this->SetBadMinDihedral(mesher->GetBadMinDihedral());
  this->SetBadMaxDihedral(mesher->GetBadMaxDihedral());
  return this->WriteMesh(mesher->GetOutput(), fileName);
}

bool vtkFragmentMeshReport::WriteMesh(vtkUnstructuredGrid* mesh, const char* fileName)
{
  this->LastErrorMessage.clear();
  if (!fileName || !*fileName)
  {
    return this->Fail("no file name given for the report");
  }
  if (!mesh)
  {
    return this->Fail(std::string("no mesh to report in ") + fileName);
  }
  const Summary s = Summarise(mesh);
  vtkFieldData* fd = mesh->GetFieldData();
  const std::string title = this->Title && *this->Title ? this->Title : "";
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n"
     << "<meta charset=\"utf-8\"/>\n<title>fragmesh report" << (title.empty() ? "" : ": ")
     << Escape(title) << "</title>\n<style>" << Style << "</style>\n</head>\n<body>\n";
  os << "<h1>fragmesh quality report" << (title.empty() ? "" : ": ") << Escape(title)
     << "</h1>\n<p>A tet is bad when one of its dihedral angles is below "
     << Format("%g", this->BadMinDihedral) << " or above " << Format("%g", this->BadMaxDihedral)
     << " degrees. A bad tet is forced when an input feature sharper than the threshold touches "
        "it (its cause is listed below); the others are unforced.</p>\n";
  os << "<h2>Table I row</h2>\n";
  WriteTableRow(os, TableI(fd, s));
  os << "<h2>Dihedral angles</h2>\n";
  WriteHistograms(os, fd, this->BadMinDihedral, this->BadMaxDihedral);
  os << "<h2>Regions</h2>\n";
  WriteRegions(os, s);
  os << "<h2>Forced bad tets</h2>\n";
  WriteForced(os, mesh, s, this->MaxForcedListed);
  os << "</body>\n</html>\n";

  errno = 0;
  std::ofstream file(fileName, std::ios::binary | std::ios::trunc);
  if (!file)
  {
    const int e = errno;
    return this->Fail(
      std::string("cannot write ") + fileName + ": " + (e ? std::strerror(e) : "cannot open"));
  }
  const std::string html = os.str();
  file.write(html.data(), static_cast<std::streamsize>(html.size()));
  file.close();
  if (!file)
  {
    const int e = errno;
    return this->Fail(
      std::string("cannot write ") + fileName + ": " + (e ? std::strerror(e) : "write failed"));
  }
  return true;
}
