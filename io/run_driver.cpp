#include "io/run_driver.hpp"

#include "io/engine_setup.hpp"
#include "io/watchdog.hpp"

#include <algorithm>
#include <limits>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "io/run_engine.hpp"
#include "io/scene_summary.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_writer.hpp"
#include "io/progress.hpp"
#include "io/scene_parser.hpp"
#include "io/wall_surface.hpp"
#include "io/xdmf_writer.hpp"

namespace talus::io {

namespace {

std::string schema_number(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

std::int64_t steps_for(double interval, double dt) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(interval / dt)));
}

// The frame, with the contact forces when the scene asks for them (read
// before any rebuild_now: the records belong to the current pair list).
// Where a wall moves, every wall's pose too.
GrainFrame frame_of(const RunEngine& sim, bool contacts) {
  GrainFrame f = sim.frame();
  if (contacts)
    for (const PairForceRecord& r : sim.touching_pair_forces()) {
      f.contact_pairs.push_back({r.i, r.j});
      f.contact_forces.push_back({r.force[0], r.force[1], r.force[2]});
    }
  if (sim.walls_move())
    for (const RigidWall& w : sim.walls())
      f.wall_poses.push_back({w.point.x, w.point.y, w.point.z, w.normal.x, w.normal.y, w.normal.z});
  return f;
}

// with_loads: the series holds the walls' loads (output.wall_loads);
// without the bookkeeping (simulation.energy_bookkeeping) nothing measured
// the dissipation, and its columns say so with NaN.
SeriesSample sample_of(const RunEngine& sim, const EnergyReport& e, bool with_loads, bool bookkeeping) {
  SeriesSample s;
  s.time = sim.time();
  s.step = sim.step_count();
  s.kinetic_translational = e.translational_kinetic;
  s.kinetic_rotational = e.rotational_kinetic;
  s.potential_gravitational = e.gravitational_potential;
  s.elastic = e.elastic;
  s.dissipated_damping = e.dissipated_damping;
  s.dissipated_friction = e.dissipated_friction;
  if (!bookkeeping) s.dissipated_damping = s.dissipated_friction = std::numeric_limits<double>::quiet_NaN();
  s.max_speed = e.max_speed;
  s.max_overlap = e.max_overlap;
  s.pair_contacts = e.pair_contacts;
  s.wall_contacts = e.wall_contacts;
  if (with_loads)
    for (const WallLoad& l : sim.wall_loads())
      s.wall_loads.push_back({l.force.x, l.force.y, l.force.z, l.torque.x, l.torque.y, l.torque.z});
  return s;
}

// Engine blocks are stored under "engine.<name>".
Checkpoint checkpoint_of(const std::string& scene_toml, const RunEngine& sim, const RunOptions& options,
                         const std::string& physics, double peak_kinetic) {
  Checkpoint c;
  c.put("scene", scene_toml);
  c.put("step", sim.step_count());
  c.put("time", sim.time());
  c.put("dt", sim.time_step());
  c.put("backend", options.backend);
  c.put("threads", options.threads);
  c.put("talus_version", options.talus_version);
  c.put("physics", physics);
  c.put("resume_method", std::string("direct: lists rebuilt at this step before the state was taken"));
  c.put("peak_kinetic_energy", peak_kinetic);
  const EngineState state = sim.export_state();
  for (const auto& [name, values] : state.reals) c.put("engine." + name, values);
  for (const auto& [name, values] : state.integers) c.put("engine." + name, values);
  return c;
}

}  // namespace

std::string resume_command(const std::string& scene_file, const std::string& checkpoint,
                           const std::vector<std::string>& overrides) {
  // Bare where nothing needs quoting, else in single quotes ('\'' for a quote).
  auto quoted = [](const std::string& word) {
    if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                                "_-+=.,/:@%") == std::string::npos)
      return word;
    std::string out = "'";
    for (const char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
  };
  std::string command = "talus run " + quoted(scene_file) + " --resume " + quoted(checkpoint);
  for (const std::string& o : overrides) command += " --set " + quoted(o);
  return command;
}

const std::vector<std::string>& run_output_files() {
  static const std::vector<std::string> files{"run.h5",      "run.h5.part",      "run.xdmf",       "run.xdmf.part",
                                              "checkpoint.bin", "checkpoint.bin.part", "scene.resolved.toml",
                                              "scene.resolved.toml.part"};
  return files;
}

const std::vector<std::string>& analysis_output_files() {
  static const std::vector<std::string> files{"runout.json",         "runout_directions.csv", "polar_histogram.png",
                                              "fronts.png",          "deposit_contour.png",   "runout_directions.png"};
  return files;
}

