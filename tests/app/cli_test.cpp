// End-to-end tests of the `talus` command: bad scenes are refused with their
// message and leave nothing behind; a tiny run writes a readable run.h5 /
// run.xdmf whose frames and energies agree with the scene; an interrupted
// run leaves a closed file marked incomplete and a checkpoint, and resuming
// from it ends bit for bit where the uninterrupted run ends; inspect's
// numbers are the packing's.
#include <kernels/constants.hpp>
#include "test_paths.hpp"
#include "work_files.hpp"
#include "tests/replaced_text.hpp"
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

#include "core/voronoi_packing.hpp"
#include "io/checkpoint.hpp"
#include "io/h5_file.hpp"
#include "io/scene_parser.hpp"

#ifndef TALUS_BINARY
#error "TALUS_BINARY (the talus executable) must be defined"
#endif

namespace {

namespace fs = std::filesystem;
namespace h5 = talus::io::h5;

using talus::test::read_file;
using talus::test::replaced;
using talus::test::work_dir;
using talus::test::write_file;

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr
};

// Runs `environment talus arguments` (arguments already quoted), one host
// thread, with standard error to `errors` (a shell redirection target).
Result run_talus(const std::string& environment, const std::string& arguments, const std::string& errors) {
  const fs::path log = work_dir() / "last_output.txt";
  const std::string command = environment + " OMP_NUM_THREADS=1 '" + TALUS_BINARY + "' " + arguments + " > '" +
                              log.string() + "' 2>" + errors;
  const int status = std::system(command.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = read_file(log);
  return r;
}

// Standard output and standard error together.
Result talus(const std::string& arguments) { return run_talus("env OMP_PROC_BIND=false", arguments, "&1"); }

// Standard output alone, in a new user's environment (OMP_PROC_BIND unset,
// so Kokkos' OpenMP start-up warns).
Result talus_stdout(const std::string& arguments) { return run_talus("env -u OMP_PROC_BIND", arguments, " /dev/null"); }

// Three spheres above a frictional base; the third spins, the second moves.
// Soft contacts so that a run of a few thousand steps covers the drop.
const std::string kSpheres = R"(
[simulation]
end = "duration"
duration = 0.3
safety_factor = 0.05

# A sphere rolls on a plane for ever (no rolling resistance): a roomy domain.
[domain]
lo = [-0.1, -0.1, -0.001]
hi = [0.1, 0.1, 0.05]

[[materials]]
name = "glass"
density = 2500
normal_stiffness = 20
restitution = 0.5
friction = 0.3

[[walls]]
name = "base"
material = "glass"

[[grains]]
shape = "sphere"
radius = 0.001
position = [0, 0, 0.0015]
material = "glass"

[[grains]]
shape = "sphere"
radius = 0.001
position = [0.0005, 0, 0.0040]
velocity = [0.01, 0, 0]
material = "glass"

[[grains]]
shape = "sphere"
radius = 0.0012
position = [-0.002, 0.001, 0.003]
angular_velocity = [0, 0, 10]
material = "glass"

[output]
frame_interval = 0.05
)";

// The spheres scene with four side walls, which keep the rolling spheres in
// for a long run.
std::string with_side_walls(std::string text) {
  for (const char* wall : {"point = [0.006, 0, 0]\nnormal = [-1, 0, 0]", "point = [-0.006, 0, 0]\nnormal = [1, 0, 0]",
                           "point = [0, 0.006, 0]\nnormal = [0, -1, 0]", "point = [0, -0.006, 0]\nnormal = [0, 1, 0]"})
    text += std::string("\n[[walls]]\nmaterial = \"glass\"\n") + wall + "\n";
  return text;
}

// `talus run SCENE --out OUT` in a child process (one thread, output to
// LOG), stopped with signal `sig` once `started` exists in OUT; returns its wait
// status.
int run_until_signalled(const fs::path& scene, const fs::path& out, const fs::path& log, const std::string& started,
                        int sig, int settle_ms) {
  const pid_t child = fork();
  if (child < 0) return -1;
  if (child == 0) {
    if (!std::freopen(log.c_str(), "w", stdout) || !std::freopen(log.c_str(), "a", stderr)) _exit(99);
    setenv("OMP_NUM_THREADS", "1", 1);
    setenv("OMP_PROC_BIND", "false", 1);
    execl(TALUS_BINARY, TALUS_BINARY, "run", scene.c_str(), "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(98);
  }
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(out / started) && std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(settle_ms));
  kill(child, sig);
  int status = 0;
  waitpid(child, &status, 0);
  return status;
}

TEST(Cli, BadScenesGiveTheirMessageAndWriteNothing) {
  const std::string column = std::string(kSpheres) + R"(
[[generators]]
type = "column"
cross_section = "square"
side = 0.01
height = 0.01
cell_size = 0.002
sphero_radius = 0.0012
material = "glass"
)";
  // A grain of a named shape beside the spheres, its shape read from the file `file` names.
  const auto named = [](const std::string& shape_source, const std::string& shape_name) {
    return std::string(kSpheres) + "\n[[shapes]]\nname = \"octahedron\"\n" + shape_source +
           "\nsphero_radius = 0.0001\n\n[[grains]]\nshape = \"named\"\nshape_name = \"" + shape_name +
           "\"\nposition = [0.01, 0, 0.002]\nmaterial = \"glass\"\n";
  };
  write_file("bad_mesh.stl", "solid bad\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n");
  const std::string octahedron_vertices =
      "vertices = [[0.001, 0, 0], [-0.001, 0, 0], [0, 0.001, 0], [0, -0.001, 0], [0, 0, 0.001], [0, 0, -0.001]]";
  // Far more grains than random placement puts in a 1 cm box.
  const std::string crowded_fill = replaced(named(octahedron_vertices, "octahedron"), "[[grains]]\nshape = \"named\"",
                                            "[[generators]]\ntype = \"fill\"\nshape = \"octahedron\"\nregion = \"box\"\n"
                                            "lo = [0.02, 0.02, 0]\nhi = [0.03, 0.03, 0.01]\ncount = 1000\n"
                                            "material = \"glass\"\n\n[[grains]]\nshape = \"named\"");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {replaced(kSpheres, "friction = 0.3", "frictoin = 0.3"), "unknown key (did you mean 'friction'?)"},
      {named("file = \"no_such_mesh.stl\"", "octahedron"),
       "shapes[0].file: no mesh file \"" + (work_dir() / "no_such_mesh.stl").string() +
           "\" (the path is relative to the scene file): give the path of an STL or OBJ file"},
      {named("file = \"bad_mesh.stl\"", "octahedron"),
       "shapes[0].file: cannot read the mesh: " + (work_dir() / "bad_mesh.stl").string() +
           ":4: expected a number, got \"zero\": correct or re-export the file"},
      {named(octahedron_vertices, "octahedra"),
       "grains[3].shape_name: no shape called \"octahedra\" (did you mean \"octahedron\"?): name a [[shapes]] entry"},
      {crowded_fill, "generators[0].count: generators[0] (fill \"fill\"): placed "},
      {crowded_fill, "found no free place in 1000 random tries"},
      {replaced(kSpheres, "density = 2500", "density = \"heavy\""), "expected a number, got string"},
      {replaced(kSpheres, "restitution = 0.5", "restitution = 1.5"), "1.5 is out of range: accepted (0, 1]"},
      {replaced(kSpheres, "safety_factor = 0.05", "dt = 0.001"), "unsafe time step"},
      {column, "impossible geometry: sphero_radius 0.0012 m must be less than cell_size / 2"},
      {replaced(kSpheres, "position = [0, 0, 0.0015]", "position = [0, 0, -0.0005]"),
       "grains[0].position: the grain starts 0.0015 m inside wall \"base\""},
      // A column sunk into the base: accepted before, failing later blaming the domain.
      {replaced(column, "sphero_radius = 0.0012", "sphero_radius = 0.0002\nbase_z = -0.004"),
       "start with their core behind wall \"base\""},
      // Every input class of a number: out of range, zero, not finite.
      {replaced(kSpheres, "friction = 0.3", "friction = -0.1"), "friction: -0.1 is out of range: accepted [0, inf)"},
      {replaced(kSpheres, "restitution = 0.5", "restitution = 0.0"), "0.0 is out of range: accepted (0, 1]"},
      {replaced(kSpheres, "density = 2500", "density = 0"), "density: 0.0 kg/m^3 is out of range: accepted (0, inf)"},
      {replaced(kSpheres, "normal_stiffness = 20", "normal_stiffness = nan"), "normal_stiffness: must be a finite number"},
      {replaced(kSpheres, "normal_stiffness = 20", "normal_stiffness = inf"), "normal_stiffness: must be a finite number"},
      {replaced(kSpheres, "position = [0, 0, 0.0015]", "position = [0, nan, 0.0015]"),
       "grains[0].position: component 1 = must be a finite number"},
      {replaced(kSpheres, "name = \"base\"", "name = \"base\"\nnormal = [0, 0, 0]"),
       "walls[0].normal: the normal must be a non-zero vector"},
      {replaced(column, "sphero_radius = 0.0012", "sphero_radius = 0.0002\nremoval_fraction = 1.0"),
       "removal_fraction: 1.0 is out of range: accepted [0, 1)"},
      {replaced(replaced(column, "sphero_radius = 0.0012", "sphero_radius = 0.0002"), "cell_size = 0.002",
                "cell_size = 0.02"),
       "impossible geometry: cell_size 0.02 m must be smaller than"},
      // Walls: a cylinder without its radius, a plane's key on a cylinder, a
      // stop before the start, polyhedra outside a cylinder, a grain outside a drum.
      {replaced(kSpheres, "name = \"base\"", "name = \"base\"\ntype = \"cylinder\""),
       "walls[0].radius: missing required key 'radius'"},
      {replaced(kSpheres, "name = \"base\"", "name = \"base\"\ntype = \"cylinder\"\nradius = 0.05\nnormal = [0, 0, 1]"),
       "walls[0].normal: applies only where type is plane"},
      {replaced(kSpheres, "name = \"base\"", "name = \"base\"\nvelocity = [0.1, 0, 0]\nmotion_start = 0.2\nmotion_stop = 0.1"),
       "walls[0].motion_stop: motion_stop 0.1 s must be after motion_start 0.2 s"},
      {replaced(replaced(column, "sphero_radius = 0.0012", "sphero_radius = 0.0002"), "name = \"base\"",
                "name = \"base\"\nmaterial = \"glass\"\n[[walls]]\nname = \"pillar\"\ntype = \"cylinder\"\npoint = [0.1, 0, 0]\nradius = 0.01\ninside = false"),
       "walls[1].inside: sphero-polyhedra cannot touch the outside of a cylinder"},
      {replaced(kSpheres, "name = \"base\"",
                "name = \"base\"\nmaterial = \"glass\"\n[[walls]]\nname = \"drum\"\ntype = \"cylinder\"\npoint = [0.003, 0, 0]\nradius = 0.004"),
       "grains[2].position: the grain starts"},
      // Periodic domains: without lo and hi, an axis twice, a wall across a
      // periodic axis, a period shorter than three cells.
      {replaced(kSpheres, "lo = [-0.1, -0.1, -0.001]\nhi = [0.1, 0.1, 0.05]", "periodic = [\"x\"]"),
       "domain.periodic: needs domain.lo and domain.hi"},
      {replaced(kSpheres, "hi = [0.1, 0.1, 0.05]", "hi = [0.1, 0.1, 0.05]\nperiodic = [\"x\", \"x\"]"),
       "domain.periodic: names the axis \"x\" twice"},
      {replaced(kSpheres, "hi = [0.1, 0.1, 0.05]", "hi = [0.1, 0.1, 0.05]\nperiodic = [\"w\"]"), "domain.periodic"},
      {replaced(kSpheres, "hi = [0.1, 0.1, 0.05]", "hi = [0.1, 0.1, 0.05]\nperiodic = [\"z\"]"),
       "walls[0].normal: has a component along the periodic axis z"},
      {replaced(kSpheres, "lo = [-0.1, -0.1, -0.001]\nhi = [0.1, 0.1, 0.05]",
                "lo = [-0.003, -0.1, -0.001]\nhi = [0.003, 0.1, 0.05]\nperiodic = [\"x\"]"),
       "domain.periodic: the period along x (0.006 m) must be at least 3 x"},
      // Mesh walls: no file there, no triangles with the vertices.
      {replaced(kSpheres, "name = \"base\"", "name = \"base\"\ntype = \"mesh\"\nfile = \"floor.stl\"\nsphero_radius = 1e-5"),
       "walls[0].file: no mesh file \"" + (work_dir() / "floor.stl").string() + "\""},
      {replaced(kSpheres, "name = \"base\"",
                "name = \"base\"\ntype = \"mesh\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\nsphero_radius = 1e-5"),
       "walls[0]: a mesh wall needs exactly one of 'file' (an STL or OBJ mesh) and 'vertices' with 'triangles'"},
      {replaced(replaced(kSpheres, "hi = [0.1, 0.1, 0.05]", "hi = [0.1, 0.1, 0.05]\nperiodic = [\"x\"]"),
                "name = \"base\"",
                "name = \"base\"\ntype = \"mesh\"\nvertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]\n"
                "triangles = [[0, 1, 2]]\nsphero_radius = 1e-5"),
       "walls[0].type: a mesh wall in a periodic domain is not supported"},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const fs::path scene = write_file("bad_" + std::to_string(k) + ".toml", cases[k].first);
    const fs::path out = work_dir() / ("bad_out_" + std::to_string(k));
    const Result run = talus("run '" + scene.string() + "' --out '" + out.string() + "'");
    EXPECT_EQ(run.code, 2) << run.output;
    EXPECT_NE(run.output.find(cases[k].second), std::string::npos) << run.output;
    EXPECT_NE(run.output.find(scene.string() + ":"), std::string::npos) << "names the file: " << run.output;
    EXPECT_FALSE(fs::exists(out)) << "a bad scene wrote " << out;
    const Result inspect = talus("inspect '" + scene.string() + "'");
    EXPECT_EQ(inspect.code, 2) << inspect.output;
    EXPECT_NE(inspect.output.find(cases[k].second), std::string::npos) << inspect.output;
  }
  // A misspelt override is refused the same way.
  const fs::path scene = write_file("good.toml", kSpheres);
  const Result set = talus("run '" + scene.string() + "' --set materials.glass.frictoin=0.2 --out '" +
                           (work_dir() / "bad_set").string() + "'");
  EXPECT_EQ(set.code, 2);
  EXPECT_NE(set.output.find("--set materials.glass.frictoin=0.2"), std::string::npos) << set.output;
  EXPECT_FALSE(fs::exists(work_dir() / "bad_set"));
}

