/*
 * fragmesh -- the command line: read a fragment model, mesh it with vtkFragmentMesher,
 * write the tet mesh and its constrained triangles, print what happened.
 *
 *   fragmesh INPUT [-o OUT.vtu] [options]      (fragmesh --help lists the options)
 *
 * Exit status: 0 success, 1 the mesher rejected the model or failed, 2 a usage error or an
 * input/output file that cannot be read or written.
 */
#include "fragmeshArrayNames.h"
#include "fragmeshRegionVolumes.h"
#include "vtkFragmentMeshReport.h"
#include "vtkFragmentMesher.h"
#include "vtkGmshMeshWriter.h"

#ifdef FRAGMESH_HAVE_VTKOFFFRAGMENTREADER
#include "vtkOFFFragmentReader.h"
#endif
#ifdef FRAGMESH_HAVE_VTKTETGENPOLYREADER
#include "vtkTetGenPolyReader.h"
#endif
#ifdef FRAGMESH_HAVE_VTKGMSHSURFACEREADER
#include "vtkGmshSurfaceReader.h"
#endif

#include "vtkAlgorithm.h"
#include "vtkCallbackCommand.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDataObjectTreeIterator.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkLogger.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkOBJReader.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPLYReader.h"
#include "vtkPointSet.h"
#include "vtkPolyData.h"
#include "vtkPolyDataReader.h"
#include "vtkSTLReader.h"
#include "vtkSmartPointer.h"
#include "vtkUnstructuredGrid.h"
#include "vtkXMLMultiBlockDataReader.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"
#include "vtkXMLUnstructuredGridWriter.h"
#include "vtkXMLWriter.h"
#ifdef FRAGMESH_HAVE_EXODUS
#include "vtkExodusIIWriter.h"
#endif

#include "fragmesh.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{
constexpr int ExitOk = 0;
constexpr int ExitMeshing = 1;
constexpr int ExitUsage = 2;
constexpr const char* DefaultModel = "layered_fault_box.vtp";
constexpr double HistogramBinDegrees = 5.0;
constexpr int HistogramBins = 15; // 0..75 degrees: a min dihedral angle never exceeds 70.53
constexpr int BarWidth = 30;

// ---------------------------------------------------------------------------------------
// Messages: every VTK error and warning goes through here, one line each, prefixed.
class CliOutputWindow : public vtkOutputWindow
{
public:
  static CliOutputWindow* New();
  vtkTypeMacro(CliOutputWindow, vtkOutputWindow);
  void DisplayText(const char* text) override { Print("", text); }
  void DisplayErrorText(const char* text) override
  {
    ++this->Errors;
    Print("error: ", text);
  }
  void DisplayWarningText(const char* text) override { Print("warning: ", text); }
  void DisplayGenericWarningText(const char* text) override { Print("warning: ", text); }
  void DisplayDebugText(const char*) override {}
  int Errors = 0;

private:
  // VTK formats "ERROR: In file, line N\nclass (0x...): message\n\n"; keep the message.
  static void Print(const char* kind, const char* text)
  {
    std::string s = text ? text : "";
    if (s.rfind("ERROR: In ", 0) == 0 || s.rfind("Warning: In ", 0) == 0 ||
      s.rfind("Generic Warning: In ", 0) == 0)
    {
      const size_t eol = s.find('\n');
      s = eol == std::string::npos ? s : s.substr(eol + 1);
      const size_t colon = s.find("): ");
      if (colon != std::string::npos && colon < s.find('\n'))
      {
        s = s.substr(colon + 3);
      }
    }
    while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
    {
      s.pop_back();
    }
    std::fprintf(stderr, "\rfragmesh: %s%s\n", kind, s.c_str());
  }
};
vtkStandardNewMacro(CliOutputWindow);

[[noreturn]] void Fail(int code, const std::string& message)
{
  std::fprintf(stderr, "fragmesh: error: %s\n", message.c_str());
  std::exit(code);
}

// ---------------------------------------------------------------------------------------
// Options. Every core option is one row of CoreFlags (see CoreFlags()).
struct Flag
{
  const char* Name;    // "--spacing"
  const char* Metavar; // "X", or nullptr for a switch
  const char* Help;
  std::function<bool(vtkFragmentMesher*, const std::string&)> Apply; // false: bad value
  std::function<std::string(vtkFragmentMesher*)> Default;
};

bool ParseDouble(const std::string& s, double& out)
{
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(out);
}

bool ParseInteger(const std::string& s, long long& out)
{
  char* end = nullptr;
  out = std::strtoll(s.c_str(), &end, 10);
  return !s.empty() && end && *end == '\0';
}