void check_output_directory(const std::string& dir, bool force) {
  if (std::filesystem::exists(dir) && !force)
    throw std::runtime_error("the output directory " + dir +
                             " exists; talus never overwrites a run: choose another --out, or add --force to "
                             "replace its run files");
}

// The walls' surfaces at each of `times` (their schedule's poses, in closed
// form, so a resumed run's earlier frames get theirs), for run.xdmf.
std::vector<SurfaceMesh> wall_surfaces(const RunEngine& sim, const std::vector<Wall>& walls,
                                       const std::vector<double>& times, const Vector3& lo, const Vector3& hi) {
  std::vector<SurfaceMesh> out;
  if (walls.empty()) return out;
  for (const double t : times) {
    const std::vector<RigidWall> posed = sim.walls_at_time(t);
    SurfaceMesh mesh;
    for (std::size_t k = 0; k < walls.size() && k < posed.size(); ++k)
      append_wall_surface(walls[k], {posed[k].point.x, posed[k].point.y, posed[k].point.z},
                          {posed[k].normal.x, posed[k].normal.y, posed[k].normal.z}, lo, hi,
                          static_cast<std::int64_t>(k), mesh,
                          {posed[k].turn.w, posed[k].turn.x, posed[k].turn.y, posed[k].turn.z});
    out.push_back(std::move(mesh));
  }
  return out;
}

// A directory that exists may still refuse files (permissions, a read-only
// mount): found by writing a probe before any old output is removed.
void check_writable(const std::string& dir) {
  const std::string probe = dir + "/.talus_write_probe";
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f)
    throw std::runtime_error("cannot write in the output directory " + dir + " (" + std::strerror(errno) +
                             "): give --out a directory you can write");
  std::fclose(f);
  std::filesystem::remove(probe);
}

void check_resumable(const Checkpoint& c, const std::string& path, const std::string& scene_toml, double dt,
                     const std::string& physics, const RunOptions& options) {
  const std::string head = path + ": cannot resume: ";
  // Output settings do not change the steps: the checkpoint intervals may
  // change in any resume; the rest of [output] too where the resume starts a
  // new run.h5 (--out elsewhere).
  const std::vector<std::string> output_keys =
      options.resume_in_place
          ? std::vector<std::string>{"output.checkpoint_interval", "output.checkpoint_wall_interval"}
          : std::vector<std::string>{"output.*"};
  const std::string difference =
      scene_difference(rewritten_recorded_scene(c.text("scene")), scene_toml, "the checkpoint", "this run", output_keys);
  if (!difference.empty())
    throw CheckpointError(head + "the checkpoint was written for another scene (" + difference +
                          "); give the scene and --set overrides of the interrupted run");
  if (c.real("dt") != dt)
    throw CheckpointError(head + "its dt " + schema_number(c.real("dt")) + " s differs from this run's " +
                          schema_number(dt) + " s");
  if (c.text("physics") != physics)
    throw CheckpointError(head + "its step variant " + c.text("physics") + " differs from this run's " + physics);
  // A run is bitwise the same on any thread count of a host backend (no
  // floating-point atomics; the determinism suite runs 1 and 2 threads):
  // there the thread count may change. Another backend, or another device
  // (a GPU's count is its concurrency), steps differently.
  const std::string written = c.text("backend"), threads = std::to_string(c.integer("threads"));
  const bool host = written == "OpenMP" || written == "Serial" || written == "Threads";
  if (written != options.backend || (!host && c.integer("threads") != options.threads)) {
    const std::string fix = written != options.backend
                                ? "resume it with a talus built for " + written +
                                      (host ? "" : " on a device of " + threads + " threads")
                                : "resume it on a device of " + threads + " threads (the same model)";
    throw CheckpointError(head + "it was written on " + written + " with " + threads + " threads, this run is on " +
                          options.backend + " with " + std::to_string(options.threads) +
                          " (a resume is bitwise only on the same backend" + (host ? "" : " and device") + ": " + fix +
                          ")");
  }
  if (c.text("talus_version") != options.talus_version)
    throw CheckpointError(head + "it was written by talus " + c.text("talus_version") + ", this is talus " +
                          options.talus_version + " (another build may step differently)");
}