// A scene too large for the machine is refused up front with the estimate,
// not by std::bad_alloc after minutes: a column whose packing alone would
// not fit (inspect and run), and a run whose buffers would not (run).
TEST(Cli, ScenesTooLargeForMemoryAreRefusedWithTheEstimate) {
  const fs::path scene = fs::path(TALUS_SOURCE_DIR) / "configs" / "default.toml";
  const std::string tiny_cells =
      " --set generators.column.cell_size=0.00005 --set generators.column.sphero_radius=0.000005";
  const Result packing = talus("inspect '" + scene.string() + "'" + tiny_cells);
  EXPECT_EQ(packing.code, 2) << packing.output;
  EXPECT_NE(packing.output.find("generators[0] (column): about 8e+08 grains: building them needs about"),
            std::string::npos)
      << packing.output;
  const fs::path out = work_dir() / "too_large";
  const Result buffers = talus("run '" + scene.string() +
                               "' --set generators.column.cell_size=0.004 --set generators.column.sphero_radius=0.0004"
                               " --set simulation.feature_pairs_per_grain=1000000 --out '" + out.string() + "'");
  EXPECT_EQ(buffers.code, 2) << buffers.output;
  EXPECT_NE(buffers.output.find("the run needs about"), std::string::npos) << buffers.output;
  EXPECT_NE(buffers.output.find("simulation.feature_pairs_per_grain = 1000000"), std::string::npos) << buffers.output;
  EXPECT_FALSE(fs::exists(out));
}

// Command-line slips a new user makes get a message that names the fix.
TEST(Cli, CommandLineSlipsNameTheFix) {
  const Result unknown = talus("runn configs/default.toml");
  EXPECT_EQ(unknown.code, 64) << unknown.output;
  EXPECT_NE(unknown.output.find("unknown command 'runn' (did you mean 'run'?)"), std::string::npos) << unknown.output;
  const fs::path scene = write_file("slips.toml", kSpheres);
  const Result threads = talus("run '" + scene.string() + "' --threads 0 --out '" + (work_dir() / "slips").string() + "'");
  EXPECT_NE(threads.code, 0);
  EXPECT_NE(threads.output.find("a whole number of threads from 1 to 65536 is needed (got '0')"), std::string::npos)
      << threads.output;
  EXPECT_LT(threads.output.size(), 400u) << "no 300-digit range: " << threads.output;
  EXPECT_FALSE(fs::exists(work_dir() / "slips"));
  const Result directory = talus("inspect '" + work_dir().string() + "'");
  EXPECT_EQ(directory.code, 2);
  EXPECT_NE(directory.output.find("is a directory, not a scene file"), std::string::npos) << directory.output;
  const fs::path empty = write_file("empty.toml", "# nothing yet\n\n");
  const Result blank = talus("inspect '" + empty.string() + "'");
  EXPECT_EQ(blank.code, 2);
  EXPECT_NE(blank.output.find(empty.string() + ": the scene file is empty"), std::string::npos) << blank.output;
  EXPECT_EQ(blank.output.find("missing required key"), std::string::npos) << blank.output;
  // inspect --json refuses in JSON on standard output, the text on standard error.
  const fs::path bad = write_file("bad_json.toml", replaced(kSpheres, "friction = 0.3", "frictoin = 0.3"));
  const Result json = talus_stdout("inspect '" + bad.string() + "' --json");
  EXPECT_EQ(json.code, 2);
  EXPECT_EQ(json.output.rfind("{\n  \"error\": \"the scene is not valid\",\n  \"messages\": [\"", 0), 0u) << json.output;
  EXPECT_NE(json.output.find("frictoin: unknown key"), std::string::npos) << json.output;
  ASSERT_GE(json.output.size(), 4u);
  EXPECT_EQ(json.output.substr(json.output.size() - 4), "]\n}\n") << json.output;
}

// An explicit dt above the stability bound names the file, the line of the
// dt key, the key and the fix, like the parser's errors; so does an
// override.
TEST(Cli, UnsafeTimeStepNamesTheLineOfTheKey) {
  const std::string text = replaced(kSpheres, "safety_factor = 0.05", "dt = 0.001");
  const std::size_t line = static_cast<std::size_t>(std::count(text.begin(), text.begin() + text.find("dt = 0.001"), '\n')) + 1;
  const fs::path scene = write_file("unsafe_dt.toml", text);
  const Result run = talus("inspect '" + scene.string() + "'");
  EXPECT_EQ(run.code, 2) << run.output;
  EXPECT_NE(run.output.find(scene.string() + ":" + std::to_string(line) + ": simulation.dt: unsafe time step: dt = 0.001 s"),
            std::string::npos)
      << "line " << line << ": " << run.output;
  EXPECT_NE(run.output.find("lower dt to at most that or write dt = \"auto\""), std::string::npos) << run.output;
  const fs::path good = write_file("unsafe_dt_set.toml", kSpheres);
  const Result set = talus("inspect '" + good.string() + "' --set simulation.dt=0.001");
  EXPECT_EQ(set.code, 2) << set.output;
  EXPECT_NE(set.output.find("--set simulation.dt=0.001:1: simulation.dt: unsafe time step"), std::string::npos)
      << set.output;
}

// A sphere thrown at the base so fast that one contact stops it only 0.9 of
// its radius deep: an explicit dt with speed x dt beyond the remaining 0.1 r
// (yet below the 0.3 x time scale cap) is refused naming the largest dt that
// holds (core/impact_bound.hpp); the automatic dt runs to its end, its
// watchdog passing.
TEST(Cli, AnExplicitDtThatAFastImpactWouldGoThroughIsRefused) {
  const double r = 0.001, density = 2500, kn = 2000, g = 9.81, height = 0.051;
  const double mass = 4.0 / 3.0 * talus::kPi * r * r * r * density;
  const double s = std::sqrt(mass / (kn / 2));  // grain on the wall: stiffness in series
  const double speed = 0.9 * r / s, thrown = speed - std::sqrt(2 * g * height);
  const double limit = (r - 0.9 * r) / speed, cap = 0.3 * std::sqrt(mass / kn);
  ASSERT_LT(limit, cap);
  const std::string text = R"([simulation]
end = "duration"
duration = 0.002
safety_factor = 0.05

[domain]
lo = [-0.05, -0.05, -0.001]
hi = [0.05, 0.05, 0.05]

[[materials]]
name = "steel"
density = 2500
normal_stiffness = 2000
restitution = 0.5
friction = 0.3

[[walls]]
name = "base"
material = "steel"

[[grains]]
shape = "sphere"
radius = 0.001
position = [0, 0, 0.0012]
velocity = [0, 0, -)" + std::to_string(thrown) + R"(]
material = "steel"

[output]
frame_interval = 0.001
)";
  const fs::path scene = write_file("fast_impact.toml", text);
  const std::string dt = std::to_string(0.5 * (limit + cap));
  const Result refused = talus("inspect '" + scene.string() + "' --set simulation.dt=" + dt);
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("--set simulation.dt=" + dt + ":1: simulation.dt: dt = "), std::string::npos)
      << refused.output;
  EXPECT_NE(refused.output.find("would let the fastest impact carry a grain's core through a contact"),
            std::string::npos)
      << refused.output;
  const std::size_t at = refused.output.find("lower dt to at most ");
  ASSERT_NE(at, std::string::npos) << refused.output;
  EXPECT_NEAR(std::stod(refused.output.substr(at + 20)), limit, 1e-3 * limit) << refused.output;
  // The automatic dt is below the limit.
  const Result run = talus("run '" + scene.string() + "' --out '" + (work_dir() / "fast_impact_run").string() + "' --force");
  EXPECT_EQ(run.code, 0) << run.output;
}

// An output directory that cannot be made (under a regular file; under
// /proc) is named with the reason and the fix, not blamed on a full disk.
TEST(Cli, AnOutputDirectoryThatCannotBeMadeIsNamed) {
  const fs::path scene = write_file("unwritable.toml", kSpheres);
  const fs::path file = write_file("a_file", "not a directory");
  for (const fs::path& out : {file / "run", fs::path("/proc/talus_cannot_write_here")}) {
    const Result run = talus("run '" + scene.string() + "' --out '" + out.string() + "'");
    EXPECT_EQ(run.code, 1) << run.output;
    EXPECT_NE(run.output.find("cannot create the output directory " + out.string()), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("give --out a directory you can write"), std::string::npos) << run.output;
    EXPECT_EQ(run.output.find("is full"), std::string::npos) << run.output;
  }
}

