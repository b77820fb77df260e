// talus_run_frames RUN.h5 OUT.h5: the frames of a run file without its shape
// tables, for moving a long run's pieces off a machine that returns little.
//
// A run.h5 of the paper's 25k column holds about 43 MB of shape tables
// (every Voronoi grain its own shape) against 2 MB a frame; the shapes are
// the scene's packing, which the resolved scene regenerates. OUT.h5 keeps
// what `talus analyze` reads: the root attributes scene, complete,
// end_reason, dt, grain_count and resumed_at_step, grains/generator and
// grains/volume, and every frames/ dataset. It is written under OUT.h5.part
// and renamed when whole.
#include <cstdio>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "io/h5_file.hpp"

namespace {

namespace h5 = talus::io::h5;

template <class T>
void copy_dataset(hid_t from, hid_t to, const std::string& path, const std::string& name) {
  std::vector<hsize_t> dims;
  const std::vector<T> data = h5::read_dataset<T>(from, path, &dims);
  h5::write_dataset(to, name, dims, data);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: talus_run_frames RUN.h5 OUT.h5\n");
    return 2;
  }
  const std::string in_path = argv[1], out_path = argv[2], part = out_path + ".part";
  try {
    h5::Handle in = h5::open_file(in_path, false);
    {
      h5::Handle out = h5::create_file(part);
      for (const char* name : {"scene", "end_reason", "format", "talus_version", "backend"})
        h5::write_attribute(out.id(), name, h5::read_string_attribute(in.id(), name));
      for (const char* name : {"complete", "grain_count", "format_version", "resumed_at_step"})
        if (h5::has_attribute(in.id(), name)) h5::write_attribute(out.id(), name, h5::read_int_attribute(in.id(), name));
      h5::write_attribute(out.id(), "dt", h5::read_double_attribute(in.id(), "dt"));
      h5::write_attribute(out.id(), "frames_of", in_path);
      {
        h5::Handle grains = h5::create_group(out.id(), "grains");
        copy_dataset<std::int64_t>(in.id(), grains.id(), "grains/generator", "generator");
        copy_dataset<double>(in.id(), grains.id(), "grains/volume", "volume");
      }
      h5::Handle frames_in = h5::open_group(in.id(), "frames");
      h5::Handle frames = h5::create_group(out.id(), "frames");
      for (const std::string& name : h5::member_names(frames_in.id())) {
        if (name == "step")
          copy_dataset<std::int64_t>(frames_in.id(), frames.id(), name, name);
        else
          copy_dataset<double>(frames_in.id(), frames.id(), name, name);
      }
    }
    std::filesystem::rename(part, out_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "talus_run_frames: %s: %s\n", in_path.c_str(), e.what());
    std::filesystem::remove(part);
    return 1;
  }
  return 0;
}
