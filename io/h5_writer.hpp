#pragma once
// run.h5: one run's record (layout in io/README.md). Written as PATH.part and
// renamed to PATH when finished, so a file under the final name is always
// closed and whole; an interrupted run is finished too, with complete = 0.
#include <cstdint>
#include <string>
#include <vector>

#include "io/h5_file.hpp"
#include "io/scene.hpp"
#include "io/scene_builder.hpp"

namespace talus::io {

// Host copy of the grain state at one instant.
struct GrainFrame {
  double time = 0.0;
  std::int64_t step = 0;
  std::vector<Vector3> position;
  std::vector<Quaternion> orientation;
  std::vector<Vector3> velocity;
  std::vector<Vector3> angular_velocity;  // world frame
  // With output field "contact_forces": touching grain pairs (i < j) and the
  // force on j from i, the sum over the pair's contacts.
  std::vector<std::array<std::int64_t, 2>> contact_pairs;
  std::vector<Vector3> contact_forces;
  // Where a wall moves: each wall's point and direction (a plane's normal, a
  // cylinder's axis) at this frame, as /frames/wall_pose [frame][wall][6].
  std::vector<std::array<double, 6>> wall_poses;
};

// One sample of the energy and contact time series.
struct SeriesSample {
  double time = 0.0;
  std::int64_t step = 0;
  double kinetic_translational = 0.0;
  double kinetic_rotational = 0.0;
  double potential_gravitational = 0.0;
  double elastic = 0.0;
  double dissipated_damping = 0.0;
  double dissipated_friction = 0.0;
  double max_speed = 0.0;
  double max_overlap = 0.0;
  std::int64_t pair_contacts = 0;
  std::int64_t wall_contacts = 0;
  // Where recorded (output.wall_loads): the force the grains put on each
  // wall and its torque about the wall's point, as /series/wall_load
  // [sample][wall][6].
  std::vector<std::array<double, 6>> wall_loads;
};

// Names of the series columns, in SeriesSample order after time and step.
const std::vector<std::string>& series_names();

struct RunInfo {
  std::string scene_toml;  // the resolved scene
  std::string talus_version;
  std::string backend;     // execution space
  std::int64_t threads = 0;
  std::string physics;     // the step variant
  double dt = 0.0;
  std::string dt_reason;
};

struct SurfaceFrameRecord {
  std::int64_t frame = 0;  // index in /frames
  double time = 0.0;
  std::int64_t point_count = 0;
  std::int64_t triangle_count = 0;
};

class RunFileWriter {
 public:
  RunFileWriter(const std::string& path, const RunInfo& info, const BuiltScene& built,
                const std::vector<std::string>& fields);
  // Continues the run.h5 of an interrupted run (at `existing`: PATH or
  // PATH.part) from a checkpoint at step `resume_step`: the file becomes
  // PATH.part again, marked running; frames and series samples after
  // `resume_step`, and those off their grid (every `frame_steps` and
  // `series_steps`: the extra last frame of an interrupted run), are
  // dropped, with their surfaces. The caller has checked the checkpoint
  // against the scene; the file must be a talus run file.
  struct Continuation {
    std::string existing;
    std::int64_t resume_step = 0;
    std::int64_t frame_steps = 1;
    std::int64_t series_steps = 1;
  };
  RunFileWriter(const std::string& path, const RunInfo& info, const std::vector<std::string>& fields,
                const Continuation& from);
  RunFileWriter(const RunFileWriter&) = delete;
  RunFileWriter& operator=(const RunFileWriter&) = delete;
  ~RunFileWriter();  // an unfinished file is finished with complete = 0

  void append_frame(const GrainFrame& frame);
  void append_series(const SeriesSample& sample);
  // The grains' outer surfaces at the last appended frame (/surfaces/frame_K).
  void write_surfaces(const BuiltScene& built, const GrainFrame& frame);
  void flush();
  // Records the end, closes the file and renames it to its final path.
  void finish(bool complete, const std::string& end_reason);

  std::int64_t frame_count() const { return frames_; }
  std::int64_t last_frame_step() const { return last_frame_step_; }
  const std::vector<SurfaceFrameRecord>& surface_frames() const { return surfaces_; }
  const std::vector<double>& frame_times() const { return frame_times_; }
  const std::string& path() const { return path_; }
  hid_t file_id() const { return file_.id(); }

 private:
  std::string path_, part_path_;
  std::vector<std::string> fields_;
  std::size_t grain_count_ = 0;
  h5::Handle file_;
  h5::Handle frames_group_, series_group_, surfaces_group_;
  h5::ExtendibleDataset frame_time_, frame_step_;
  std::vector<std::pair<std::string, h5::ExtendibleDataset>> frame_fields_;
  std::vector<h5::ExtendibleDataset> series_;
  bool contacts_ = false;  // output field "contact_forces"
  h5::Handle contacts_group_;
  h5::ExtendibleDataset contact_offset_, contact_pairs_, contact_force_;
  h5::ExtendibleDataset wall_pose_, wall_load_;  // made at their first row
  bool has_wall_pose_ = false, has_wall_load_ = false;
  std::int64_t contact_rows_ = 0;
  std::int64_t frames_ = 0;
  std::int64_t last_frame_step_ = -1;
  std::vector<double> frame_times_;
  std::vector<SurfaceFrameRecord> surfaces_;
  bool finished_ = false;
};


}  // namespace talus::io