// An output directory that exists but refuses files (another user's, or
// /proc) is named with the reason before anything in it is removed, even
// with --force. As root, permissions are tried as the user nobody.
TEST(Cli, AnOutputDirectoryThatCannotBeWrittenIsNamed) {
  const fs::path scene = write_file("readonly.toml", kSpheres);
  fs::permissions(scene, fs::perms::others_read, fs::perm_options::add);
  const fs::path locked = work_dir() / "locked";
  fs::create_directories(locked);
  write_file("locked/run.h5", "an earlier run's file");
  fs::permissions(locked, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
  std::string as_other = "env OMP_PROC_BIND=false";
  if (::geteuid() == 0) {
    as_other = "setpriv --reuid 65534 --regid 65534 --clear-groups env OMP_PROC_BIND=false";
  } else {
    fs::permissions(locked, fs::perms::owner_write, fs::perm_options::remove);
  }
  const bool other_can_run =
      std::system((as_other + " test -x '" + std::string(TALUS_BINARY) + "' -a -r '" + scene.string() + "'").c_str()) == 0;
  std::vector<std::pair<std::string, fs::path>> cases = {{"env OMP_PROC_BIND=false", fs::path("/proc/self")}};
  if (other_can_run) cases.emplace_back(as_other, locked);
  for (const auto& [environment, out] : cases) {
    const Result run = run_talus(environment, "run '" + scene.string() + "' --out '" + out.string() + "' --force", "&1");
    EXPECT_EQ(run.code, 1) << run.output;
    EXPECT_NE(run.output.find("cannot write in the output directory " + out.string() + " ("), std::string::npos)
        << run.output;
    EXPECT_NE(run.output.find("give --out a directory you can write"), std::string::npos) << run.output;
  }
  EXPECT_EQ(read_file(locked / "run.h5"), "an earlier run's file");
  fs::permissions(locked, fs::perms::owner_all, fs::perm_options::add);
}

// Random bytes given as the checkpoint to resume, or as the run file to
// analyse, are refused by name, and nothing is written.
TEST(Cli, RandomBytesAsACheckpointOrARunFileAreRefused) {
  std::string bytes(4096, '\0');
  std::uint32_t x = 12345;
  for (char& c : bytes) {
    x = x * 1664525u + 1013904223u;
    c = static_cast<char>(x >> 24);
  }
  const fs::path scene = write_file("random.toml", kSpheres);
  const fs::path checkpoint = write_file("random.bin", bytes);
  const fs::path out = work_dir() / "random_out";
  const Result resume = talus("run '" + scene.string() + "' --resume '" + checkpoint.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(resume.code, 2) << resume.output;
  EXPECT_NE(resume.output.find(checkpoint.string() + ": not a talus checkpoint"), std::string::npos) << resume.output;
  EXPECT_FALSE(fs::exists(out));
  const fs::path run_dir = work_dir() / "random_run";
  fs::create_directories(run_dir);
  std::ofstream(run_dir / "run.h5", std::ios::binary) << bytes;
  const Result analysed = talus("analyze '" + run_dir.string() + "'");
  EXPECT_EQ(analysed.code, 1) << analysed.output;
  EXPECT_NE(analysed.output.find("(is it an HDF5 file?)"), std::string::npos) << analysed.output;
  EXPECT_FALSE(fs::exists(run_dir / "runout.json"));
}

TEST(Cli, ExistingOutputDirectoryNeedsForce) {
  const fs::path scene = write_file("exists.toml", kSpheres);
  const fs::path out = work_dir() / "exists_out";
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "keep me";
  const Result run = talus("run '" + scene.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(run.code, 3) << run.output;
  EXPECT_NE(run.output.find("--force"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(out / "run.h5"));
  EXPECT_EQ(read_file(out / "notes.txt"), "keep me");
  // --force replaces talus' files, the analysis of the replaced run among
  // them, and nothing else.
  std::ofstream(out / "runout.json") << "{\"of\": \"the replaced run\"}";
  std::ofstream(out / "fronts.png") << "old plot";
  const Result forced = talus("run '" + scene.string() + "' --out '" + out.string() + "' --force");
  EXPECT_EQ(forced.code, 0) << forced.output;
  EXPECT_TRUE(fs::exists(out / "run.h5"));
  EXPECT_FALSE(fs::exists(out / "runout.json"));
  EXPECT_FALSE(fs::exists(out / "fronts.png"));
  EXPECT_EQ(read_file(out / "notes.txt"), "keep me");
}

std::vector<double> dataset(const fs::path& file, const std::string& path, std::vector<hsize_t>* dims = nullptr) {
  auto f = h5::open_file(file.string(), false);
  return h5::read_dataset<double>(f.id(), path, dims);
}

TEST(Cli, TinyRunWritesFramesEnergiesAndTheResolvedScene) {
  const fs::path scene = write_file("tiny.toml", kSpheres);
  const fs::path out = work_dir() / "tiny_out";
  const Result run = talus("run '" + scene.string() + "' --set materials.glass.friction=0.25 --set "
                           "output.frame_interval=0.1 --out '" + out.string() + "' --threads 1");
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("grains     3"), std::string::npos) << run.output;
  const fs::path h5_path = out / "run.h5";
  ASSERT_TRUE(fs::exists(h5_path));
  EXPECT_FALSE(fs::exists(out / "run.h5.part"));
  EXPECT_TRUE(fs::exists(out / "run.xdmf"));
  EXPECT_TRUE(fs::exists(out / "checkpoint.bin"));

  // The override is in the resolved scene, both beside the file and inside it.
  const std::string resolved = read_file(out / "scene.resolved.toml");
  EXPECT_NE(resolved.find("friction = 0.25"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("frame_interval = 0.1"), std::string::npos) << resolved;
  auto file = h5::open_file(h5_path.string(), false);
  EXPECT_EQ(h5::read_string_attribute(file.id(), "scene"), resolved);
  EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 1);
  const double dt = h5::read_double_attribute(file.id(), "dt");

  // Frames at 0, 0.1, 0.2, 0.3 s (whole steps of dt).
  std::vector<hsize_t> dims;
  const auto time = dataset(h5_path, "frames/time");
  const auto position = dataset(h5_path, "frames/position", &dims);
  ASSERT_EQ(time.size(), 4u);
  EXPECT_EQ(dims, (std::vector<hsize_t>{4, 3, 3}));
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(time[k], 0.1 * static_cast<double>(k), dt);
  // Frame 0 is the scene's initial state; the spheres fall and settle on the base.
  EXPECT_EQ(position[2], 0.0015);
  EXPECT_EQ(position[3 + 0], 0.0005);
  for (std::size_t i = 0; i < 3; ++i) {
    const double z = position[(3 * 3 + i) * 3 + 2];
    EXPECT_LT(z, position[i * 3 + 2] + 1e-12) << "grain " << i;
    EXPECT_GT(z, 0.0) << "grain " << i << " went through the base";
  }
  const auto radius = dataset(h5_path, "grains/bounding_radius");
  EXPECT_EQ(radius, (std::vector<double>{0.001, 0.001, 0.0012}));

  // Energies: at t = 0 the kinetic energy is the scene's (grain 1 moving at 1 cm/s,
  // grain 2 spinning at 10 rad/s), and the potential is m g z summed.
  const double pi = talus::kPi;
  const double m1 = 2500 * 4.0 / 3.0 * pi * 1e-9, m2 = 2500 * 4.0 / 3.0 * pi * std::pow(0.0012, 3);
  const auto kinetic = dataset(h5_path, "series/kinetic_translational");
  const auto spin = dataset(h5_path, "series/kinetic_rotational");
  const auto potential = dataset(h5_path, "series/potential_gravitational");
  ASSERT_GT(kinetic.size(), 10u);
  EXPECT_NEAR(kinetic[0], 0.5 * m1 * 1e-4, 1e-12 * m1);
  EXPECT_NEAR(spin[0], 0.5 * 0.4 * m2 * 0.0012 * 0.0012 * 100.0, 1e-9 * m2);
  EXPECT_NEAR(potential[0], 9.81 * (m1 * 0.0015 + m1 * 0.0040 + m2 * 0.003), 1e-12);
  // The balance closes: mechanical energy lost = energy dissipated (to the
  // accuracy of the explicit step), at every sample.
  const auto elastic = dataset(h5_path, "series/elastic");
  const auto damping = dataset(h5_path, "series/dissipated_damping");
  const auto friction = dataset(h5_path, "series/dissipated_friction");
  const double total0 = kinetic[0] + spin[0] + potential[0] + elastic[0];
  for (std::size_t k = 0; k < kinetic.size(); ++k) {
    const double total = kinetic[k] + spin[k] + potential[k] + elastic[k] + damping[k] + friction[k];
    EXPECT_NEAR(total, total0, 0.02 * total0) << "sample " << k;
  }
  EXPECT_GT(damping.back(), 0.0);

  const std::string xdmf = read_file(out / "run.xdmf");
  EXPECT_NE(xdmf.find("<Grid Name=\"frame_3\""), std::string::npos);
  EXPECT_NE(xdmf.find("run.h5:/grains/bounding_radius"), std::string::npos);
}

std::vector<std::int64_t> h5_integers(const fs::path& file, const std::string& path) {
  auto f = h5::open_file(file.string(), false);
  return h5::read_dataset<std::int64_t>(f.id(), path);
}

// Final state of every frame of a run, flattened.
std::vector<double> all_frames(const fs::path& h5_path) {
  std::vector<double> out;
  for (const char* field : {"frames/position", "frames/quaternion", "frames/velocity", "frames/angular_velocity"}) {
    const auto data = dataset(h5_path, field);
    out.insert(out.end(), data.begin(), data.end());
  }
  return out;
}

// The example of [[shapes]] and the fill: octahedra read from an STL mesh,
// filled into a box, at rest, falling freely until the first lands: the
// kinetic energy is M (g t)^2 / 2 with no contact, each grain's volume that of
// the rounded regular octahedron (Steiner's formula), and the resolved scene
// states the mesh's vertices, not its file.
TEST(Cli, OctahedraExampleFillsMeshGrainsThatFall) {
  const fs::path scene = fs::path(TALUS_SOURCE_DIR) / "configs" / "examples" / "octahedra_box.toml";
  const Result inspect = talus("inspect '" + scene.string() + "'");
  ASSERT_EQ(inspect.code, 0) << inspect.output;
  EXPECT_NE(inspect.output.find("grains     40"), std::string::npos) << inspect.output;
  const fs::path out = work_dir() / "octahedra_out";
  const Result run = talus("run '" + scene.string() + "' --set simulation.duration=0.02 --set output.frame_interval=0.001 "
                           "--out '" + out.string() + "' --threads 1");
  ASSERT_EQ(run.code, 0) << run.output;
  const fs::path h5_path = out / "run.h5";
  const std::string resolved = read_file(out / "scene.resolved.toml");
  EXPECT_EQ(resolved.find("octahedron.stl"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("vertices = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]"), std::string::npos) << resolved;

  const double pi = talus::kPi, c = 0.002, r = 0.0003, a = std::sqrt(2.0) * c;
  const double volume = std::sqrt(2.0) / 3.0 * a * a * a + 2.0 * std::sqrt(3.0) * a * a * r +
                        6.0 * a * (pi - std::acos(-1.0 / 3.0)) * r * r + 4.0 / 3.0 * pi * r * r * r;
  const auto volumes = dataset(h5_path, "grains/volume");
  ASSERT_EQ(volumes.size(), 40u);
  for (const double v : volumes) EXPECT_NEAR(v, volume, 1e-12 * volume);
  EXPECT_EQ(h5_integers(h5_path, "grains/generator"), std::vector<std::int64_t>(40, 0));
  const double mass = 2500.0 * 40 * volume;

  // The lowest grain's lowest point, and when it reaches the base falling freely.
  const auto position = dataset(h5_path, "frames/position");
  const auto velocity = dataset(h5_path, "frames/velocity");
  for (std::size_t k = 0; k < 40 * 3; ++k) EXPECT_EQ(velocity[k], 0.0) << "at rest at the start";
  double lowest = 1.0;
  for (std::size_t i = 0; i < 40; ++i) lowest = std::min(lowest, position[3 * i + 2] - (c + r));
  ASSERT_GE(lowest, 0.0);
  const double landing = std::sqrt(2.0 * lowest / 9.81);
  const auto time = dataset(h5_path, "series/time");
  const auto kinetic = dataset(h5_path, "series/kinetic_translational");
  const auto pairs = h5_integers(h5_path, "series/pair_contacts");
  const auto walls = h5_integers(h5_path, "series/wall_contacts");
  std::size_t free_samples = 0;
  for (std::size_t k = 0; k < time.size() && time[k] < landing; ++k, ++free_samples) {
    EXPECT_NEAR(kinetic[k], 0.5 * mass * std::pow(9.81 * time[k], 2), 1e-9 * mass) << "t = " << time[k];
    EXPECT_EQ(pairs[k], 0);
    EXPECT_EQ(walls[k], 0);
  }
  EXPECT_GT(free_samples, 5u);
  EXPECT_GT(walls.back(), 0) << "grains reach the base within 0.02 s";
}

TEST(Cli, InterruptedRunIsMarkedIncompleteAndResumesBitForBit) {
  // Long enough (about 2.2e5 steps, seconds of wall time) that the interruption comes mid-run.
  // Side walls keep the rolling spheres in.
  std::string text = replaced(kSpheres, "duration = 0.3", "duration = 8.0");
  text = with_side_walls(text);
  const fs::path scene = write_file("resume.toml", text);
  const fs::path whole = work_dir() / "whole_out", parted = work_dir() / "parted_out";

  const Result full = talus("run '" + scene.string() + "' --out '" + whole.string() + "'");
  ASSERT_EQ(full.code, 0) << full.output;

  // The same run, stopped with SIGTERM once it is under way.
  const int status = run_until_signalled(scene, parted, work_dir() / "parted_log.txt", "run.h5.part", SIGTERM, 300);
  const std::string log = read_file(work_dir() / "parted_log.txt");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  ASSERT_EQ(WEXITSTATUS(status), 130) << "the run ended before the interruption; " << log;

  // A valid, closed file marked incomplete, and a checkpoint.
  {
    auto file = h5::open_file((parted / "run.h5").string(), false);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 0);
    EXPECT_NE(h5::read_string_attribute(file.id(), "end_reason").find("interrupted"), std::string::npos);
    EXPECT_GE(h5::read_int_attribute(file.id(), "frame_count"), 2);
  }
  EXPECT_FALSE(fs::exists(parted / "run.h5.part"));
  ASSERT_TRUE(fs::exists(parted / "checkpoint.bin"));

  const std::int64_t stopped_at = talus::io::read_checkpoint((parted / "checkpoint.bin").string()).integer("step");
  const Result resumed = talus("run '" + scene.string() + "' --resume '" + (parted / "checkpoint.bin").string() + "'");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resumed at step " + std::to_string(stopped_at)), std::string::npos)
      << resumed.output;
  {
    auto file = h5::open_file((parted / "run.h5").string(), false);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 1);
  }
  // The run goes on in the same run.h5 with the whole run's frame grid.
  // Frames up to the interruption are the whole run's bit for bit; after
  // it the run had one more list rebuild (at the SIGTERM step), which the
  // bitwise guarantee does not cover (io/README.md): compare to round-off.
  const auto steps_a = h5_integers(whole / "run.h5", "frames/step"), steps_b = h5_integers(parted / "run.h5", "frames/step");
  ASSERT_EQ(steps_a, steps_b);
  const auto a = all_frames(whole / "run.h5"), b = all_frames(parted / "run.h5");
  ASSERT_EQ(a.size(), b.size());
  std::size_t before = 0;
  while (before < steps_a.size() && steps_a[before] <= stopped_at) ++before;
  std::vector<hsize_t> dims;
  const auto pa = dataset(whole / "run.h5", "frames/position", &dims);
  const auto pb = dataset(parted / "run.h5", "frames/position");
  EXPECT_EQ(std::memcmp(pa.data(), pb.data(), before * 3 * dims[1] * sizeof(double)), 0);
  for (std::size_t k = 0; k < pa.size(); ++k) EXPECT_NEAR(pa[k], pb[k], 1e-9) << k;

  // A checkpoint is refused for another scene.
  const fs::path other = write_file("other.toml", replaced(text, "friction = 0.3", "friction = 0.35"));
  const Result wrong = talus("run '" + other.string() + "' --resume '" + (parted / "checkpoint.bin").string() +
                             "' --out '" + (work_dir() / "wrong_out").string() + "'");
  EXPECT_NE(wrong.code, 0);
  EXPECT_NE(wrong.output.find("another scene"), std::string::npos) << wrong.output;
}

// Two cubes and a tetrahedron on a frictional base: the upper cube lands
// spinning on the lower one, the tetrahedron slides into it (grain-grain
// and wall friction, history carried across the checkpoint).
const std::string kPolyhedra = R"(
[simulation]
duration = 0.04
[[materials]]
name = "m"
density = 2650
normal_stiffness = 1e3
restitution = 0.3
friction = 0.4
[[walls]]
material = "m"
[[grains]]
shape = "box"
size = [0.004, 0.004, 0.004]
sphero_radius = 0.0004
position = [0, 0, 0.0023]
velocity = [0.02, 0, 0]
material = "m"
[[grains]]
shape = "box"
size = [0.003, 0.003, 0.003]
sphero_radius = 0.0003
position = [0.001, 0.0005, 0.0062]
velocity = [-0.03, 0.01, 0]
angular_velocity = [0, 0, 3]
material = "m"
[[grains]]
shape = "polyhedron"
vertices = [[0, 0, 0], [0.003, 0, 0], [0, 0.003, 0], [0, 0, 0.003]]
sphero_radius = 0.0003
position = [0.0045, 0, 0.001]
velocity = [-0.05, 0, 0]
material = "m"
[output]
frame_interval = 0.004
checkpoint_interval = 0.02
fields = ["position", "quaternion", "velocity", "angular_velocity", "contact_forces"]
)";

struct ResumeCase {
  std::string name;
  std::string scene;
  double half;  // s: the checkpoint interval, half the duration
  std::string history_block;  // a contact history block the checkpoint must hold (non-empty)
};

// A run of N steps with checkpoints every N/2, against the same run stopped
// at N/2 (--stop-at) and resumed from that checkpoint: in place (run.h5
// goes on) and into a new directory. Bit for bit: every frame (positions,
// quaternions, velocities, angular velocities), every series sample (the
// energies), and the final checkpoint (the whole engine state).
void check_periodic_resume(const ResumeCase& c) {
  const fs::path scene = write_file(c.name + ".toml", c.scene);
  const fs::path whole = work_dir() / (c.name + "_whole"), parted = work_dir() / (c.name + "_parted"),
                 other = work_dir() / (c.name + "_other");
  const Result full = talus("run '" + scene.string() + "' --out '" + whole.string() + "'");
  ASSERT_EQ(full.code, 0) << full.output;

  const Result stop = talus("run '" + scene.string() + "' --out '" + parted.string() + "' --stop-at " +
                            std::to_string(c.half));
  ASSERT_EQ(stop.code, 75) << stop.output;
  EXPECT_NE(stop.output.find("resume     talus run"), std::string::npos) << stop.output;
  {
    auto file = h5::open_file((parted / "run.h5").string(), false);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 0);
    EXPECT_NE(h5::read_string_attribute(file.id(), "end_reason").find("--stop-at"), std::string::npos);
  }
  const fs::path half_checkpoint = work_dir() / (c.name + "_half.bin");
  fs::copy_file(parted / "checkpoint.bin", half_checkpoint, fs::copy_options::overwrite_existing);
  const talus::io::Checkpoint ckp = talus::io::read_checkpoint(half_checkpoint.string());
  const std::int64_t half_step = ckp.integer("step");
  const double dt = ckp.real("dt");
  EXPECT_EQ(half_step, std::llround(c.half / dt));
  EXPECT_FALSE(ckp.integers("engine." + c.history_block).empty()) << "no contact history at the checkpoint";

  const Result resumed = talus("run '" + scene.string() + "' --resume '" + (parted / "checkpoint.bin").string() + "'");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  // Started at the checkpoint's step: nothing before it is simulated again.
  EXPECT_NE(resumed.output.find("resumed at step " + std::to_string(half_step) + " "), std::string::npos)
      << resumed.output;
  {
    auto file = h5::open_file((parted / "run.h5").string(), false);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 1);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "resume_count"), 1);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "resumed_at_step"), half_step);
  }
  EXPECT_FALSE(fs::exists(parted / "run.h5.part"));
  const auto a = all_frames(whole / "run.h5"), b = all_frames(parted / "run.h5");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << "frames differ after the resume";
  EXPECT_EQ(h5_integers(whole / "run.h5", "frames/step"), h5_integers(parted / "run.h5", "frames/step"));
  for (const char* series : {"series/kinetic_translational", "series/kinetic_rotational",
                             "series/potential_gravitational", "series/elastic", "series/dissipated_damping",
                             "series/dissipated_friction"}) {
    const auto sa = dataset(whole / "run.h5", series), sb = dataset(parted / "run.h5", series);
    ASSERT_EQ(sa.size(), sb.size()) << series;
    EXPECT_EQ(std::memcmp(sa.data(), sb.data(), sa.size() * sizeof(double)), 0) << series;
  }
  EXPECT_EQ(read_file(whole / "checkpoint.bin"), read_file(parted / "checkpoint.bin"))
      << "the final engine state differs";
  if (c.scene.find("contact_forces") != std::string::npos) {
    // The per-frame contact records go on too (truncated at the checkpoint, then appended).
    EXPECT_EQ(h5_integers(whole / "run.h5", "contacts/frame_offset"),
              h5_integers(parted / "run.h5", "contacts/frame_offset"));
    EXPECT_EQ(h5_integers(whole / "run.h5", "contacts/pairs"), h5_integers(parted / "run.h5", "contacts/pairs"));
    const auto fa = dataset(whole / "run.h5", "contacts/force"), fb = dataset(parted / "run.h5", "contacts/force");
    ASSERT_EQ(fa.size(), fb.size());
    EXPECT_FALSE(fa.empty());
    EXPECT_EQ(std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(double)), 0);
  }

  // Into a new directory: a run.h5 of the frames after the checkpoint, the
  // last one the whole run's.
  const Result elsewhere = talus("run '" + scene.string() + "' --resume '" + half_checkpoint.string() + "' --out '" +
                                 other.string() + "'");
  ASSERT_EQ(elsewhere.code, 0) << elsewhere.output;
  const auto steps = h5_integers(other / "run.h5", "frames/step");
  const auto series_steps = h5_integers(other / "run.h5", "series/step");
  ASSERT_FALSE(steps.empty());
  EXPECT_GT(steps.front(), half_step);
  EXPECT_GT(series_steps.front(), half_step);
  EXPECT_EQ(steps.back(), h5_integers(whole / "run.h5", "frames/step").back());
  EXPECT_EQ(read_file(whole / "checkpoint.bin"), read_file(other / "checkpoint.bin"));
  for (const char* field : {"frames/position", "frames/quaternion", "frames/velocity", "frames/angular_velocity"}) {
    std::vector<hsize_t> dims;
    const auto wa = dataset(whole / "run.h5", field, &dims), oa = dataset(other / "run.h5", field);
    const std::size_t row = wa.size() / dims[0];
    ASSERT_GE(oa.size(), row);
    EXPECT_EQ(std::memcmp(wa.data() + wa.size() - row, oa.data() + oa.size() - row, row * sizeof(double)), 0) << field;
  }
  {
    auto file = h5::open_file((other / "run.h5").string(), false);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "resumed_at_step"), half_step);
  }

  // Another thread count of the host backend continues it bit for bit: the
  // second half on 2 threads ends in the engine state of the whole run on 1.
  const fs::path threads_dir = work_dir() / (c.name + "_threads");
  const Result threads = talus("run '" + scene.string() + "' --threads 2 --resume '" + half_checkpoint.string() +
                               "' --out '" + threads_dir.string() + "'");
  ASSERT_EQ(threads.code, 0) << threads.output;
  {
    const talus::io::Checkpoint end_whole = talus::io::read_checkpoint((whole / "checkpoint.bin").string());
    const talus::io::Checkpoint end_threads = talus::io::read_checkpoint((threads_dir / "checkpoint.bin").string());
    EXPECT_EQ(end_threads.integer("threads"), 2);
    int blocks = 0;
    for (const std::string& name : end_whole.names()) {
      if (name.rfind("engine.", 0) != 0) continue;
      ++blocks;
      if (end_whole.is_doubles(name))
        EXPECT_EQ(end_whole.doubles(name), end_threads.doubles(name)) << name;
      else
        EXPECT_EQ(end_whole.integers(name), end_threads.integers(name)) << name;
    }
    EXPECT_GT(blocks, 3);
  }
  // Refused, naming the file and what differs: another scene.
  const fs::path changed = write_file(c.name + "_changed.toml", replaced(c.scene, "restitution = ", "restitution = 0.9 #"));
  const Result scene_differs = talus("run '" + changed.string() + "' --resume '" + half_checkpoint.string() +
                                     "' --out '" + (work_dir() / (c.name + "_changed")).string() + "'");
  EXPECT_NE(scene_differs.code, 0);
  EXPECT_NE(scene_differs.output.find("another scene (resolved scene line"), std::string::npos)
      << scene_differs.output;
  EXPECT_NE(scene_differs.output.find("restitution"), std::string::npos) << scene_differs.output;

  // Output settings do not change the steps: resumed into a new directory
  // with other frame and checkpoint intervals, the run ends in the same
  // engine state, bit for bit.
  const fs::path output_dir = work_dir() / (c.name + "_output");
  const Result output_changed =
      talus("run '" + scene.string() + "' --resume '" + half_checkpoint.string() + "' --set output.frame_interval=" +
            std::to_string(c.half / 2) + " --set output.checkpoint_interval=0 --out '" + output_dir.string() + "'");
  ASSERT_EQ(output_changed.code, 0) << output_changed.output;
  const talus::io::Checkpoint end_whole = talus::io::read_checkpoint((whole / "checkpoint.bin").string());
  const talus::io::Checkpoint end_changed = talus::io::read_checkpoint((output_dir / "checkpoint.bin").string());
  int engine_blocks = 0;
  for (const std::string& name : end_whole.names()) {
    if (name.rfind("engine.", 0) != 0) continue;
    ++engine_blocks;
    if (end_whole.is_doubles(name))
      EXPECT_EQ(end_whole.doubles(name), end_changed.doubles(name)) << name;
    else
      EXPECT_EQ(end_whole.integers(name), end_changed.integers(name)) << name;
  }
  EXPECT_GT(engine_blocks, 3);
}

