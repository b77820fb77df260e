#include "io/run_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "io/run_engine.hpp"
#include "io/scene_summary.hpp"
#include "io/h5_writer.hpp"
#include "io/progress.hpp"
#include "io/scene_parser.hpp"
#include "io/xdmf_writer.hpp"

namespace talus::io {

namespace {

std::int64_t steps_for(double interval, double dt) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(interval / dt)));
}

GrainFrame frame_of(const RunEngine& sim) { return sim.frame(); }

SeriesSample sample_of(const RunEngine& sim, const EnergyReport& e) {
  SeriesSample s;
  s.time = sim.time();
  s.step = sim.step_count();
  s.kinetic_translational = e.translational_kinetic;
  s.kinetic_rotational = e.rotational_kinetic;
  s.potential_gravitational = e.gravitational_potential;
  s.elastic = e.elastic;
  s.dissipated_damping = e.dissipated_damping;
  s.dissipated_friction = e.dissipated_friction;
  s.max_speed = e.max_speed;
  s.max_overlap = e.max_overlap;
  s.pair_contacts = e.pair_contacts;
  s.wall_contacts = e.wall_contacts;
  return s;
}

template <class Array>
std::vector<double> flat(const std::vector<Array>& rows) {
  std::vector<double> out;
  for (const auto& r : rows) out.insert(out.end(), r.begin(), r.end());
  return out;
}

Checkpoint checkpoint_of(const std::string& scene_toml, const GrainFrame& f, const RunOptions& options,
                         double dt, double peak_kinetic) {
  Checkpoint c;
  c.put("scene", scene_toml);
  c.put("step", f.step);
  c.put("time", f.time);
  c.put("dt", dt);
  c.put("backend", options.backend);
  c.put("threads", options.threads);
  c.put("resume_method", std::string("deterministic replay, verified against this state"));
  c.put("position", flat(f.position));
  c.put("orientation", flat(f.orientation));
  c.put("velocity", flat(f.velocity));
  c.put("angular_velocity", flat(f.angular_velocity));
  c.put("peak_kinetic_energy", peak_kinetic);
  return c;
}

// Bitwise comparison of the replayed state with the checkpoint's.
void verify_replay(const Checkpoint& c, const GrainFrame& f) {
  for (const char* name : {"position", "orientation", "velocity", "angular_velocity"}) {
    const std::vector<double> stored = c.doubles(name);
    std::vector<double> now;
    if (!std::strcmp(name, "position")) now = flat(f.position);
    if (!std::strcmp(name, "orientation")) now = flat(f.orientation);
    if (!std::strcmp(name, "velocity")) now = flat(f.velocity);
    if (!std::strcmp(name, "angular_velocity")) now = flat(f.angular_velocity);
    if (stored.size() != now.size() || std::memcmp(stored.data(), now.data(), now.size() * sizeof(double)) != 0)
      throw CheckpointError("resume: the replayed " + std::string(name) + " at step " + std::to_string(f.step) +
                            " differs from the checkpoint's; resume on the backend and thread count that wrote it (" +
                            c.text("backend") + ", " + std::to_string(c.integer("threads")) + " threads)");
  }
}

}  // namespace

const std::vector<std::string>& run_output_files() {
  static const std::vector<std::string> files{"run.h5",      "run.h5.part",      "run.xdmf",       "run.xdmf.part",
                                              "checkpoint.bin", "checkpoint.bin.part", "scene.resolved.toml",
                                              "scene.resolved.toml.part"};
  return files;
}

void check_output_directory(const std::string& dir, bool force) {
  if (std::filesystem::exists(dir) && !force)
    throw std::runtime_error("the output directory " + dir +
                             " exists; talus never overwrites a run: choose another --out, or add --force to "
                             "replace its run files");
}