std::string Number(double v)
{
  std::ostringstream os;
  os << v;
  return os.str();
}

template <typename Set, typename Get>
Flag DoubleFlag(const char* name, const char* metavar, const char* help, Set set, Get get,
  double lo, double hi)
{
  return { name, metavar, help,
    [=](vtkFragmentMesher* m, const std::string& s) {
      double v;
      if (!ParseDouble(s, v) || v < lo || v > hi)
      {
        return false;
      }
      (m->*set)(v);
      return true;
    },
    [=](vtkFragmentMesher* m) { return Number((m->*get)()); } };
}

template <typename Set, typename Get>
Flag IntegerFlag(const char* name, const char* metavar, const char* help, Set set, Get get,
  long long lo, long long hi)
{
  return { name, metavar, help,
    [=](vtkFragmentMesher* m, const std::string& s) {
      long long v;
      if (!ParseInteger(s, v) || v < lo || v > hi)
      {
        return false;
      }
      (m->*set)(v);
      return true;
    },
    [=](vtkFragmentMesher* m) { return std::to_string((m->*get)()); } };
}

const char* const LatticeNames[] = { "none", "cubic", "hexagonal", "adaptive" };

std::vector<Flag> CoreFlags()
{
  using M = vtkFragmentMesher;
  std::vector<Flag> flags;
  flags.push_back({ "--lattice", "none|cubic|hexagonal|adaptive",
    "auxiliary lattice of Steiner points inserted before the Delaunay step",
    [](M* m, const std::string& s) {
      for (int i = 0; i < 4; ++i)
      {
        if (s == LatticeNames[i])
        {
          m->SetLattice(i);
          return true;
        }
      }
      return false;
    },
    [](M* m) { return std::string(LatticeNames[m->GetLattice()]); } });
  flags.push_back(DoubleFlag("--spacing", "X",
    "lattice spacing in model units, the floor for adaptive (0: use --relative-spacing)",
    &M::SetSpacing, &M::GetSpacing,
    0.0, 1e300));
  flags.push_back(DoubleFlag("--relative-spacing", "F",
    "lattice spacing (adaptive: floor) as a fraction of the bounding-box diagonal (0: "
    "automatic: the median input edge length; adaptive: the local edge length, floor "
    "0.002)", &M::SetRelativeSpacing,
    &M::GetRelativeSpacing, 0.0, 1.0));
  flags.push_back(DoubleFlag("--lattice-coarse", "X",
    "adaptive lattice: largest spacing (0: 0.1 x the bounding-box diagonal)",
    &M::SetLatticeCoarse,
    &M::GetLatticeCoarse, 0.0, 1e300));
  flags.push_back(DoubleFlag("--lattice-guard", "F",
    "reject lattice points closer to a face than F x the local spacing (0: 0.5)",
    &M::SetLatticeGuard, &M::GetLatticeGuard, 0.0, 1.0));
  flags.push_back({ "--no-improve", nullptr, "skip the mesh improvement",
    [](M* m, const std::string&) {
      m->ImproveOff();
      return true;
    },
    [](M* m) { return std::string(m->GetImprove() ? "improve" : "no improvement"); } });
  flags.push_back({ "--improve", nullptr, "run the mesh improvement",
    [](M* m, const std::string&) {
      m->ImproveOn();
      return true;
    },
    [](M* m) { return std::string(m->GetImprove() ? "improve" : "no improvement"); } });
  flags.push_back(DoubleFlag("--bad-min-dihedral", "DEG",
    "a tet with a smaller dihedral angle is bad", &M::SetBadMinDihedral, &M::GetBadMinDihedral,
    0.0, 180.0));
  flags.push_back(DoubleFlag("--bad-max-dihedral", "DEG",
    "a tet with a larger dihedral angle is bad", &M::SetBadMaxDihedral, &M::GetBadMaxDihedral,
    0.0, 180.0));
  flags.push_back(DoubleFlag("--improve-seconds", "S",
    "time budget of the improvement (0: no limit)", &M::SetImproveSeconds, &M::GetImproveSeconds,
    0.0, 1e300));
  flags.push_back(IntegerFlag("--improve-passes", "N", "pass budget of the improvement",
    &M::SetImprovePasses, &M::GetImprovePasses, 0, VTK_INT_MAX));
  flags.push_back(IntegerFlag("--memory-limit", "MIB", "memory limit in MiB (0: no limit)",
    &M::SetMemoryLimit, &M::GetMemoryLimit, 0, VTK_INT_MAX));
  flags.push_back(IntegerFlag("--seed", "N", "randomisation seed (the mesh is deterministic per seed)",
    &M::SetSeed, &M::GetSeed, 0, VTK_ID_MAX));
  flags.push_back(IntegerFlag("--threads", "N",
    "worker threads (0: the cores present; the mesh is the same for every N)", &M::SetThreads,
    &M::GetThreads, 0, 64));
  return flags;
}