TEST(Cli, PolyhedralRunResumesFromAPeriodicCheckpointBitForBit) {
  check_periodic_resume({"resume_poly", kPolyhedra, 0.02, "contacts.feature_key"});
}

// Four spheres on the base held by side walls, a fifth in their pocket,
// landing with a spin: four pair springs and the wall springs are loaded at
// the checkpoint.
const std::string kSpherePyramid = R"([simulation]
end = "duration"
duration = 0.2
safety_factor = 0.05
[domain]
lo = [-0.01, -0.01, -0.001]
hi = [0.01, 0.01, 0.02]
[[materials]]
name = "glass"
density = 2500
normal_stiffness = 20
restitution = 0.5
friction = 0.3
[[walls]]
name = "base"
material = "glass"
[[walls]]
material = "glass"
point = [0.002, 0, 0]
normal = [-1, 0, 0]
[[walls]]
material = "glass"
point = [-0.002, 0, 0]
normal = [1, 0, 0]
[[walls]]
material = "glass"
point = [0, 0.002, 0]
normal = [0, -1, 0]
[[walls]]
material = "glass"
point = [0, -0.002, 0]
normal = [0, 1, 0]
[[grains]]
shape = "sphere"
radius = 0.001
position = [0.001, 0.001, 0.001]
material = "glass"
[[grains]]
shape = "sphere"
radius = 0.001
position = [-0.001, 0.001, 0.001]
material = "glass"
[[grains]]
shape = "sphere"
radius = 0.001
position = [0.001, -0.001, 0.001]
material = "glass"
[[grains]]
shape = "sphere"
radius = 0.001
position = [-0.001, -0.001, 0.001]
material = "glass"
[[grains]]
shape = "sphere"
radius = 0.001
position = [0.0001, 0.00005, 0.0025]
velocity = [0.01, 0, 0]
angular_velocity = [0, 0, 20]
material = "glass"
[output]
frame_interval = 0.05
checkpoint_interval = 0.1
)";

TEST(Cli, SphereRunResumesFromAPeriodicCheckpointBitForBit) {
  check_periodic_resume({"resume_spheres", kSpherePyramid, 0.1, "contacts.pair_key"});
}