RunOutcome run_scene(const Scene& scene, const BuiltScene& built, const RunOptions& options) {
  const std::unique_ptr<RunEngine> engine = make_run_engine(scene, built);
  RunEngine& sim = *engine;
  const double dt = sim.time_step();
  const std::string scene_toml = resolved_scene_toml(scene);
  if (options.resume) {
    if (options.resume->text("scene") != scene_toml)
      throw CheckpointError("resume: the checkpoint was written for another scene (its resolved scene differs from "
                            "this one's); give the scene and --set overrides of the interrupted run");
    if (options.resume->real("dt") != dt) throw CheckpointError("resume: the checkpoint's dt differs from this run's");
  }
  const std::string dir = options.out_dir.empty() ? std::string(".") : options.out_dir;
  check_output_directory(dir, options.force);
  std::filesystem::create_directories(dir);
  for (const std::string& name : run_output_files()) std::filesystem::remove(dir + "/" + name);
  write_text_atomically(dir + "/scene.resolved.toml", scene_toml);
  const std::int64_t end_steps = planned_steps(scene, dt);
  const std::int64_t frame_steps = steps_for(scene.output.frame_interval, dt);
  const std::int64_t series_steps = steps_for(scene.output.series_interval, dt);
  const std::int64_t checkpoint_steps =
      scene.output.checkpoint_interval > 0 ? steps_for(scene.output.checkpoint_interval, dt) : 0;
  const bool until_rest = scene.simulation.end == EndCondition::Rest;

  const std::int64_t resume_step = options.resume ? options.resume->integer("step") : -1;

  RunInfo info;
  info.scene_toml = scene_toml;
  info.talus_version = options.talus_version;
  info.backend = options.backend;
  info.threads = options.threads;
  info.physics = sim.physics_name();
  info.dt = dt;
  info.dt_reason = built.time_step.reason;
  RunFileWriter writer(dir + "/run.h5", info, built, scene.output.fields);

  std::ostream& progress_out = options.progress ? *options.progress : std::cerr;
  ProgressReporter progress(progress_out, options.terminal, static_cast<double>(end_steps) * dt, until_rest,
                            options.plain_progress_interval);

  RunOutcome outcome;
  const EnergyReport initial = sim.energy();
  double peak_kinetic = initial.kinetic();
  GrainFrame frame = frame_of(sim);
  writer.append_frame(frame);
  writer.append_series(sample_of(sim, initial));
  if (scene.output.surfaces != SurfaceFrames::None) writer.write_surfaces(built, frame);
  std::int64_t last_frame_step = 0;

  auto write_checkpoint_now = [&](const GrainFrame& f) {
    const std::string path = dir + "/checkpoint.bin";
    write_checkpoint(path, checkpoint_of(scene_toml, f, options, dt, peak_kinetic));
    outcome.checkpoint_path = path;
  };
  auto next_multiple = [](std::int64_t step, std::int64_t every) { return (step / every + 1) * every; };

  // Steps per chunk: grows or shrinks so that a chunk takes about 0.2 s of
  // wall time, so a stop request is honoured promptly. Chunk boundaries do
  // not change the trajectory (the engine's state carries over whole).
  std::int64_t chunk = 16;
  std::int64_t step = 0;
  auto xdmf_input = [&] {
    XdmfInput xdmf;
    xdmf.grain_count = static_cast<std::int64_t>(built.grains.size());
    xdmf.frame_times = writer.frame_times();
    xdmf.fields = scene.output.fields;
    xdmf.surfaces = writer.surface_frames();
    return xdmf;
  };
  try {
    while (step < end_steps) {
      std::int64_t next = std::min({end_steps, next_multiple(step, frame_steps), next_multiple(step, series_steps),
                                    step + chunk});
      if (checkpoint_steps > 0) next = std::min(next, next_multiple(step, checkpoint_steps));
      if (resume_step > step) next = std::min(next, resume_step);
      const auto t0 = std::chrono::steady_clock::now();
      sim.run_steps(next - step);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (next - step == chunk) chunk = seconds < 0.1 ? chunk * 2 : (seconds > 0.4 && chunk > 1 ? chunk / 2 : chunk);
      step = next;

      bool at_rest = false;
      if (step % series_steps == 0 || step == end_steps) {
        const EnergyReport e = sim.energy();
        writer.append_series(sample_of(sim, e));
        peak_kinetic = std::max(peak_kinetic, e.kinetic());
        at_rest = until_rest && peak_kinetic > 0 && e.kinetic() < scene.simulation.rest_kinetic_energy_ratio * peak_kinetic;
      }
      const bool frame_due = step % frame_steps == 0;
      const bool checkpoint_due = checkpoint_steps > 0 && step % checkpoint_steps == 0;
      const bool stop = options.stop && options.stop->load();
      if (frame_due || checkpoint_due || stop || at_rest || step == end_steps || step == resume_step) {
        frame = frame_of(sim);
        if (step == resume_step) verify_replay(*options.resume, frame);
        if (frame_due) {
          writer.append_frame(frame);
          last_frame_step = step;
          if (scene.output.surfaces == SurfaceFrames::Every) writer.write_surfaces(built, frame);
        }
        if (checkpoint_due) write_checkpoint_now(frame);
      }
      progress.update(sim.time(), step);
      if (at_rest) {
        outcome.at_rest = true;
        outcome.end_reason = "rest: kinetic energy below " + std::to_string(scene.simulation.rest_kinetic_energy_ratio) +
                             " of its peak at t = " + std::to_string(sim.time()) + " s";
        break;
      }
      if (stop) {
        outcome.interrupted = true;
        outcome.end_reason = "interrupted at t = " + std::to_string(sim.time()) + " s (step " + std::to_string(step) +
                             "); resume with --resume " + dir + "/checkpoint.bin";
        break;
      }
    }
  } catch (const std::exception& error) {
    // The engine stopped (a grain left the domain, a buffer is full): what
    // was written stays readable, marked incomplete with the reason.
    progress.finish(sim.time(), step, "failed");
    writer.finish(false, std::string("failed at step ") + std::to_string(step) + ": " + error.what());
    write_xdmf(dir + "/run.xdmf", xdmf_input());
    throw;
  }
  if (outcome.end_reason.empty())
    outcome.end_reason = until_rest ? "max_duration reached before rest" : "duration reached";
  outcome.complete = !outcome.interrupted;

  // The last state is always a frame (with surfaces) and a checkpoint.
  frame = frame_of(sim);
  if (last_frame_step != step) writer.append_frame(frame);
  if (scene.output.surfaces == SurfaceFrames::FirstAndLast && writer.frame_count() > 1) writer.write_surfaces(built, frame);
  write_checkpoint_now(frame);
  outcome.steps = step;
  outcome.time = sim.time();
  outcome.frames = writer.frame_count();
  outcome.wall_seconds = progress.elapsed();
  const XdmfInput xdmf = xdmf_input();
  writer.finish(outcome.complete, outcome.end_reason);
  write_xdmf(dir + "/run.xdmf", xdmf);
  progress.finish(outcome.time, outcome.steps, outcome.end_reason);
  return outcome;
}

}  // namespace talus::io