struct Arguments
{
  std::string Input;
  std::string Output;
  std::string Format;
  std::string StatsJson;
  std::string Report;
  std::string Seeds;
  std::string Compress = "lz4";
  bool Quiet = false;
};

void PrintHelp(const std::vector<Flag>& flags, vtkFragmentMesher* defaults)
{
  std::printf(
    "usage: fragmesh [INPUT] [-o OUT.vtu] [options]\n"
    "\n"
    "Builds the constrained, region-classified tetrahedral mesh of a fragment model and writes\n"
    "OUT.vtu (tets with RegionId, MinDihedralAngle) and OUT.boundary.vtp (the constrained\n"
    "triangles with FragmentId, RegionPositive, RegionNegative, InputFaceId) beside it.\n"
    "Without INPUT it meshes the bundled model Data/%s.\n"
    "\n"
    "INPUT formats: .vtp .vtk .stl .obj .ply .vtm (VTK's readers)",
    DefaultModel);
#ifdef FRAGMESH_HAVE_VTKOFFFRAGMENTREADER
  std::printf(" .off");
#endif
#ifdef FRAGMESH_HAVE_VTKTETGENPOLYREADER
  std::printf(" .poly .smesh");
#endif
#ifdef FRAGMESH_HAVE_VTKGMSHSURFACEREADER
  std::printf(" .msh");
#endif
  std::printf("\n\noptions:\n");
  std::printf("  %-40s %s\n", "-o, --output FILE",
    "output mesh (default: ./<input name>.<format>)");
  std::printf("  %-40s %s\n", "--format vtu|msh|exo",
    "mesh format: VTK XML, Gmsh 4.1 ASCII, Exodus II (default: from -o, else vtu)");
  std::printf("  %-40s %s\n", "--seeds FILE.vtp",
    "region seed points (point data RegionId and per-region attributes)");
  std::printf("  %-40s %s\n", "--compress lz4|zlib|none",
    "compression of the .vtu/.vtp arrays, appended raw binary (default: lz4)");
  std::printf("  %-40s %s\n", "--stats-json FILE", "write the run statistics as JSON");
  std::printf("  %-40s %s\n", "--report FILE.html",
    "write a quality report: Table I row, dihedral histograms, regions, forced tets");
  std::printf("  %-40s %s\n", "-q, --quiet", "no progress, no table");
  std::printf("  %-40s %s\n", "-h, --help", "this text");
  std::printf("\nmesher options:\n");
  for (const Flag& f : flags)
  {
    std::string left = std::string(f.Name) + (f.Metavar ? std::string(" ") + f.Metavar : "");
    std::printf("  %-40s %s (default: %s)\n", left.c_str(), f.Help, f.Default(defaults).c_str());
  }
  std::printf("\nexit status: 0 ok, 1 meshing error, 2 usage or file error\n");
}