// The pyramid's base turning slowly about a horizontal axis from t = 0.05 s
// and one side wall closing in: the walls' poses come from the step count
// the checkpoint carries, and their poses (frames) and loads (series) go on
// bit for bit across the resume.
TEST(Cli, ARunWithMovingWallsResumesBitForBit) {
  std::string scene = replaced(kSpherePyramid, "name = \"base\"\n",
                               "name = \"base\"\nangular_velocity = [0.5, 0, 0]\nmotion_start = 0.05\n");
  scene = replaced(scene, "point = [0.002, 0, 0]\n", "point = [0.002, 0, 0]\nvelocity = [-0.001, 0, 0]\n");
  check_periodic_resume({"resume_moving", scene, 0.1, "contacts.pair_key"});
  for (const char* d : {"frames/wall_pose", "series/wall_load"}) {
    const auto a = dataset(work_dir() / "resume_moving_whole" / "run.h5", d),
               b = dataset(work_dir() / "resume_moving_parted" / "run.h5", d);
    ASSERT_EQ(a.size(), b.size()) << d;
    EXPECT_FALSE(a.empty()) << d;
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << d;
  }
  // The base carries the pyramid: at the last sample ([sample][wall][6]),
  // the base (wall 0) is pushed down.
  const auto load = dataset(work_dir() / "resume_moving_whole" / "run.h5", "series/wall_load");
  ASSERT_GE(load.size(), 30u);
  EXPECT_LT(load[load.size() - 30 + 2], 0.0);
}

// The lifted square tube (configs/examples/lifted_square_tube.toml): a mesh
// tube still around the column, then lifted at 0.5 m/s. Run until the rim
// has risen 2.5 cm through the lowest layers, the release is stable (exit 0,
// no instability), the tube's pose is in the frames and its rim is where
// its schedule puts it. And the same tube still but 4.2 mm off the base (its
// rim beside the lowest grains, whose edges pass above the rim inside the
// tube without touching it) starts with no contact: a grain edge on the far
// side of a mesh edge's line from its centre, off the sheet, is no contact.
TEST(Cli, ASquareTubeLiftedOffAColumnReleasesItStably) {
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/configs/examples/lifted_square_tube.toml";
  const fs::path lifted = work_dir() / "lifted_tube", raised = work_dir() / "raised_tube";
  const auto run = talus("run '" + scene + "' --set simulation.max_duration=0.07 --set output.frame_interval=0.01 --out '" +
                         lifted.string() + "' --force");
  ASSERT_EQ(run.code, 0) << run.output;
  const auto pose = dataset(lifted / "run.h5", "frames/wall_pose");  // [frame][wall][x y z nx ny nz]
  const auto time = dataset(lifted / "run.h5", "frames/time");
  ASSERT_EQ(pose.size(), time.size() * 2 * 6);
  const std::size_t last = time.size() - 1;
  EXPECT_NEAR(pose[(last * 2 + 1) * 6 + 2], 0.5 * (time[last] - 0.02), 1e-12);  // the tube, wall 1
  const auto still = talus("run '" + scene + "' --set 'walls.tube.velocity=[0,0,0]' --set 'walls.tube.point=[0,0,0.0042]' "
                           "--set simulation.max_duration=0.005 --out '" + raised.string() + "' --force");
  EXPECT_EQ(still.code, 0) << still.output;
  const auto overlap = dataset(raised / "run.h5", "series/max_overlap");
  ASSERT_FALSE(overlap.empty());
  EXPECT_LT(*std::max_element(overlap.begin(), overlap.end()), 0.5 * 0.0008333);
}

// The lifted circular tube (configs/examples/lifted_tube.toml): an open
// cylinder around the column, still for 0.02 s, then lifted at 0.5 m/s, run
// to rest. While still it holds the column (every centre inside its radius);
// its pose follows the schedule; the column comes to rest (the rest rule,
// well before the 2 s limit) spread beyond twice the tube's radius.
TEST(Cli, ACircularTubeLiftedOffAColumnReleasesItToRest) {
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/configs/examples/lifted_tube.toml";
  const fs::path out = work_dir() / "lifted_circle";
  const auto run = talus("run '" + scene + "' --out '" + out.string() + "' --force");
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("rest: kinetic energy below"), std::string::npos) << run.output;
  const double radius = 0.02820947917738782;
  const auto time = dataset(out / "run.h5", "frames/time");
  const auto pose = dataset(out / "run.h5", "frames/wall_pose");  // [frame][wall][x y z nx ny nz]
  const auto position = dataset(out / "run.h5", "frames/position");  // [frame][grain][3]
  ASSERT_GE(time.size(), 3u);
  ASSERT_EQ(pose.size(), time.size() * 2 * 6);
  const std::size_t grains = position.size() / (3 * time.size());
  ASSERT_GT(grains, 100u);
  EXPECT_LT(time.back(), 1.5);
  auto widest = [&](std::size_t frame) {
    double r = 0;
    for (std::size_t g = 0; g < grains; ++g) {
      const double* x = &position[(frame * grains + g) * 3];
      r = std::max(r, std::hypot(x[0], x[1]));
    }
    return r;
  };
  for (std::size_t f = 0; f < time.size(); ++f) {
    EXPECT_NEAR(pose[(f * 2 + 1) * 6 + 2], 0.5 * std::max(0.0, time[f] - 0.02), 1e-12) << "frame " << f;
    if (time[f] < 0.025) {
      EXPECT_LT(widest(f), radius) << "frame " << f << ": the tube, risen 2.5 mm at most, holds the column";
    }
  }
  EXPECT_GT(widest(time.size() - 1), 2 * radius);
}

// A checkpoint written before a scene key existed (its recorded scene lacks
// the line) resumes: the key's default keeps the old behaviour, so the
// recorded scene is compared as this talus writes it. The resumed run ends
// bit for bit where the whole run does.
TEST(Cli, ACheckpointOlderThanAKeyStillResumes) {
  const fs::path scene = write_file("older_key.toml", kSpherePyramid);
  const fs::path whole = work_dir() / "older_whole", parted = work_dir() / "older_parted";
  ASSERT_EQ(talus("run '" + scene.string() + "' --out '" + whole.string() + "'").code, 0);
  ASSERT_EQ(talus("run '" + scene.string() + "' --out '" + parted.string() + "' --stop-at 0.1").code, 75);
  const fs::path checkpoint = parted / "checkpoint.bin";
  talus::io::Checkpoint ckp = talus::io::read_checkpoint(checkpoint.string());
  std::string recorded = ckp.text("scene");
  for (const std::string key : {"dt_mass = ", "energy_bookkeeping = "}) {
    const std::size_t at = recorded.find("\n" + key);
    ASSERT_NE(at, std::string::npos) << key << "\n" << recorded;
    recorded.erase(at, recorded.find('\n', at + 1) - at);
  }
  ckp.put("scene", recorded);
  talus::io::write_checkpoint(checkpoint.string(), ckp);
  const Result resumed = talus("run '" + scene.string() + "' --resume '" + checkpoint.string() + "'");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(read_file(whole / "checkpoint.bin"), read_file(parted / "checkpoint.bin"));
  // A recorded scene that differs in a key the steps depend on is still refused.
  ckp.put("scene", replaced(recorded, "friction = 0.3\n", "friction = 0.4\n"));
  talus::io::write_checkpoint(checkpoint.string(), ckp);
  const Result refused = talus("run '" + scene.string() + "' --resume '" + checkpoint.string() + "'");
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("the checkpoint was written for another scene"), std::string::npos) << refused.output;
}

// A chute periodic in x and y (gravity tilted along x, a base plane): the
// spheres slide and roll through the boundaries and touch across them, and
// the run resumes bit for bit (the grains' images are in the checkpoint);
// likewise the polyhedra scene made periodic, pushed towards x = lo.
double periods_crossed(const fs::path& checkpoint) {
  const talus::io::Checkpoint c = talus::io::read_checkpoint(checkpoint.string());
  double n = 0;
  for (double v : c.doubles("engine.grain.periodic_image")) n += std::fabs(v);
  return n;
}

TEST(Cli, APeriodicSphereChuteResumesBitForBit) {
  std::string scene = replaced(kSpherePyramid, "lo = [-0.01, -0.01, -0.001]\nhi = [0.01, 0.01, 0.02]",
                               "lo = [-0.0025, -0.004, -0.001]\nhi = [0.0055, 0.004, 0.02]\nperiodic = [\"x\", \"y\"]");
  scene = replaced(scene, "duration = 0.2", "duration = 0.04");
  scene = replaced(scene, "frame_interval = 0.05\ncheckpoint_interval = 0.1", "frame_interval = 0.005\ncheckpoint_interval = 0.02");
  scene = "gravity = [-5.0, 0.5, -8.5]\n" + scene.substr(0, scene.find("[[walls]]\nmaterial")) +
          scene.substr(scene.find("[[grains]]"));
  check_periodic_resume({"resume_periodic_spheres", scene, 0.02, "contacts.pair_key"});
  EXPECT_GE(periods_crossed(work_dir() / "resume_periodic_spheres_whole" / "checkpoint.bin"), 1.0);
}

TEST(Cli, APeriodicPolyhedralRunResumesBitForBit) {
  const std::string scene = "gravity = [-8.0, 0.0, -6.0]\n" +
                            replaced(kPolyhedra, "[[materials]]",
                                     "[domain]\nlo = [-0.001, -0.012, -0.001]\nhi = [0.023, 0.012, 0.02]\n"
                                     "periodic = [\"x\", \"y\"]\n[[materials]]");
  check_periodic_resume({"resume_periodic_poly", scene, 0.02, "contacts.feature_key"});
  EXPECT_GE(periods_crossed(work_dir() / "resume_periodic_poly_whole" / "checkpoint.bin"), 1.0);
}

// The pyramid on a mesh base of two triangles (its surface at z = 0, the
// diagonal under the spheres): the mesh contacts' springs are in the
// checkpoint, and the resumed run is the whole one bit for bit, its wall
// loads included; the mesh carries the pyramid.
TEST(Cli, ARunOnAMeshWallResumesBitForBit) {
  const std::string scene =
      replaced(kSpherePyramid, "[[walls]]\nname = \"base\"\nmaterial = \"glass\"\n",
               "[[walls]]\nname = \"base\"\ntype = \"mesh\"\n"
               "vertices = [[-0.01, -0.01, -1e-5], [0.01, -0.01, -1e-5], [0.01, 0.01, -1e-5], [-0.01, 0.01, -1e-5]]\n"
               "triangles = [[0, 1, 2], [0, 2, 3]]\nsphero_radius = 1e-5\nmaterial = \"glass\"\n");
  check_periodic_resume({"resume_mesh", replaced(scene, "[output]\n", "[output]\nwall_loads = true\n"), 0.1,
                         "contacts.mesh_count"});
  const talus::io::Checkpoint half = talus::io::read_checkpoint((work_dir() / "resume_mesh_half.bin").string());
  const std::vector<std::int64_t> counts = half.integers("engine.contacts.mesh_count");
  EXPECT_GE(std::count_if(counts.begin(), counts.end(), [](std::int64_t n) { return n > 0; }), 4)
      << "the four lower spheres touch the mesh at the checkpoint";
  const auto a = dataset(work_dir() / "resume_mesh_whole" / "run.h5", "series/wall_load"),
             b = dataset(work_dir() / "resume_mesh_parted" / "run.h5", "series/wall_load");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  // At the last sample ([sample][wall][6], five walls) the pyramid is at
  // rest: the walls' vertical loads sum to the five spheres' weight (1 %),
  // and the mesh (wall 0) carries most of it (the side walls only by
  // friction).
  ASSERT_GE(a.size(), 30u);
  const std::size_t last = a.size() - 30;
  const double weight = 5 * 2500 * 4.0 / 3.0 * M_PI * 1e-9 * 9.81;
  double vertical = 0;
  for (int k = 0; k < 5; ++k) vertical += a[last + 6 * k + 2];
  EXPECT_NEAR(vertical, -weight, 0.01 * weight);
  EXPECT_LT(a[last + 2], -0.5 * weight);
}

// A mesh wall of 3200 triangles from an OBJ file: the resolved scene, which
// states them, is far beyond an HDF5 attribute's 64 KiB compact limit; the
// run records it in run.h5 all the same, and it reads back to itself.
TEST(Cli, ARunWithALargeMeshWallRecordsItsScene) {
  std::string obj;
  const int n = 40;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      obj += "v " + std::to_string(-0.01 + 0.02 * i / n) + " " + std::to_string(-0.01 + 0.02 * j / n) + " -1e-5\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = 1 + i + (n + 1) * j, b = a + 1, c = a + n + 2, d = a + n + 1;
      obj += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + " " + std::to_string(d) + "\n";
    }
  write_file("large_floor.obj", obj);
  const fs::path scene = write_file(
      "large_mesh.toml",
      replaced(replaced(kSpherePyramid, "[[walls]]\nname = \"base\"\nmaterial = \"glass\"\n",
                        "[[walls]]\nname = \"base\"\ntype = \"mesh\"\nfile = \"large_floor.obj\"\n"
                        "sphero_radius = 1e-5\nmaterial = \"glass\"\n"),
               "duration = 0.2", "duration = 0.02"));
  const fs::path out = work_dir() / "large_mesh_out";
  const Result run = talus("run '" + scene.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(run.code, 0) << run.output;
  const std::string resolved = read_file(out / "scene.resolved.toml");
  EXPECT_GT(resolved.size(), 65536u);
  EXPECT_NE(resolved.find("triangles = [["), std::string::npos);
  auto file = h5::open_file((out / "run.h5").string(), false);
  EXPECT_EQ(h5::read_string_attribute(file.id(), "scene"), resolved);
  EXPECT_EQ(talus::io::resolved_scene_toml(talus::io::parse_scene_text(resolved, scene.string())), resolved);
}