RunOutcome run_scene(const Scene& scene, const BuiltScene& built, const RunOptions& options) {
  const std::unique_ptr<RunEngine> engine = make_run_engine(scene, built);
  RunEngine& sim = *engine;
  const double dt = sim.time_step();
  const std::string scene_toml = resolved_scene_toml(scene);
  const std::string physics = sim.physics_name();
  const bool contacts = std::find(scene.output.fields.begin(), scene.output.fields.end(), kContactForcesField) !=
                        scene.output.fields.end();
  const Checkpoint* resume = options.resume;
  double peak_kinetic = 0;
  std::int64_t step = 0;
  if (resume) {
    check_resumable(*resume, options.resume_path, scene_toml, dt, physics, options);
    step = resume->integer("step");
    try {
      sim.import_state(engine_state_of(*resume), step);
    } catch (const std::runtime_error& error) {
      throw CheckpointError(options.resume_path + ": cannot resume: " + error.what());
    }
    peak_kinetic = resume->real("peak_kinetic_energy");
  }
  const std::string dir = options.out_dir.empty() ? std::string(".") : options.out_dir;
  const bool in_place = resume && options.resume_in_place;
  if (options.engine_ready) options.engine_ready();
  if (!in_place) {
    check_output_directory(dir, options.force);
    std::error_code made;
    std::filesystem::create_directories(dir, made);
    if (made)
      throw std::runtime_error("cannot create the output directory " + dir + " (" + made.message() +
                               "): give --out a directory you can write");
    check_writable(dir);
    for (const std::string& name : run_output_files()) std::filesystem::remove(dir + "/" + name);
    for (const std::string& name : analysis_output_files()) std::filesystem::remove(dir + "/" + name);
  }
  if (in_place) check_writable(dir);
  write_text_atomically(dir + "/scene.resolved.toml", scene_toml);
  const std::int64_t end_steps = planned_steps(scene, dt);
  const std::int64_t frame_steps = steps_for(scene.output.frame_interval, dt);
  const std::int64_t series_steps = steps_for(scene.output.series_interval, dt);
  const std::int64_t checkpoint_steps =
      scene.output.checkpoint_interval > 0 ? steps_for(scene.output.checkpoint_interval, dt) : 0;
  const bool until_rest = scene.simulation.end == EndCondition::Rest;

  double smallest_sphero_radius = 0;
  for (const core::Shape& shape : built.shapes)
    if (shape.sphero_radius > 0 && (smallest_sphero_radius == 0 || shape.sphero_radius < smallest_sphero_radius))
      smallest_sphero_radius = shape.sphero_radius;
  Watchdog watchdog(sim.energy(), smallest_sphero_radius);
  const bool wall_loads = scene.output.records_wall_loads(all_walls(scene, built));
  // Moving walls' work, by the trapezoid over the series samples, counted
  // where it feeds the grains (a generous budget: the check is for steps
  // gone unstable, off by factors, not for the walls' exact work).
  double last_wall_power = sim.walls_move() ? std::max(0.0, wall_power(sim.walls(), sim.wall_loads())) : 0.0;
  double last_wall_time = sim.time();
  auto credit_wall_work = [&] {
    if (!sim.walls_move()) return;
    const double power = std::max(0.0, wall_power(sim.walls(), sim.wall_loads()));
    watchdog.add_wall_work(0.5 * (power + last_wall_power) * (sim.time() - last_wall_time));
    last_wall_power = power;
    last_wall_time = sim.time();
  };
  auto check_health = [&](const EnergyReport& e) {
    if (auto found = watchdog.check(e, [&] { return frame_of(sim, true); })) throw RunUnstable(*found, step, sim.time());
  };
  // Input that cannot run (cores overlapping) is refused before run.h5 is made.
  if (!resume) check_health(sim.energy());

  RunInfo info;
  info.scene_toml = scene_toml;
  info.talus_version = options.talus_version;
  info.backend = options.backend;
  info.threads = options.threads;
  info.physics = physics;
  info.dt = dt;
  info.dt_reason = built.time_step.reason;
  std::unique_ptr<RunFileWriter> writer_owner;
  const std::string h5_path = dir + "/run.h5";
  if (in_place) {
    RunFileWriter::Continuation from;
    from.existing = std::filesystem::exists(h5_path) ? h5_path : h5_path + ".part";
    if (!std::filesystem::exists(from.existing))
      throw CheckpointError(options.resume_path + ": cannot resume in place: " + h5_path +
                            " is missing; resume into a new directory with --out");
    // A run that ends in any way but a kill finishes run.h5; an unfinished
    // run.h5.part holds frames past the checkpoint, which a continuation
    // would repeat.
    if (from.existing != h5_path)
      throw CheckpointError(options.resume_path + ": cannot resume in place: " + from.existing +
                            " was never finished (the run was killed); resume into a new directory instead: " +
                            resume_command(scene.source, options.resume_path, options.overrides) + " --out " + dir +
                            "-resumed");
    from.resume_step = step;
    from.frame_steps = frame_steps;
    from.series_steps = series_steps;
    try {
      writer_owner = std::make_unique<RunFileWriter>(h5_path, info, scene.output.fields, from);
    } catch (const std::exception& error) {
      // A run killed mid-write (SIGKILL, power loss) leaves its run.h5.part unfinished.
      throw CheckpointError(options.resume_path + ": cannot resume in place: " + from.existing +
                            " cannot be continued (" + error.what() +
                            "; a run that was killed leaves it so); resume into a new directory instead: " +
                            resume_command(scene.source, options.resume_path, options.overrides) + " --out " + dir +
                            "-resumed");
    }
  } else {
    writer_owner = std::make_unique<RunFileWriter>(h5_path, info, built, scene.output.fields);
    if (resume) {
      h5::write_attribute(writer_owner->file_id(), "resumed_at_step", step);
      h5::write_attribute(writer_owner->file_id(), "resumed_from", options.resume_path);
    }
  }
  RunFileWriter& writer = *writer_owner;

  std::ostream& progress_out = options.progress ? *options.progress : std::cerr;
  ProgressReporter progress(progress_out, options.terminal, static_cast<double>(end_steps) * dt, until_rest,
                            options.plain_progress_interval);

  RunOutcome outcome;
  outcome.resumed_at_step = resume ? step : -1;
  if (resume) {
    progress_out << "resumed at step " << step << " (t = " << sim.time() << " s) from " << options.resume_path
                 << (in_place ? ", continuing " + h5_path : "") << "\n";
  } else {
    const EnergyReport initial = sim.energy();
    peak_kinetic = initial.kinetic();
    const GrainFrame first = frame_of(sim, contacts);
    writer.append_frame(first);
    writer.append_series(sample_of(sim, initial, wall_loads, scene.simulation.energy_bookkeeping));
    if (scene.output.surfaces != SurfaceFrames::None) writer.write_surfaces(built, first);
    writer.flush();
  }
  // A resumed run's frame at its checkpoint step is the interrupted run's
  // (in place) or not written (in a new directory).
  std::int64_t last_frame_step = resume ? std::max(step, writer.last_frame_step()) : 0;
  std::int64_t last_checkpoint_step = resume ? step : -1;
  auto last_checkpoint_wall = std::chrono::steady_clock::now();

  // Every checkpoint follows a forced rebuild of the lists: the state it
  // holds is what a resumed engine rebuilds from, so both go on alike.
  auto write_checkpoint_now = [&] {
    const std::string path = dir + "/checkpoint.bin";
    check_health(sim.energy());  // a checkpoint on disk holds a state that passed
    sim.rebuild_now();
    write_checkpoint(path, checkpoint_of(scene_toml, sim, options, physics, peak_kinetic));
    outcome.checkpoint_path = path;
    last_checkpoint_step = sim.step_count();
    last_checkpoint_wall = std::chrono::steady_clock::now();
  };
  auto next_multiple = [](std::int64_t s, std::int64_t every) { return (s / every + 1) * every; };

  // Steps per chunk: grows or shrinks so that a chunk takes about 0.2 s of
  // wall time, so a stop request is honoured promptly. Chunk boundaries do
  // not change the trajectory (the engine's state carries over whole).
  std::int64_t chunk = 16;
  const std::int64_t stop_at_step =
      options.stop_at_time >= 0 ? static_cast<std::int64_t>(std::llround(options.stop_at_time / dt)) : -1;
  const auto wall_start = std::chrono::steady_clock::now();
  const std::vector<Wall> run_walls = all_walls(scene, built);
  auto xdmf_input = [&] {
    XdmfInput xdmf;
    xdmf.grain_count = static_cast<std::int64_t>(built.grains.size());
    xdmf.frame_times = writer.frame_times();
    xdmf.fields = scene.output.fields;
    xdmf.surfaces = writer.surface_frames();
    xdmf.wall_surfaces = wall_surfaces(sim, run_walls, sim.walls_move() ? xdmf.frame_times : std::vector<double>{0.0},
                                       scene.domain.lo.value_or(Vector3{0, 0, 0}), scene.domain.hi.value_or(Vector3{1, 1, 1}));
    return xdmf;
  };
  try {
    while (step < end_steps) {
      std::int64_t next = std::min({end_steps, next_multiple(step, frame_steps), next_multiple(step, series_steps),
                                    step + chunk});
      if (checkpoint_steps > 0) next = std::min(next, next_multiple(step, checkpoint_steps));
      if (stop_at_step > step) next = std::min(next, stop_at_step);
      const auto t0 = std::chrono::steady_clock::now();
      sim.run_steps(next - step);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (next - step == chunk) chunk = seconds < 0.1 ? chunk * 2 : (seconds > 0.4 && chunk > 1 ? chunk / 2 : chunk);
      step = next;

      bool at_rest = false;
      if (step % series_steps == 0 || step == end_steps) {
        const EnergyReport e = sim.energy();
        credit_wall_work();
        check_health(e);
        writer.append_series(sample_of(sim, e, wall_loads, scene.simulation.energy_bookkeeping));
        peak_kinetic = std::max(peak_kinetic, e.kinetic());
        at_rest = until_rest && peak_kinetic > 0 && e.kinetic() < scene.simulation.rest_kinetic_energy_ratio * peak_kinetic;
      }
      const bool frame_due = step % frame_steps == 0;
      const bool wall_checkpoint_due =
          scene.output.checkpoint_wall_interval > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_wall).count() >=
              scene.output.checkpoint_wall_interval;
      const bool checkpoint_due =
          step != end_steps && ((checkpoint_steps > 0 && step % checkpoint_steps == 0) || wall_checkpoint_due);
      const bool out_of_time =
          options.stop_after_seconds > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() >=
              options.stop_after_seconds;
      const bool signalled = options.stop && options.stop->load();
      const bool stop = signalled || out_of_time || step == stop_at_step;
      if (frame_due) {
        const GrainFrame frame = frame_of(sim, contacts);
        writer.append_frame(frame);
        last_frame_step = step;
        if (scene.output.surfaces == SurfaceFrames::Every) writer.write_surfaces(built, frame);
        // On disk at every frame: a killed run leaves a readable run.h5.part.
        writer.flush();
      }
      if (checkpoint_due && !at_rest && !stop) write_checkpoint_now();
      progress.update(sim.time(), step);
      if (at_rest) {
        outcome.at_rest = true;
        outcome.end_reason = "rest: kinetic energy below " + std::to_string(scene.simulation.rest_kinetic_energy_ratio) +
                             " of its peak at t = " + std::to_string(sim.time()) + " s";
        break;
      }
      if (stop) {
        outcome.interrupted = true;
        outcome.stopped_on_time = !signalled;
        outcome.end_reason = std::string(signalled ? "interrupted" : out_of_time ? "stopped by --stop-after"
                                                                                 : "stopped by --stop-at") +
                             " at t = " + std::to_string(sim.time()) + " s (step " + std::to_string(step) +
                             "); resume with: " + resume_command(scene.source, dir + "/checkpoint.bin", options.overrides);
        break;
      }
    }
  } catch (const std::exception& error) {
    // The engine stopped (a grain left the domain, a buffer is full): what
    // was written stays readable, marked incomplete with the reason.
    progress.finish(sim.time(), step, "failed");
    const std::string what = error.what();
    try {
      writer.finish(false, std::string("failed at step ") + std::to_string(step) + ": " + what);
      write_xdmf(dir + "/run.xdmf", xdmf_input());
    } catch (const std::exception& closing) {
      // A full disk fails the write and then the close: say both.
      throw std::runtime_error(what + "; then " + closing.what());
    }
    // A grain outside the domain: NaN state first shows so; name what the state says.
    if (const auto* outside = dynamic_cast<const GrainLeftDomain*>(&error)) {
      if (auto found = watchdog.check(sim.energy(), [&] { return frame_of(sim, true); }))
        throw RunUnstable(*found, step, sim.time());
      throw RunUnstable(left_domain(what, outside->grain()), step, sim.time());
    }
    throw;
  }
  if (outcome.end_reason.empty())
    outcome.end_reason = until_rest ? "max_duration reached before rest" : "duration reached";
  outcome.complete = !outcome.interrupted;

  // The last state is always a frame (with surfaces) and a checkpoint.
  if (last_frame_step != step) {
    const GrainFrame frame = frame_of(sim, contacts);
    writer.append_frame(frame);
    last_frame_step = step;
  }
  if (scene.output.surfaces == SurfaceFrames::FirstAndLast && writer.frame_count() > 1 &&
      (writer.surface_frames().empty() || writer.surface_frames().back().frame != writer.frame_count() - 1))
    writer.write_surfaces(built, frame_of(sim, contacts));
  if (last_checkpoint_step != step || outcome.checkpoint_path.empty()) write_checkpoint_now();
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