Arguments ParseArguments(int argc, char** argv, vtkFragmentMesher* mesher)
{
  const std::vector<Flag> flags = CoreFlags();
  Arguments args;
  for (int i = 1; i < argc; ++i)
  {
    std::string arg = argv[i], value;
    bool inlineValue = false;
    const size_t eq = arg.find('=');
    if (arg.rfind("--", 0) == 0 && eq != std::string::npos)
    {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inlineValue = true;
    }
    auto next = [&](const std::string& name) {
      if (inlineValue)
      {
        return value;
      }
      if (i + 1 >= argc)
      {
        Fail(ExitUsage, name + " needs a value (see fragmesh --help)");
      }
      return std::string(argv[++i]);
    };
    if (arg == "-h" || arg == "--help")
    {
      vtkNew<vtkFragmentMesher> defaults;
      PrintHelp(flags, defaults);
      std::exit(ExitOk);
    }
    else if (arg == "-o" || arg == "--output")
    {
      args.Output = next(arg);
    }
    else if (arg == "--format")
    {
      args.Format = next(arg);
      if (args.Format != "vtu" && args.Format != "msh" && args.Format != "exo")
      {
        Fail(ExitUsage, "--format must be vtu, msh or exo, not '" + args.Format + "'");
      }
    }
    else if (arg == "--compress")
    {
      args.Compress = next(arg);
      if (args.Compress != "lz4" && args.Compress != "zlib" && args.Compress != "none")
      {
        Fail(ExitUsage, "--compress must be lz4, zlib or none, not '" + args.Compress + "'");
      }
    }
    else if (arg == "--stats-json")
    {
      args.StatsJson = next(arg);
    }
    else if (arg == "--report")
    {
      args.Report = next(arg);
    }
    else if (arg == "--seeds")
    {
      args.Seeds = next(arg);
    }
    else if (arg == "-q" || arg == "--quiet")
    {
      args.Quiet = true;
    }
    else if (arg.size() > 1 && arg[0] == '-')
    {
      auto f = std::find_if(
        flags.begin(), flags.end(), [&arg](const Flag& x) { return arg == x.Name; });
      if (f == flags.end())
      {
        Fail(ExitUsage, "unknown option " + arg + " (see fragmesh --help)");
      }
      const std::string v = f->Metavar ? next(arg) : std::string();
      if (!f->Metavar && inlineValue)
      {
        Fail(ExitUsage, arg + " takes no value");
      }
      if (!f->Apply(mesher, v))
      {
        Fail(ExitUsage, "bad value '" + v + "' for " + arg + " (expected " + f->Metavar + ")");
      }
    }
    else if (args.Input.empty())
    {
      args.Input = arg;
    }
    else
    {
      Fail(ExitUsage, "more than one INPUT: '" + args.Input + "' and '" + arg + "'");
    }
  }
  return args;
}

// ---------------------------------------------------------------------------------------
// Input.
std::string Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string DefaultInput()
{
  const fs::path dir(FRAGMESH_DATA_DIR);
  if (fs::exists(dir / DefaultModel))
  {
    return (dir / DefaultModel).string();
  }
  std::vector<std::string> candidates;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
  {
    if (entry.path().extension() == ".vtp")
    {
      candidates.push_back(entry.path().string());
    }
  }
  if (candidates.empty())
  {
    Fail(ExitUsage, "no INPUT given and no bundled model in " + dir.string());
  }
  std::sort(candidates.begin(), candidates.end());
  return candidates.front();
}

// Connects the reader of `path` to the mesher: port 0 gets the model (every polydata
// block of a .vtm as its own connection), port 1 the TetGen reader's seed points.
void ConnectInput(const std::string& path, vtkFragmentMesher* mesher, CliOutputWindow* window)
{
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
  {
    Fail(ExitUsage, "cannot read " + path + ": no such file");
  }
  const std::string ext = Lower(fs::path(path).extension().string());
  vtkSmartPointer<vtkAlgorithm> reader;
  auto withFile = [&](auto r) {
    r->SetFileName(path.c_str());
    reader = r;
  };
  if (ext == ".vtp")
    withFile(vtkSmartPointer<vtkXMLPolyDataReader>::New());
  else if (ext == ".vtk")
    withFile(vtkSmartPointer<vtkPolyDataReader>::New());
  else if (ext == ".stl")
    withFile(vtkSmartPointer<vtkSTLReader>::New());
  else if (ext == ".obj")
    withFile(vtkSmartPointer<vtkOBJReader>::New());
  else if (ext == ".ply")
    withFile(vtkSmartPointer<vtkPLYReader>::New());
  else if (ext == ".vtm")
    withFile(vtkSmartPointer<vtkXMLMultiBlockDataReader>::New());
#ifdef FRAGMESH_HAVE_VTKOFFFRAGMENTREADER
  else if (ext == ".off")
    withFile(vtkSmartPointer<vtkOFFFragmentReader>::New());
#endif
#ifdef FRAGMESH_HAVE_VTKTETGENPOLYREADER
  else if (ext == ".poly" || ext == ".smesh")
    withFile(vtkSmartPointer<vtkTetGenPolyReader>::New());
#endif
#ifdef FRAGMESH_HAVE_VTKGMSHSURFACEREADER
  else if (ext == ".msh")
    withFile(vtkSmartPointer<vtkGmshSurfaceReader>::New());
#endif
  else
    Fail(ExitUsage, "cannot read " + path + ": unknown extension '" + ext + "' (see --help)");

  const int before = window->Errors;
  reader->Update();
  vtkDataObject* data = reader->GetOutputDataObject(0);
  if (window->Errors != before || !data)
  {
    Fail(ExitUsage, "cannot read " + path);
  }
  if (auto* blocks = vtkMultiBlockDataSet::SafeDownCast(data))
  {
    vtkSmartPointer<vtkDataObjectTreeIterator> it;
    it.TakeReference(blocks->NewTreeIterator());
    int connected = 0;
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
    {
      auto* poly = vtkPolyData::SafeDownCast(it->GetCurrentDataObject());
      if (!poly)
      {
        Fail(ExitUsage, "cannot mesh " + path + ": block " +
            std::to_string(it->GetCurrentFlatIndex()) + " is not vtkPolyData");
      }
      mesher->AddInputData(0, poly);
      ++connected;
    }
    if (connected == 0)
    {
      Fail(ExitUsage, "cannot mesh " + path + ": no blocks");
    }
    return;
  }
  auto* poly = vtkPolyData::SafeDownCast(data);
  if (!poly || poly->GetNumberOfPolys() == 0)
  {
    Fail(ExitUsage, "cannot mesh " + path + ": it holds no polygons");
  }
  mesher->SetInputConnection(0, reader->GetOutputPort(0));
  if (reader->GetNumberOfOutputPorts() > 1 &&
    vtkPointSet::SafeDownCast(reader->GetOutputDataObject(1)) &&
    vtkPointSet::SafeDownCast(reader->GetOutputDataObject(1))->GetNumberOfPoints() > 0)
  {
    mesher->SetInputConnection(1, reader->GetOutputPort(1));
  }
}