// --stop-after: a checkpoint after the wall time given, run.h5 closed and
// marked incomplete, how to resume printed, exit 75; the resumed run ends
// complete, with the whole run's frame grid.
// Ctrl-C while the engine is set up (the feature pair listing of a 1600-grain
// column takes a second or more) ends talus at once: nothing has been
// written, so there is nothing to save.
TEST(Cli, CtrlCDuringTheSetUpEndsTalusAtOnce) {
  const fs::path scene = fs::path(TALUS_SOURCE_DIR) / "configs" / "default.toml";
  const fs::path out = work_dir() / "setup_interrupted", log = work_dir() / "setup_log.txt";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (!std::freopen(log.c_str(), "w", stdout) || !std::freopen(log.c_str(), "a", stderr)) _exit(99);
    setenv("OMP_NUM_THREADS", "1", 1);
    setenv("OMP_PROC_BIND", "false", 1);
    execl(TALUS_BINARY, TALUS_BINARY, "run", scene.c_str(), "--set", "generators.column.side=0.02", "--set",
          "generators.column.height=0.04", "--set", "generators.column.cell_size=0.002", "--set",
          "generators.column.sphero_radius=0.0002", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(98);
  }
  // The summary is printed once the scene is built, before the engine is.
  const auto start = std::chrono::steady_clock::now();
  while (read_file(log).find("output     ") == std::string::npos &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT)
      << "exit " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << ": " << read_file(log);
  EXPECT_FALSE(fs::exists(out));
}

// SIGKILL leaves an unfinished run.h5.part beside the last periodic
// checkpoint: resuming in place is refused with the command that resumes
// into a new directory, and that command works.
TEST(Cli, KilledRunResumesIntoANewDirectory) {
  std::string text = replaced(kSpheres, "duration = 0.3", "duration = 100.0");
  text = replaced(text, "frame_interval = 0.05", "frame_interval = 0.05\ncheckpoint_interval = 0.2");
  text = with_side_walls(text);
  const fs::path scene = write_file("killed.toml", text);
  const fs::path out = work_dir() / "killed_out";
  const int status = run_until_signalled(scene, out, work_dir() / "killed_log.txt", "checkpoint.bin", SIGKILL, 200);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed: " << read_file(work_dir() / "killed_log.txt");
  ASSERT_TRUE(fs::exists(out / "run.h5.part"));
  ASSERT_TRUE(fs::exists(out / "checkpoint.bin"));

  const Result in_place = talus("run '" + scene.string() + "' --resume '" + (out / "checkpoint.bin").string() +
                                "' --stop-after 0.5");
  EXPECT_EQ(in_place.code, 2) << in_place.output;
  const std::string hint = "resume into a new directory instead: talus run " + scene.string() + " --resume " +
                           (out / "checkpoint.bin").string() + " --out " + out.string() + "-resumed";
  const std::size_t at = in_place.output.find(hint);
  ASSERT_NE(at, std::string::npos) << in_place.output;
  const Result resumed = talus(in_place.output.substr(at + hint.find("run "), hint.size() - hint.find("run ")) +
                               " --stop-after 0.5");
  EXPECT_EQ(resumed.code, 75) << resumed.output;
  EXPECT_NE(resumed.output.find("resumed at step"), std::string::npos) << resumed.output;
  auto file = h5::open_file((work_dir() / "killed_out-resumed" / "run.h5").string(), false);
  EXPECT_GE(h5::read_int_attribute(file.id(), "frame_count"), 1);
}

// After SIGKILL: the last checkpoint by wall time (output.checkpoint_wall_interval,
// no simulated-time interval set) is there, the frames written so far are
// readable, and analyze reads them and says the run is incomplete.
TEST(Cli, AKilledRunKeepsItsWallTimeCheckpointAndReadableFrames) {
  std::string text = replaced(kSpheres, "duration = 0.3", "duration = 100.0");
  text = replaced(text, "frame_interval = 0.05", "frame_interval = 0.01\ncheckpoint_wall_interval = 0.3");
  text = with_side_walls(text);
  const fs::path scene = write_file("killed_wall.toml", text);
  const fs::path out = work_dir() / "killed_wall_out";
  const int status = run_until_signalled(scene, out, work_dir() / "killed_wall_log.txt", "checkpoint.bin", SIGKILL, 700);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed: " << read_file(work_dir() / "killed_wall_log.txt");
  ASSERT_FALSE(fs::exists(out / "run.h5"));
  ASSERT_TRUE(fs::exists(out / "run.h5.part"));
  const talus::io::Checkpoint last = talus::io::read_checkpoint((out / "checkpoint.bin").string());
  EXPECT_GT(last.integer("step"), 0);
  {
    auto file = h5::open_file((out / "run.h5.part").string(), false);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 0);
    EXPECT_GE(dataset(out / "run.h5.part", "frames/time").size(), 2u);
  }
  // The run-out analysis needs a column: a killed column run is analysed.
  const fs::path column = write_file("killed_column.toml", replaced(read_file(fs::path(TALUS_SOURCE_DIR) / "configs/default.toml"),
                                                                    "duration = 0.3", "duration = 100.0"));
  const fs::path column_out = work_dir() / "killed_column_out";
  const int column_status =
      run_until_signalled(column, column_out, work_dir() / "killed_column_log.txt", "run.h5.part", SIGKILL, 1500);
  ASSERT_TRUE(WIFSIGNALED(column_status)) << read_file(work_dir() / "killed_column_log.txt");
  const Result analysed = talus("analyze '" + column_out.string() + "' --no-plots");
  EXPECT_EQ(analysed.code, 0) << analysed.output;
  EXPECT_NE(analysed.output.find("run.h5.part: the run never finished"), std::string::npos) << analysed.output;
  EXPECT_NE(analysed.output.find("INCOMPLETE run"), std::string::npos) << analysed.output;
  // Continuing the unfinished file in place is refused with the command that resumes elsewhere.
  const Result in_place = talus("run '" + scene.string() + "' --resume '" + (out / "checkpoint.bin").string() + "'");
  EXPECT_EQ(in_place.code, 2) << in_place.output;
  EXPECT_NE(in_place.output.find("run.h5.part was never finished (the run was killed)"), std::string::npos)
      << in_place.output;
}

TEST(Cli, StopAfterWallTimeWritesACheckpointAndResumes) {
  std::string text = replaced(kSpheres, "duration = 0.3", "duration = 8.0");
  text = with_side_walls(text);
  // The file's duration is 7 s; the run's, 8 s, comes from a --set, which the
  // stated resume command must carry (a resume without it is another scene).
  const fs::path scene = write_file("stop_after.toml", replaced(text, "duration = 8.0", "duration = 7.0"));
  const fs::path out = work_dir() / "stop_after_out";
  const auto start = std::chrono::steady_clock::now();
  const Result stop = talus("run '" + scene.string() + "' --set simulation.duration=8.0 --out '" + out.string() +
                            "' --stop-after 0.5");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(stop.code, 75) << "the run ended before --stop-after; " << stop.output;
  EXPECT_LT(seconds, 30.0);
  const std::string command = "talus run " + scene.string() + " --resume " + out.string() +
                              "/checkpoint.bin --set simulation.duration=8.0";
  EXPECT_NE(stop.output.find("resume     " + command + "\n"), std::string::npos) << stop.output;
  std::int64_t frames_before = 0;
  {
    auto file = h5::open_file((out / "run.h5").string(), false);
    EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 0);
    const std::string reason = h5::read_string_attribute(file.id(), "end_reason");
    EXPECT_NE(reason.find("--stop-after"), std::string::npos) << reason;
    EXPECT_NE(reason.find("resume with: " + command), std::string::npos) << reason;
    frames_before = h5::read_int_attribute(file.id(), "frame_count");
  }
  EXPECT_FALSE(fs::exists(out / "run.h5.part"));
  const std::int64_t stopped = talus::io::read_checkpoint((out / "checkpoint.bin").string()).integer("step");
  EXPECT_GT(stopped, 0);
  // The stated command, as a user would follow it.
  const Result resumed = talus(command.substr(std::string("talus ").size()));
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resumed at step " + std::to_string(stopped) + " "), std::string::npos)
      << resumed.output;
  auto file = h5::open_file((out / "run.h5").string(), false);
  EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 1);
  const auto steps = h5::read_dataset<std::int64_t>(file.id(), "frames/step");
  // Frames every 0.05 s from 0 to the end, the stop's extra frame gone.
  ASSERT_GE(steps.size(), 161u);
  EXPECT_LE(steps.size(), 162u);
  for (std::size_t k = 0; k + 1 < steps.size(); ++k) EXPECT_EQ(steps[k], static_cast<std::int64_t>(k) * steps[1]);
  EXPECT_EQ(steps.back(), talus::io::read_checkpoint((out / "checkpoint.bin").string()).integer("step"));
  EXPECT_GE(static_cast<std::int64_t>(steps.size()), frames_before);
}

// output.fields = [..., "contact_forces"]: /contacts holds, per frame, the
// touching pairs and the force on j from i. Two spheres of radius 1 mm,
// centres 1.9 mm apart along x, at rest, no gravity: the pair spring is the
// two grains' Kn = 20 N/m in series (10 N/m), the overlap 0.1 mm, so at
// t = 0 the force on grain 1 is +10 * 1e-4 = 1e-3 N along x (no damping at
// rest, no tangential force).
TEST(Cli, ContactForcesInFrames) {
  const std::string pair = R"(
gravity = [0, 0, 0]
[simulation]
duration = 0.01
safety_factor = 0.05
[domain]
lo = [-0.1, -0.1, -0.1]
hi = [0.1, 0.1, 0.1]
[[materials]]
name = "glass"
density = 2500
normal_stiffness = 20
restitution = 0.5
friction = 0.3
[[grains]]
shape = "sphere"
radius = 0.001
position = [0, 0, 0]
material = "glass"
[[grains]]
shape = "sphere"
radius = 0.001
position = [0.0019, 0, 0]
material = "glass"
[output]
frame_interval = 0.005
fields = ["position", "velocity", "contact_forces"]
)";
  const fs::path scene = write_file("contact_forces.toml", pair);
  const fs::path out = work_dir() / "contact_forces_out";
  const Result run = talus("run '" + scene.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(run.code, 0) << run.output;
  auto file = h5::open_file((out / "run.h5").string(), false);
  const std::int64_t frames = h5::read_int_attribute(file.id(), "frame_count");
  ASSERT_GE(frames, 2);
  const auto offset = h5::read_dataset<std::int64_t>(file.id(), "contacts/frame_offset");
  ASSERT_EQ(offset.size(), static_cast<std::size_t>(frames + 1));
  EXPECT_EQ(offset[0], 0);
  EXPECT_EQ(offset[1], 1) << "one touching pair in the first frame";
  std::vector<hsize_t> dims;
  const auto pairs = h5::read_dataset<std::int64_t>(file.id(), "contacts/pairs", &dims);
  EXPECT_EQ(dims, (std::vector<hsize_t>{static_cast<hsize_t>(offset.back()), 2}));
  const auto force = h5::read_dataset<double>(file.id(), "contacts/force", &dims);
  EXPECT_EQ(dims, (std::vector<hsize_t>{static_cast<hsize_t>(offset.back()), 3}));
  EXPECT_EQ(pairs[0], 0);
  EXPECT_EQ(pairs[1], 1);
  EXPECT_NEAR(force[0], 1e-3, 1e-15);
  EXPECT_EQ(force[1], 0.0);
  EXPECT_EQ(force[2], 0.0);
  // Later frames: the grains pushed apart (the force on 1 along +x while they touch).
  for (std::int64_t k = offset[1]; k < offset.back(); ++k) EXPECT_GT(force[3 * k], 0.0);
  EXPECT_FALSE(h5::exists(file.id(), "frames/contact_forces"));
  // Off by default: no /contacts.
  const fs::path plain = work_dir() / "contact_forces_plain";
  const fs::path plain_scene =
      write_file("contact_plain.toml", replaced(pair, "fields = [\"position\", \"velocity\", \"contact_forces\"]", ""));
  ASSERT_EQ(talus("run '" + plain_scene.string() + "' --out '" + plain.string() + "'").code, 0);
  auto plain_file = h5::open_file((plain / "run.h5").string(), false);
  EXPECT_FALSE(h5::exists(plain_file.id(), "contacts"));
}