void ConnectSeeds(const std::string& path, vtkFragmentMesher* mesher, CliOutputWindow* window)
{
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
  {
    Fail(ExitUsage, "cannot read seed points " + path + ": no such file");
  }
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  const int before = window->Errors;
  reader->Update();
  if (window->Errors != before)
  {
    Fail(ExitUsage, "cannot read seed points " + path);
  }
  mesher->SetInputConnection(1, reader->GetOutputPort());
}

// ---------------------------------------------------------------------------------------
// Progress on stderr: a bar on a terminal, one line per stage otherwise.
struct Progress
{
  bool Tty = false;
  bool Quiet = false;
  std::string Stage;
  double LastDraw = -1.0;
  std::chrono::steady_clock::time_point Start = std::chrono::steady_clock::now();
  bool Drawn = false;

  double Elapsed() const
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - this->Start).count();
  }

  static void Callback(vtkObject* caller, unsigned long, void* self, void*)
  {
    static_cast<Progress*>(self)->Update(vtkAlgorithm::SafeDownCast(caller));
  }

  void Update(vtkAlgorithm* algorithm)
  {
    if (this->Quiet || !algorithm)
    {
      return;
    }
    const std::string stage = algorithm->GetProgressText() ? algorithm->GetProgressText() : "";
    const double fraction = algorithm->GetProgress();
    const double t = this->Elapsed();
    const bool newStage = stage != this->Stage;
    this->Stage = stage;
    if (!this->Tty)
    {
      if (newStage && !stage.empty())
      {
        std::fprintf(stderr, "fragmesh: [%7.2f s] %s\n", t, stage.c_str());
      }
      return;
    }
    if (!newStage && t - this->LastDraw < 0.1 && fraction < 1.0)
    {
      return;
    }
    this->LastDraw = t;
    const int filled = static_cast<int>(std::lround(fraction * BarWidth));
    std::fprintf(stderr, "\r[%s%s] %3d%%  %-22.22s %7.1f s", std::string(filled, '#').c_str(),
      std::string(BarWidth - filled, ' ').c_str(), static_cast<int>(fraction * 100.0),
      stage.c_str(), t);
    std::fflush(stderr);
    this->Drawn = true;
  }

  void Finish()
  {
    if (this->Drawn)
    {
      std::fprintf(stderr, "\n");
      this->Drawn = false;
    }
  }
};

// ---------------------------------------------------------------------------------------
// Output.
struct OutputPaths
{
  std::string Mesh, Boundary, Format;
};

OutputPaths ChooseOutputs(const Arguments& args, const std::string& input)
{
  OutputPaths out;
  out.Format = args.Format;
  std::string base;
  if (!args.Output.empty())
  {
    fs::path p(args.Output);
    const std::string ext = Lower(p.extension().string());
    if (ext == ".vtu" || ext == ".msh" || ext == ".exo" || ext == ".e")
    {
      if (out.Format.empty())
      {
        out.Format = ext == ".e" ? "exo" : ext.substr(1);
      }
      p.replace_extension();
    }
    base = p.string();
  }
  else
  {
    base = fs::path(input).stem().string();
  }
  if (out.Format.empty())
  {
    out.Format = "vtu";
  }
  const bool keepName = !args.Output.empty() && Lower(fs::path(args.Output).extension().string()) ==
    "." + out.Format;
  out.Mesh = keepName ? args.Output : base + "." + out.Format;
  out.Boundary = base + ".boundary.vtp";
  return out;
}

// VTK XML files as appended raw binary (no base64 pass) with the chosen compressor: the
// fastest layout VTK writes, and the one ParaView reads fastest.
void ConfigureXMLWriter(vtkXMLWriter* w, const std::string& compress)
{
  w->SetDataModeToAppended();
  w->EncodeAppendedDataOff();
  if (compress == "lz4")
  {
    w->SetCompressorTypeToLZ4();
  }
  else if (compress == "zlib")
  {
    w->SetCompressorTypeToZLib();
  }
  else
  {
    w->SetCompressorTypeToNone();
  }
}

// The files hold the mesh and its counts, never the run's timings: the same input and
// options then give the same bytes run after run (the timings go to the table and JSON).
template <typename T>
vtkSmartPointer<T> WithoutTimings(T* data)
{
  auto copy = vtkSmartPointer<T>::New();
  copy->ShallowCopy(data);
  vtkNew<vtkFieldData> fields;
  vtkFieldData* in = data->GetFieldData();
  for (int i = 0; i < in->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* a = in->GetAbstractArray(i);
    if (!a->GetName() || std::string(a->GetName()).rfind("Seconds", 0) != 0)
    {
      fields->AddArray(a);
    }
  }
  copy->SetFieldData(fields);
  return copy;
}

void WriteOutputs(const OutputPaths& out, vtkFragmentMesher* mesher, CliOutputWindow* window,
  const std::string& compress)
{
  const vtkSmartPointer<vtkUnstructuredGrid> meshCopy =
    WithoutTimings(vtkUnstructuredGrid::SafeDownCast(mesher->GetOutputDataObject(0)));
  const vtkSmartPointer<vtkPolyData> boundaryCopy =
    WithoutTimings(vtkPolyData::SafeDownCast(mesher->GetOutputDataObject(1)));
  vtkUnstructuredGrid* mesh = meshCopy;
  vtkPolyData* boundary = boundaryCopy;
  const int before = window->Errors;
  int ok = 0;
  if (out.Format == "vtu")
  {
    vtkNew<vtkXMLUnstructuredGridWriter> w;
    ConfigureXMLWriter(w, compress);
    w->SetFileName(out.Mesh.c_str());
    w->SetInputData(mesh);
    ok = w->Write();
  }
  else if (out.Format == "msh")
  {
    vtkNew<vtkGmshMeshWriter> w;
    w->SetFileName(out.Mesh.c_str());
    w->SetInputData(mesh);
    w->SetSurfaceData(boundary);
    ok = w->Write() && w->GetErrorCode() == 0;
  }
  else
  {
#ifdef FRAGMESH_HAVE_EXODUS
    // Exodus II groups elements in blocks: one block per region, id RegionId + 1.
    vtkNew<vtkUnstructuredGrid> copy;
    copy->ShallowCopy(mesh);
    auto* region = copy->GetCellData()->GetArray(fragmesh::RegionIdName);
    vtkNew<vtkIntArray> blocks;
    blocks->SetName("ElementBlockIds");
    blocks->SetNumberOfValues(copy->GetNumberOfCells());
    for (vtkIdType i = 0; i < copy->GetNumberOfCells(); ++i)
    {
      blocks->SetValue(i, static_cast<int>(region->GetComponent(i, 0)) + 1);
    }
    copy->GetCellData()->AddArray(blocks);
    vtkNew<vtkExodusIIWriter> w;
    w->SetFileName(out.Mesh.c_str());
    w->SetInputData(copy);
    w->SetBlockIdArrayName("ElementBlockIds");
    w->WriteAllTimeStepsOff();
    ok = w->Write();
#else
    Fail(ExitUsage, "this build has no Exodus II writer (VTK without IOExodus)");
#endif
  }
  if (!ok || window->Errors != before)
  {
    Fail(ExitUsage, "cannot write " + out.Mesh);
  }
  vtkNew<vtkXMLPolyDataWriter> w;
  ConfigureXMLWriter(w, compress);
  w->SetFileName(out.Boundary.c_str());
  w->SetInputData(boundary);
  if (!w->Write() || window->Errors != before)
  {
    Fail(ExitUsage, "cannot write " + out.Boundary);
  }
}