TEST(Cli, InspectNumbersAreThePackings) {
  const std::string column = R"(
[simulation]
duration = 0.1
[[materials]]
name = "sand"
density = 2650
normal_stiffness = 1e4
restitution = 0.2
friction = 0.4
[[walls]]
material = "sand"
[[generators]]
type = "column"
cross_section = "triangle"
side = 0.02
height = 0.012
cell_size = 0.003
removal_fraction = 0.2
material = "sand"
seed = 7
)";
  const fs::path scene = write_file("column.toml", column);
  const Result inspect = talus("inspect '" + scene.string() + "' --json");
  ASSERT_EQ(inspect.code, 0) << inspect.output;
  // The JSON is all of standard output, whatever the environment: Kokkos'
  // start-up notes go to standard error.
  const Result json = talus_stdout("inspect '" + scene.string() + "' --json");
  ASSERT_EQ(json.code, 0);
  const std::size_t first = json.output.find_first_not_of(" \n"), last = json.output.find_last_not_of(" \n");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(json.output[first], '{') << json.output;
  EXPECT_EQ(json.output[last], '}') << json.output;
  EXPECT_EQ(json.output.find("Kokkos"), std::string::npos) << json.output;

  talus::core::PackingParams params;
  params.section = talus::core::CrossSection::triangle(0.02);
  params.height = 0.012;
  params.cell_size = 0.003;
  params.sphero_ratio = 0.1;
  params.removal_fraction = 0.2;
  params.seed = 7;
  const talus::core::Packing packing = talus::core::generate_voronoi_packing(params);
  double volume = 0.0;
  for (const auto& g : packing.grains) volume += g.mass.volume;

  auto number = [&](const std::string& key) {
    std::smatch m;
    const std::regex pattern("\"" + key + "\": ([-0-9.eE+]+)");
    EXPECT_TRUE(std::regex_search(inspect.output, m, pattern)) << key << " in " << inspect.output;
    return m.size() > 1 ? std::stod(m[1]) : std::nan("");
  };
  EXPECT_EQ(number("grains"), static_cast<double>(packing.grains.size()));
  EXPECT_EQ(number("removed"), static_cast<double>(packing.removed_count));
  EXPECT_EQ(number("cells"), static_cast<double>(packing.cell_count));
  EXPECT_DOUBLE_EQ(number("total_mass"), 2650 * volume);
  EXPECT_DOUBLE_EQ(number("solid_fraction"), volume / packing.prism_volume);
  // dt: 0.05 sqrt(m_min / Kn), m_min the lightest grain.
  double m_min = 1e300;
  for (const auto& g : packing.grains) m_min = std::min(m_min, 2650 * g.mass.volume);
  EXPECT_DOUBLE_EQ(number("dt"), 0.05 * std::sqrt(m_min / 1e4));
}

// A scene that declines the energy bookkeeping runs the step compiled
// without it (the variant has no "+energy"), and its series say the
// dissipation was not measured (NaN) rather than that none happened.
TEST(Cli, ARunWithoutEnergyBookkeepingSaysSoInItsVariantAndSeries) {
  const fs::path scene = write_file("no_energy.toml", replaced(kPolyhedra, "duration = 0.04", "duration = 0.01\nenergy_bookkeeping = false"));
  const fs::path out = work_dir() / "no_energy_out";
  const Result run = talus("run '" + scene.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(run.code, 0) << run.output;
  auto file = h5::open_file((out / "run.h5").string(), false);
  const std::string physics = h5::read_string_attribute(file.id(), "physics");
  EXPECT_EQ(physics, "polyhedra+friction+damping+walls") << physics;
  for (const char* column : {"series/dissipated_damping", "series/dissipated_friction"}) {
    const auto values = dataset(out / "run.h5", column);
    ASSERT_FALSE(values.empty()) << column;
    for (double v : values) EXPECT_TRUE(std::isnan(v)) << column;
  }
  const auto kinetic = dataset(out / "run.h5", "series/kinetic_translational");
  ASSERT_FALSE(kinetic.empty());
  EXPECT_GT(kinetic.back(), 0.0);
}

TEST(Cli, PolyhedralRunWritesSurfaces) {
  const std::string boxes = R"(
[simulation]
duration = 0.002
[[materials]]
name = "m"
density = 2650
normal_stiffness = 1e3
restitution = 0.3
friction = 0.4
[[walls]]
material = "m"
[[grains]]
shape = "box"
size = [0.004, 0.004, 0.004]
sphero_radius = 0.0004
position = [0, 0, 0.0021]
material = "m"
[[grains]]
shape = "polyhedron"
vertices = [[0, 0, 0], [0.003, 0, 0], [0, 0.003, 0], [0, 0, 0.003]]
sphero_radius = 0.0003
position = [0.006, 0, 0.001]
material = "m"
[output]
frame_interval = 0.001
)";
  const fs::path scene = write_file("boxes.toml", boxes);
  const fs::path out = work_dir() / "boxes_out";
  const Result run = talus("run '" + scene.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(run.code, 0) << run.output;
  auto file = h5::open_file((out / "run.h5").string(), false);
  EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 1);
  EXPECT_NE(h5::read_string_attribute(file.id(), "physics").find("polyhedra"), std::string::npos)
      << h5::read_string_attribute(file.id(), "physics");
  EXPECT_TRUE(h5::exists(file.id(), "surfaces/frame_0/triangles"));
  const std::int64_t last = h5::read_int_attribute(file.id(), "frame_count") - 1;
  EXPECT_TRUE(h5::exists(file.id(), "surfaces/frame_" + std::to_string(last) + "/points"));
  const std::string xdmf = read_file(out / "run.xdmf");
  EXPECT_NE(xdmf.find("surfaces/frame_" + std::to_string(last) + "/triangles"), std::string::npos);

  // The polyhedral step is repeatable (chunks of steps differ between runs,
  // they follow the wall clock), and a resume from the final checkpoint
  // replays to the same bits.
  const fs::path again = work_dir() / "boxes_again";
  ASSERT_EQ(talus("run '" + scene.string() + "' --out '" + again.string() + "'").code, 0);
  const auto a = all_frames(out / "run.h5"), b = all_frames(again / "run.h5");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  const Result resumed = talus("run '" + scene.string() + "' --resume '" + (out / "checkpoint.bin").string() +
                               "' --out '" + (work_dir() / "boxes_resumed").string() + "'");
  EXPECT_EQ(resumed.code, 0) << resumed.output;
}

// `talus analyze A B`: a run stopped at a step (A) and resumed from its
// checkpoint into a new directory (B), as a run moved between machines is,
// analyses as the run done in one piece: the same run-out per direction, bit
// for bit (the resume is). Pieces out of order, or a later piece alone, are
// refused or flagged.
TEST(Cli, AnalyzeJoinsTheResumedPiecesOfARun) {
  const std::string column = R"([simulation]
end = "duration"
duration = 0.05
safety_factor = 0.05
seed = 3
[[materials]]
name = "grain"
density = 2650
normal_stiffness = 500
restitution = 0.2
friction = 0.4
[[walls]]
material = "grain"
[[generators]]
type = "column"
cross_section = "square"
side = 0.025
height = 0.025
cell_size = 0.008333
sphero_radius = 0.0008333
removal_fraction = 0.2
material = "grain"
[output]
frame_interval = 0.01
fields = ["position"]
)";
  const fs::path scene = write_file("pieces.toml", column);
  const fs::path whole = work_dir() / "pieces_whole", a = work_dir() / "pieces_a", b = work_dir() / "pieces_b";
  const Result one = talus("run '" + scene.string() + "' --out '" + whole.string() + "'");
  ASSERT_EQ(one.code, 0) << one.output;
  const Result first = talus("run '" + scene.string() + "' --out '" + a.string() + "' --stop-at 0.025");
  ASSERT_EQ(first.code, 75) << first.output;
  const Result second = talus("run '" + scene.string() + "' --out '" + b.string() + "' --resume '" +
                              (a / "checkpoint.bin").string() + "'");
  ASSERT_EQ(second.code, 0) << second.output;

  const Result whole_analysis = talus("analyze '" + whole.string() + "' --no-plots");
  ASSERT_EQ(whole_analysis.code, 0) << whole_analysis.output;
  const Result joined = talus("analyze '" + a.string() + "' '" + b.string() + "' --no-plots");
  ASSERT_EQ(joined.code, 0) << joined.output;
  EXPECT_EQ(joined.output.find("not at the release"), std::string::npos) << joined.output;
  const std::string csv = read_file(whole / "runout_directions.csv");
  ASSERT_NE(csv.find("edge"), std::string::npos) << csv;
  EXPECT_EQ(read_file(b / "runout_directions.csv"), csv);
  EXPECT_FALSE(fs::exists(a / "runout_directions.csv"));  // results go to the last piece

  // The joined fronts: the whole run's frames (every 0.01 s) plus A's stop at
  // 0.025 s; the deposit map of the last frame is the whole run's.
  const std::string whole_json = read_file(whole / "runout.json"), joined_json = read_file(b / "runout.json");
  auto section = [](const std::string& json, const std::string& key) {
    const std::size_t at = json.find("\"" + key + "\"");
    return at == std::string::npos ? std::string() : json.substr(at, json.find('\n', at) - at);
  };
  EXPECT_FALSE(section(whole_json, "height_map").empty());
  EXPECT_EQ(section(joined_json, "height_map"), section(whole_json, "height_map"));
  EXPECT_EQ(section(joined_json, "final"), section(whole_json, "final"));
  EXPECT_EQ(section(joined_json, "initial"), section(whole_json, "initial"));
  auto frame_count = [&](const std::string& json) {
    const std::string fronts = section(json, "fronts");
    const std::size_t open = fronts.find('['), close = fronts.find(']');
    if (open == std::string::npos || close == std::string::npos) return std::ptrdiff_t{-1};
    return std::count(fronts.begin() + open, fronts.begin() + close, ',') + 1;
  };
  EXPECT_EQ(frame_count(whole_json), 6);  // 0, 0.01, ..., 0.05 s
  EXPECT_EQ(frame_count(joined_json), frame_count(whole_json) + 1) << section(joined_json, "fronts");
  EXPECT_NE(joined_json.find("\"pieces\": [\"" + (a / "run.h5").string() + "\", \"" + (b / "run.h5").string()),
            std::string::npos)
      << joined_json;

  const Result reversed = talus("analyze '" + b.string() + "' '" + a.string() + "' --no-plots");
  EXPECT_NE(reversed.code, 0);
  EXPECT_NE(reversed.output.find("does not continue"), std::string::npos) << reversed.output;
  const Result later_alone = talus("analyze '" + b.string() + "' --no-plots");
  EXPECT_EQ(later_alone.code, 0) << later_alone.output;
  EXPECT_NE(later_alone.output.find("not at the release"), std::string::npos) << later_alone.output;

  // A piece of other physics that joins by step and packing: the same column
  // at friction 0.1, stopped at the same time and resumed, is not B.
  const fs::path c = work_dir() / "pieces_c", d = work_dir() / "pieces_d";
  const std::string low = " --set materials.grain.friction=0.1";
  ASSERT_EQ(talus("run '" + scene.string() + "'" + low + " --out '" + c.string() + "' --stop-at 0.025").code, 75);
  const Result other = talus("run '" + scene.string() + "'" + low + " --out '" + d.string() + "' --resume '" +
                             (c / "checkpoint.bin").string() + "'");
  ASSERT_EQ(other.code, 0) << other.output;
  const Result mixed = talus("analyze '" + a.string() + "' '" + d.string() + "' --no-plots");
  EXPECT_NE(mixed.code, 0) << mixed.output;
  EXPECT_NE(mixed.output.find("runs another scene (resolved scene line"), std::string::npos) << mixed.output;
  EXPECT_NE(mixed.output.find("friction = 0.1"), std::string::npos) << mixed.output;
}


// Every field a bench result carries (io/bench.cpp's bench_json).
const std::vector<std::string> kBenchFields = {
    "talus_bench", "scene_file", "scene_hash", "from_checkpoint", "start_step", "start_time", "grains", "shapes",
    "physics", "dt", "backend", "device", "host_cpu", "threads", "precision", "talus_version", "commit",
    "kokkos_version", "date", "warmup_steps", "timed_steps", "stopped_early", "wall_seconds", "seconds_per_step",
    "particle_steps_per_second", "pair_list_rebuilds_per_step", "feature_listings_per_step",
    "exact_evaluations_per_step", "listed_feature_pairs_per_grain", "feature_pair_slots_per_grain",
    "feature_pair_growths", "spring_records_per_pair", "spring_growths", "candidate_pairs_per_grain",
    "touching_partners_per_grain",
    "wall_contacts_per_grain", "kinetic_energy", "max_overlap", "device_memory_space", "device_peak_bytes",
    "device_bytes_per_grain", "device_total_bytes", "host_peak_bytes", "host_bytes_per_grain", "device_allocations_at_peak", "profiled_steps",
    "profiled_seconds_per_step", "kernels"};