// ---------------------------------------------------------------------------------------
// Report.
double Since(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Report
{
  std::vector<std::pair<std::string, double>> Statistics; // field data, in table order
  std::map<int, std::pair<vtkIdType, double>> Regions;      // region -> tets, volume
  std::vector<long long> Histogram = std::vector<long long>(HistogramBins, 0);
  double MinAngle = 180.0;
  long long Tets = 0, Points = 0;
};

Report Summarise(vtkFragmentMesher* mesher)
{
  Report r;
  auto* mesh = vtkUnstructuredGrid::SafeDownCast(mesher->GetOutputDataObject(0));
  vtkFieldData* fd = mesh->GetFieldData();
#define FRAGMESH_READ_STAT(Name, expression, kind)                                                \
  if (vtkDataArray* a = fd->GetArray(#Name))                                                      \
  {                                                                                                \
    r.Statistics.emplace_back(#Name, a->GetTuple1(0));                                            \
  }
  FRAGMESH_STATISTICS(FRAGMESH_READ_STAT)
#undef FRAGMESH_READ_STAT
  r.Tets = mesh->GetNumberOfCells();
  r.Points = mesh->GetNumberOfPoints();
  r.Regions = fragmesh::RegionTetsAndVolumes(mesh);
  if (vtkDataArray* angle = mesh->GetCellData()->GetArray(fragmesh::MinDihedralAngleName))
  {
    for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
    {
      const double a = angle->GetComponent(c, 0);
      r.MinAngle = std::min(r.MinAngle, a);
      const int bin = std::min(HistogramBins - 1, static_cast<int>(a / HistogramBinDegrees));
      r.Histogram[std::max(0, bin)] += 1;
    }
  }
  return r;
}

void PrintReport(const Report& r)
{
  std::printf("\n%-28s %16s\n", "statistic", "value");
  std::printf("%-28s %16s\n", "----------------------------", "----------------");
  for (const auto& s : r.Statistics)
  {
    if (s.first.rfind("Seconds", 0) == 0)
    {
      std::printf("%-28s %14.3f s\n", ("time " + s.first.substr(7)).c_str(), s.second);
    }
    else if (s.first.rfind("MinDihedral", 0) == 0) // an angle statistic, degrees
    {
      std::printf("%-28s %12.3f deg\n", s.first.c_str(), s.second);
    }
    else
    {
      std::printf("%-28s %16.0f\n", s.first.c_str(), s.second);
    }
  }
  std::printf("\n%-8s %12s %20s\n", "region", "tets", "volume");
  for (const auto& reg : r.Regions)
  {
    std::printf("%-8d %12lld %20.10g\n", reg.first, reg.second.first, reg.second.second);
  }
  long long most = 1;
  for (long long c : r.Histogram)
  {
    most = std::max(most, c);
  }
  std::printf("\nmin dihedral angle (degrees), %lld tets, smallest %.2f\n", r.Tets,
    r.Tets ? r.MinAngle : 0.0);
  for (int b = 0; b < HistogramBins; ++b)
  {
    const int len = static_cast<int>(std::lround(50.0 * r.Histogram[b] / most));
    std::printf("%5.0f-%-3.0f |%-50s %lld\n", b * HistogramBinDegrees, (b + 1) * HistogramBinDegrees,
      std::string(len, '#').c_str(), r.Histogram[b]);
  }
}

std::string JsonString(const std::string& s)
{
  std::string out = "\"";
  for (char c : s)
  {
    if (c == '"' || c == '\\')
    {
      out += '\\';
      out += c;
    }
    else if (static_cast<unsigned char>(c) < 0x20)
    {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    }
    else
    {
      out += c;
    }
  }
  return out + "\"";
}

std::string JsonNumber(double v)
{
  if (!std::isfinite(v))
  {
    return "null";
  }
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

void WriteJson(const std::string& path, const std::string& body)
{
  std::ofstream f(path);
  f << body;
  f.close();
  if (!f)
  {
    Fail(ExitUsage, "cannot write " + path);
  }
}

std::string ErrorJson(const std::string& input, int status, const std::string& message)
{
  std::ostringstream os;
  os << "{\n  \"status\": \"error\",\n  \"exit_code\": " << ExitMeshing
     << ",\n  \"input\": " << JsonString(input) << ",\n  \"core_status\": " << status
     << ",\n  \"core_status_name\": " << JsonString(fm_status_name(static_cast<fm_status>(status)))
     << ",\n  \"message\": " << JsonString(message) << "\n}\n";
  return os.str();
}

std::string ReportJson(const std::string& input, const OutputPaths& out, const Report& r)
{
  std::ostringstream os;
  os << "{\n  \"status\": \"ok\",\n  \"input\": " << JsonString(input)
     << ",\n  \"mesh\": " << JsonString(out.Mesh) << ",\n  \"boundary\": "
     << JsonString(out.Boundary) << ",\n  \"format\": " << JsonString(out.Format)
     << ",\n  \"points\": " << r.Points << ",\n  \"tets\": " << r.Tets
     << ",\n  \"min_dihedral_angle\": " << JsonNumber(r.Tets ? r.MinAngle : 0.0)
     << ",\n  \"statistics\": {";
  for (size_t i = 0; i < r.Statistics.size(); ++i)
  {
    os << (i ? "," : "") << "\n    " << JsonString(r.Statistics[i].first) << ": "
       << JsonNumber(r.Statistics[i].second);
  }
  os << "\n  },\n  \"regions\": [";
  bool first = true;
  for (const auto& reg : r.Regions)
  {
    os << (first ? "" : ",") << "\n    {\"region\": " << reg.first
       << ", \"tets\": " << reg.second.first << ", \"volume\": " << JsonNumber(reg.second.second)
       << "}";
    first = false;
  }
  os << "\n  ],\n  \"min_dihedral_histogram\": {\"bin_degrees\": "
     << JsonNumber(HistogramBinDegrees) << ", \"counts\": [";
  for (int b = 0; b < HistogramBins; ++b)
  {
    os << (b ? ", " : "") << r.Histogram[b];
  }
  os << "]}\n}\n";
  return os.str();
}
} // namespace

int main(int argc, char** argv)
{
  // Messages reach stderr once, through CliOutputWindow, not also through VTK's logger.
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  vtkNew<CliOutputWindow> window;
  vtkOutputWindow::SetInstance(window);

  vtkNew<vtkFragmentMesher> mesher;
  const Arguments args = ParseArguments(argc, argv, mesher);
  std::string input = args.Input;
  if (input.empty())
  {
    input = DefaultInput();
    std::fprintf(stderr, "fragmesh: no INPUT given; meshing the bundled model %s\n", input.c_str());
  }
  const OutputPaths out = ChooseOutputs(args, input);
#ifndef FRAGMESH_HAVE_EXODUS
  if (out.Format == "exo")
  {
    Fail(ExitUsage, "this build has no Exodus II writer (VTK without IOExodus)");
  }
#endif

  const auto readStart = std::chrono::steady_clock::now();
  ConnectInput(input, mesher, window);
  if (!args.Seeds.empty())
  {
    ConnectSeeds(args.Seeds, mesher, window);
  }
  const double secondsRead = Since(readStart);

  Progress progress;
  progress.Tty = isatty(fileno(stderr)) != 0;
  progress.Quiet = args.Quiet;
  vtkNew<vtkCallbackCommand> onProgress;
  onProgress->SetCallback(&Progress::Callback);
  onProgress->SetClientData(&progress);
  mesher->AddObserver(vtkCommand::ProgressEvent, onProgress);
  mesher->Update();
  progress.Finish();

  if (mesher->GetLastStatus() != 0)
  {
    if (!args.StatsJson.empty())
    {
      WriteJson(args.StatsJson,
        ErrorJson(input, mesher->GetLastStatus(), mesher->GetLastErrorMessage()));
    }
    std::fprintf(stderr, "fragmesh: meshing %s failed (%s)\n", input.c_str(),
      fm_status_name(static_cast<fm_status>(mesher->GetLastStatus())));
    return ExitMeshing;
  }
  const auto writeStart = std::chrono::steady_clock::now();
  WriteOutputs(out, mesher, window, args.Compress);
  Report report = Summarise(mesher);
  // the whole process's input and output, beside the core's own stage timings
  report.Statistics.emplace_back("SecondsRead", secondsRead);
  report.Statistics.emplace_back("SecondsWrite", Since(writeStart));
  if (!args.Quiet)
  {
    PrintReport(report);
  }
  if (!args.StatsJson.empty())
  {
    WriteJson(args.StatsJson, ReportJson(input, out, report));
  }
  if (!args.Report.empty())
  {
    vtkNew<vtkFragmentMeshReport> html;
    html->SetTitle(fs::path(input).filename().string().c_str());
    if (!html->Write(mesher, args.Report.c_str()))
    {
      Fail(ExitUsage, "cannot write the report " + args.Report);
    }
  }
  std::error_code ec;
  std::fprintf(stderr, "fragmesh: wrote %s and %s\n", fs::absolute(out.Mesh, ec).c_str(),
    fs::absolute(out.Boundary, ec).c_str());
  return ExitOk;
}