// Parses a bench JSON file with Python's json module (a strict parser) and
// returns "missing: KEYS" or the values the tests check, space separated.
std::string bench_json_facts(const fs::path& json) {
  std::string keys;
  for (const std::string& k : kBenchFields) keys += " " + k;
  const fs::path script = write_file("bench_facts.py", R"(import json, sys
d = json.load(open(sys.argv[1]))
missing = [k for k in sys.argv[2:] if k not in d]
if missing:
    print("missing:", *missing)
else:
    names = [k["name"] for k in d["kernels"]]
    print(d["grains"], d["timed_steps"], d["profiled_steps"], d["start_step"], d["physics"],
          int(d["particle_steps_per_second"] > 0), int(d["device_peak_bytes"] > 0), int(d["host_peak_bytes"] > 0),
          int("talus::step::gather_kick" in names), int(all(k["seconds_per_step"] >= 0 for k in d["kernels"])),
          int(len(d["commit"]) > 0), int(len(d["scene_hash"]) == 16))
)");
  const fs::path facts = work_dir() / "bench_facts.txt";
  const std::string command = "python3 '" + script.string() + "' '" + json.string() + "'" + keys + " > '" +
                              facts.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  return (WIFEXITED(status) && WEXITSTATUS(status) == 0 ? "" : "python3 failed: ") + read_file(facts);
}

// inspect --listing lists the packing once: the text line and the JSON
// agree, polyhedra list feature pairs into at least twice their count of
// slots (two lists), spheres list none; without it the JSON says null.
TEST(Cli, InspectListingReportsTheFirstListing) {
  const fs::path poly = fs::path(TALUS_SOURCE_DIR) / "configs" / "default.toml";
  const Result text = talus("inspect '" + poly.string() + "' --listing");
  ASSERT_EQ(text.code, 0) << text.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text.output, m, std::regex("(\\d+) candidate pairs .* (\\d+) feature pairs listed")))
      << text.output;
  const std::string pairs = m[1], listed = m[2];
  EXPECT_GT(std::stol(listed), 0) << text.output;
  const auto facts = [&](const std::string& arguments) {
    const Result json = talus_stdout("inspect " + arguments + " --json");
    const fs::path file = write_file("listing.json", json.output);
    const fs::path script = write_file("listing.py", R"(import json, sys
l = json.load(open(sys.argv[1]))["first_listing"]
print("null" if l is None else "%d %d %d" % (l["candidate_pairs"], l["listed_feature_pairs"],
      int(l["feature_pair_slots"] >= 2 * l["listed_feature_pairs"] and l["memory_bytes"] > 0)))
)");
    const fs::path out = work_dir() / "listing_facts.txt";
    std::system(("python3 '" + script.string() + "' '" + file.string() + "' > '" + out.string() + "' 2>&1").c_str());
    return read_file(out);
  };
  EXPECT_EQ(facts("'" + poly.string() + "' --listing"), pairs + " " + listed + " 1\n");
  EXPECT_EQ(facts("'" + poly.string() + "'"), "null\n");
  const fs::path spheres = write_file("listing_spheres.toml", kSpheres);
  const std::string sphere_facts = facts("'" + spheres.string() + "' --listing");
  EXPECT_EQ(sphere_facts.substr(sphere_facts.find(' ')), " 0 1\n") << sphere_facts;
}

// talus bench steps a scene as talus run does and reports its throughput,
// work, kernels and memory as text and as JSON with every field; from a
// checkpoint it starts at that checkpoint's step, and a checkpoint of
// another scene is refused.
TEST(Cli, BenchTimesTheStepsOfAScene) {
  const fs::path scene = write_file("bench.toml", kPolyhedra);
  const fs::path json = work_dir() / "bench.json";
  const Result bench = talus("bench '" + scene.string() + "' --warmup 5 --steps 20 --profile-steps 10 --json '" +
                             json.string() + "'");
  ASSERT_EQ(bench.code, 0) << bench.output;
  for (const char* line : {"timed      20 steps after 5 of warm-up", "particle-steps/s", "touching partners per grain",
                           "peak of Kokkos allocations in", "10 profiled steps", "talus::step::gather_kick"})
    EXPECT_NE(bench.output.find(line), std::string::npos) << line << "\n" << bench.output;
  EXPECT_EQ(bench_json_facts(json), "3 20 10 0 polyhedra+friction+damping+walls+energy 1 1 1 1 1 1 1\n");

  // --json -: standard output is the JSON alone (the text goes to standard error).
  const Result to_stdout = talus_stdout("bench '" + scene.string() + "' --warmup 0 --steps 3 --profile-steps 0 --json -");
  ASSERT_EQ(to_stdout.code, 0) << to_stdout.output;
  const fs::path piped = write_file("piped.json", to_stdout.output);
  EXPECT_EQ(bench_json_facts(piped), "3 3 0 0 polyhedra+friction+damping+walls+energy 1 1 1 0 1 1 1\n");

  const fs::path run = work_dir() / "bench_run";
  ASSERT_EQ(talus("run '" + scene.string() + "' --out '" + run.string() + "' --stop-at 0.02").code, 75);
  const std::int64_t step = talus::io::read_checkpoint((run / "checkpoint.bin").string()).integer("step");
  const fs::path from_json = work_dir() / "bench_from.json";
  const Result from = talus("bench '" + scene.string() + "' --from '" + (run / "checkpoint.bin").string() +
                            "' --warmup 2 --steps 10 --profile-steps 5 --json '" + from_json.string() + "'");
  ASSERT_EQ(from.code, 0) << from.output;
  EXPECT_NE(from.output.find("(step " + std::to_string(step) + ","), std::string::npos) << from.output;
  EXPECT_EQ(bench_json_facts(from_json),
            "3 10 5 " + std::to_string(step) + " polyhedra+friction+damping+walls+energy 1 1 1 1 1 1 1\n");

  // --record-cost: the rate goes into the cost model, and inspect predicts from it.
  const fs::path model = work_dir() / "cost_model.toml";
  const std::string with_model = "env OMP_PROC_BIND=false TALUS_COST_MODEL='" + model.string() + "'";
  const Result unknown = run_talus(with_model, "inspect '" + scene.string() + "'", "&1");
  EXPECT_NE(unknown.output.find("cost       no talus bench measurement of polyhedra"), std::string::npos)
      << unknown.output;
  const Result record = run_talus(with_model, "bench '" + scene.string() + "' --steps 20 --record-cost", "&1");
  ASSERT_EQ(record.code, 0) << record.output;
  EXPECT_NE(read_file(model).find("family = \"polyhedra\"\ngrains = 3\n"), std::string::npos) << read_file(model);
  const Result known = run_talus(with_model, "inspect '" + scene.string() + "'", "&1");
  EXPECT_NE(known.output.find("steps, from 1 talus bench measurement of polyhedra at 3 grains on this device"),
            std::string::npos)
      << known.output;

  const Result other = talus("bench '" + scene.string() + "' --set materials.m.friction=0.3 --from '" +
                             (run / "checkpoint.bin").string() + "' --steps 5");
  EXPECT_EQ(other.code, 2) << other.output;
  EXPECT_NE(other.output.find("cannot bench from it: it was written for another scene"), std::string::npos)
      << other.output;
  EXPECT_NE(other.output.find("friction"), std::string::npos) << other.output;
}

}  // namespace

namespace {

// A write that fails mid-run (here a file-size limit, which fails writes as a
// full disk does, without root): talus says which write failed, exits 1
// rather than crashing in HDF5's exit handler, and presents nothing as a
// finished run (no run.h5, only the .part file).
TEST(Cli, AWriteThatFailsMidRunEndsCleanly) {
  const fs::path out = work_dir() / "write_fails";
  const Result r = run_talus("trap '' XFSZ; ulimit -f 1024; env OMP_PROC_BIND=false",
                             "run '" + std::string(TALUS_SOURCE_DIR) + "/configs/default.toml' --set "
                             "output.frame_interval=0.0002 --set output.surfaces=none --out '" + out.string() + "'",
                             "&1");
  EXPECT_EQ(r.code, 1) << r.output;
  // The write that fails: a frame's append, or its flush to disk.
  EXPECT_TRUE(r.output.find("talus run: the run failed: HDF5: cannot append to ") != std::string::npos ||
              r.output.find("talus run: the run failed: HDF5: cannot flush ") != std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out / "run.h5"));
  EXPECT_TRUE(fs::exists(out / "run.h5.part"));
  EXPECT_FALSE(fs::exists(out / "checkpoint.bin"));
}

}  // namespace

namespace {

// The run-out analysis measures a column: a run of a sphere bed is refused
// with what its scene holds, and nothing is written.
TEST(Cli, AnalyzeRefusesARunThatIsNotAColumn) {
  const fs::path scene = write_file("bed.toml", R"([simulation]
end = "duration"
duration = 0.002
[[materials]]
name = "glass"
density = 2650
normal_stiffness = 100
restitution = 0.2
friction = 0.4
[[walls]]
name = "base"
material = "glass"
[[generators]]
type = "sphere_bed"
name = "bed"
count = 40
diameter = 0.002
across = 4
material = "glass"
[output]
frame_interval = 0.001
)");
  const fs::path out = work_dir() / "bed_run";
  ASSERT_EQ(talus("run '" + scene.string() + "' --out '" + out.string() + "'").code, 0);
  const Result analyze = talus("analyze '" + out.string() + "'");
  EXPECT_EQ(analyze.code, 1) << analyze.output;
  EXPECT_NE(analyze.output.find("the run's scene has a sphere_bed generator; the run-out analysis measures the "
                                "collapse of one column"),
            std::string::npos)
      << analyze.output;
  EXPECT_FALSE(fs::exists(out / "runout.json"));
}

}  // namespace

namespace {

// The watchdog through talus run (io/watchdog.hpp): input whose cores
// overlap is refused before anything runs, and a grain that leaves the
// domain stops the run with exit 4, run.h5 marked failed and the last
// periodic checkpoint, taken before it, kept.
TEST(Cli, TheWatchdogStopsARunThatGoesWrong) {
  const std::string two_spheres = R"([simulation]
end = "duration"
duration = 0.01
[[materials]]
name = "glass"
density = 2500
normal_stiffness = 100
restitution = 0.5
friction = 0.3
[[walls]]
name = "base"
material = "glass"
[[grains]]
shape = "sphere"
radius = 0.001
position = [0, 0, 0.002]
material = "glass"
[[grains]]
shape = "sphere"
radius = 0.002
position = [0.0005, 0, 0.002]
material = "glass"
[output]
frame_interval = 0.005
)";
  const fs::path overlapping = write_file("overlapping.toml", two_spheres);
  const fs::path out = work_dir() / "overlapping_run";
  const Result refused = talus("run '" + overlapping.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(refused.code, 4) << refused.output;
  // Radii 1 and 2 mm, centres 0.5 mm apart: an overlap of 2.5 mm, beyond twice the smaller radius.
  EXPECT_NE(refused.output.find("the run went unstable at step 0 (t = 0 s): a contact overlaps by 0.0025 m, at "
                                "least 2 times the smallest sphero-radius 0.001 m: the grains' cores meet"),
            std::string::npos)
      << refused.output;
  EXPECT_NE(refused.output.find("grains 0, 1."), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(out / "run.h5")) << "nothing is run";

  // One sphere thrown up at 10 m/s out of a 5 cm tall domain, checkpoints every 1 ms.
  std::string thrown = replaced(two_spheres, "duration = 0.01", "duration = 0.5\ncheckpoint_interval_unused = 0");
  thrown = replaced(thrown, "checkpoint_interval_unused = 0", "[domain]\nlo = [-0.01, -0.01, -0.001]\nhi = [0.01, 0.01, 0.05]");
  thrown = replaced(thrown, "position = [0.0005, 0, 0.002]", "position = [0.006, 0, 0.002]");
  thrown = replaced(thrown, "position = [0, 0, 0.002]\nmaterial", "position = [0, 0, 0.002]\nvelocity = [0, 0, 10]\nmaterial");
  thrown = replaced(thrown, "frame_interval = 0.005", "frame_interval = 0.005\ncheckpoint_interval = 0.001");
  const fs::path scene = write_file("thrown.toml", thrown);
  const fs::path thrown_out = work_dir() / "thrown_run";
  const Result stopped = talus("run '" + scene.string() + "' --out '" + thrown_out.string() + "'");
  EXPECT_EQ(stopped.code, 4) << stopped.output;
  EXPECT_NE(stopped.output.find("left the simulation domain"), std::string::npos) << stopped.output;
  EXPECT_NE(stopped.output.find("; grains 0. A grain flung out fast"), std::string::npos) << stopped.output;
  EXPECT_NE(stopped.output.find("holds the last good state"), std::string::npos) << stopped.output;
  auto file = h5::open_file((thrown_out / "run.h5").string(), false);
  EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 0);
  EXPECT_NE(h5::read_string_attribute(file.id(), "end_reason").find("failed at step"), std::string::npos);
  // The checkpoint kept is a state from inside the domain, before the failure (at 10 m/s the
  // sphere needs about 5 ms to leave it).
  const talus::io::Checkpoint last = talus::io::read_checkpoint((thrown_out / "checkpoint.bin").string());
  EXPECT_GT(last.real("time"), 0.0);
  EXPECT_LT(last.real("time"), 0.006);
}

}  // namespace
