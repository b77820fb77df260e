#include "io/h5_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include "io/surface_mesh.hpp"

namespace talus::io {

const std::vector<std::string>& series_names() {
  static const std::vector<std::string> names{
      "kinetic_translational", "kinetic_rotational", "potential_gravitational", "elastic",
      "dissipated_damping",    "dissipated_friction", "max_speed",              "max_overlap"};
  return names;
}

namespace {

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buffer;
}

void write_shapes(hid_t file, const BuiltScene& built) {
  h5::Handle group = h5::create_group(file, "shapes");
  const hsize_t s = built.shapes.size();
  std::vector<double> radius, vertices, normals, offsets;
  std::vector<std::int64_t> vertex_offset{0}, edge_offset{0}, face_offset{0}, face_vertex_offset{0};
  std::vector<std::int32_t> edges, face_vertices;
  for (const core::Shape& shape : built.shapes) {
    radius.push_back(shape.sphero_radius);
    for (const auto& v : shape.vertices) vertices.insert(vertices.end(), {v.x(), v.y(), v.z()});
    for (const auto& e : shape.edges) edges.insert(edges.end(), {e[0], e[1]});
    for (const auto& f : shape.faces) {
      normals.insert(normals.end(), {f.normal.x(), f.normal.y(), f.normal.z()});
      offsets.push_back(f.offset);
      face_vertices.insert(face_vertices.end(), f.loop.begin(), f.loop.end());
      face_vertex_offset.push_back(static_cast<std::int64_t>(face_vertices.size()));
    }
    vertex_offset.push_back(static_cast<std::int64_t>(vertices.size() / 3));
    edge_offset.push_back(static_cast<std::int64_t>(edges.size() / 2));
    face_offset.push_back(static_cast<std::int64_t>(normals.size() / 3));
  }
  h5::write_dataset(group.id(), "sphero_radius", {s}, radius);
  h5::write_dataset(group.id(), "vertex_offset", {s + 1}, vertex_offset);
  h5::write_dataset(group.id(), "vertices", {vertices.size() / 3, 3}, vertices);
  h5::write_dataset(group.id(), "edge_offset", {s + 1}, edge_offset);
  h5::write_dataset(group.id(), "edges", {edges.size() / 2, 2}, edges);
  h5::write_dataset(group.id(), "face_offset", {s + 1}, face_offset);
  h5::write_dataset(group.id(), "face_vertex_offset", {face_vertex_offset.size()}, face_vertex_offset);
  h5::write_dataset(group.id(), "face_vertices", {face_vertices.size()}, face_vertices);
  h5::write_dataset(group.id(), "face_normals", {normals.size() / 3, 3}, normals);
  h5::write_dataset(group.id(), "face_plane_offsets", {offsets.size()}, offsets);
}

void write_grains(hid_t file, const BuiltScene& built) {
  h5::Handle group = h5::create_group(file, "grains");
  const hsize_t n = built.grains.size();
  std::vector<std::int64_t> id, shape, material, generator;
  std::vector<double> mass, volume, radius, inertia;
  for (std::size_t i = 0; i < built.grains.size(); ++i) {
    const BuiltGrain& g = built.grains[i];
    id.push_back(static_cast<std::int64_t>(i));
    shape.push_back(g.shape);
    material.push_back(g.material);
    generator.push_back(g.generator);
    mass.push_back(g.mass);
    volume.push_back(g.volume);
    radius.push_back(g.bounding_radius);
    inertia.insert(inertia.end(), g.principal_inertia.begin(), g.principal_inertia.end());
  }
  h5::write_dataset(group.id(), "id", {n}, id);
  h5::write_dataset(group.id(), "shape", {n}, shape);
  h5::write_dataset(group.id(), "material", {n}, material);
  h5::write_dataset(group.id(), "generator", {n}, generator);
  h5::write_dataset(group.id(), "mass", {n}, mass);
  h5::write_dataset(group.id(), "volume", {n}, volume);
  h5::write_dataset(group.id(), "bounding_radius", {n}, radius);
  h5::write_dataset(group.id(), "principal_inertia", {n, 3}, inertia);
}

std::vector<double> flatten(const std::vector<Vector3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& x : v) out.insert(out.end(), x.begin(), x.end());
  return out;
}
std::vector<double> flatten(const std::vector<Quaternion>& v) {
  std::vector<double> out;
  out.reserve(4 * v.size());
  for (const auto& x : v) out.insert(out.end(), x.begin(), x.end());
  return out;
}

}  // namespace

RunFileWriter::RunFileWriter(const std::string& path, const RunInfo& info, const BuiltScene& built,
                             const std::vector<std::string>& fields)
    : path_(path), part_path_(path + ".part"), fields_(fields), grain_count_(built.grains.size()) {
  file_ = h5::create_file(part_path_);
  const hid_t root = file_.id();
  h5::write_attribute(root, "format", std::string("talus-run"));
  h5::write_attribute(root, "format_version", std::int64_t{1});
  h5::write_attribute(root, "talus_version", info.talus_version);
  h5::write_attribute(root, "created_utc", utc_now());
  h5::write_attribute(root, "scene", info.scene_toml);
  h5::write_attribute(root, "backend", info.backend);
  h5::write_attribute(root, "threads", info.threads);
  h5::write_attribute(root, "physics", info.physics);
  h5::write_attribute(root, "dt", info.dt);
  h5::write_attribute(root, "dt_reason", info.dt_reason);
  h5::write_attribute(root, "grain_count", static_cast<std::int64_t>(grain_count_));
  h5::write_attribute(root, "complete", std::int64_t{0});
  h5::write_attribute(root, "end_reason", std::string("running"));
  write_shapes(root, built);
  write_grains(root, built);

  const hsize_t n = grain_count_;
  frames_group_ = h5::create_group(root, "frames");
  frame_time_ = h5::ExtendibleDataset(frames_group_.id(), "time", H5T_NATIVE_DOUBLE, {}, 64);
  frame_step_ = h5::ExtendibleDataset(frames_group_.id(), "step", H5T_NATIVE_INT64, {}, 64);
  for (const std::string& field : fields_) {
    if (field == kContactForcesField) continue;
    const hsize_t width = field == "quaternion" ? 4 : 3;
    frame_fields_.emplace_back(field, h5::ExtendibleDataset(frames_group_.id(), field, H5T_NATIVE_DOUBLE, {n, width}, 1));
  }
  series_group_ = h5::create_group(root, "series");
  series_.emplace_back(series_group_.id(), "time", H5T_NATIVE_DOUBLE, std::vector<hsize_t>{}, 256);
  series_.emplace_back(series_group_.id(), "step", H5T_NATIVE_INT64, std::vector<hsize_t>{}, 256);
  for (const std::string& name : series_names())
    series_.emplace_back(series_group_.id(), name, H5T_NATIVE_DOUBLE, std::vector<hsize_t>{}, 256);
  series_.emplace_back(series_group_.id(), "pair_contacts", H5T_NATIVE_INT64, std::vector<hsize_t>{}, 256);
  series_.emplace_back(series_group_.id(), "wall_contacts", H5T_NATIVE_INT64, std::vector<hsize_t>{}, 256);
  surfaces_group_ = h5::create_group(root, "surfaces");
  contacts_ = std::find(fields_.begin(), fields_.end(), kContactForcesField) != fields_.end();
  if (contacts_) {
    contacts_group_ = h5::create_group(root, "contacts");
    contact_offset_ = h5::ExtendibleDataset(contacts_group_.id(), "frame_offset", H5T_NATIVE_INT64, {}, 256);
    contact_pairs_ = h5::ExtendibleDataset(contacts_group_.id(), "pairs", H5T_NATIVE_INT64, {2}, 1024);
    contact_force_ = h5::ExtendibleDataset(contacts_group_.id(), "force", H5T_NATIVE_DOUBLE, {3}, 1024);
    const std::int64_t zero = 0;
    contact_offset_.append(&zero, 1);
  }
}

namespace {

// Rows of a prefix of `steps` that are at most `last` and on the grid of `every`.
std::size_t kept_rows(const std::vector<std::int64_t>& steps, std::int64_t last, std::int64_t every) {
  std::size_t k = 0;
  while (k < steps.size() && steps[k] <= last && steps[k] % every == 0) ++k;
  return k;
}

}  // namespace

RunFileWriter::RunFileWriter(const std::string& path, const RunInfo& info, const std::vector<std::string>& fields,
                             const Continuation& from)
    : path_(path), part_path_(path + ".part"), fields_(fields) {
  if (from.existing != part_path_ && std::rename(from.existing.c_str(), part_path_.c_str()) != 0)
    throw std::runtime_error("cannot rename " + from.existing + " to " + part_path_ + " to continue it");
  file_ = h5::open_file(part_path_, true);
  const hid_t root = file_.id();
  if (h5::read_string_attribute(root, "format") != "talus-run")
    throw std::runtime_error(part_path_ + " is not a talus run file; resume into a new --out directory");
  // The caller checked the checkpoint against the scene; the file is that run's.
  h5::write_attribute(root, "scene", info.scene_toml);
  grain_count_ = static_cast<std::size_t>(h5::read_int_attribute(root, "grain_count"));

  frames_group_ = h5::open_group(root, "frames");
  const std::vector<std::int64_t> steps = h5::read_dataset<std::int64_t>(frames_group_.id(), "step");
  std::vector<double> times = h5::read_dataset<double>(frames_group_.id(), "time");
  const std::size_t kept = kept_rows(steps, from.resume_step, from.frame_steps);
  frame_time_ = h5::ExtendibleDataset::open(frames_group_.id(), "time", H5T_NATIVE_DOUBLE);
  frame_step_ = h5::ExtendibleDataset::open(frames_group_.id(), "step", H5T_NATIVE_INT64);
  frame_time_.truncate(kept);
  frame_step_.truncate(kept);
  for (const std::string& field : fields_) {
    if (field == kContactForcesField) continue;
    frame_fields_.emplace_back(field, h5::ExtendibleDataset::open(frames_group_.id(), field, H5T_NATIVE_DOUBLE));
    frame_fields_.back().second.truncate(kept);
  }
  contacts_ = std::find(fields_.begin(), fields_.end(), kContactForcesField) != fields_.end();
  if (contacts_) {
    contacts_group_ = h5::open_group(root, "contacts");
    const std::vector<std::int64_t> offsets = h5::read_dataset<std::int64_t>(contacts_group_.id(), "frame_offset");
    if (offsets.size() < kept + 1) throw std::runtime_error(part_path_ + ": /contacts/frame_offset is too short");
    contact_rows_ = offsets[kept];
    contact_offset_ = h5::ExtendibleDataset::open(contacts_group_.id(), "frame_offset", H5T_NATIVE_INT64);
    contact_pairs_ = h5::ExtendibleDataset::open(contacts_group_.id(), "pairs", H5T_NATIVE_INT64);
    contact_force_ = h5::ExtendibleDataset::open(contacts_group_.id(), "force", H5T_NATIVE_DOUBLE);
    contact_offset_.truncate(kept + 1);
    contact_pairs_.truncate(static_cast<hsize_t>(contact_rows_));
    contact_force_.truncate(static_cast<hsize_t>(contact_rows_));
  }
  frames_ = static_cast<std::int64_t>(kept);
  frame_times_.assign(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(kept));
  last_frame_step_ = kept > 0 ? steps[kept - 1] : -1;

  series_group_ = h5::open_group(root, "series");
  const std::vector<std::int64_t> series_steps = h5::read_dataset<std::int64_t>(series_group_.id(), "step");
  const std::size_t kept_series = kept_rows(series_steps, from.resume_step, from.series_steps);
  std::vector<std::pair<std::string, hid_t>> columns{{"time", H5T_NATIVE_DOUBLE}, {"step", H5T_NATIVE_INT64}};
  for (const std::string& name : series_names()) columns.emplace_back(name, H5T_NATIVE_DOUBLE);
  columns.emplace_back("pair_contacts", H5T_NATIVE_INT64);
  columns.emplace_back("wall_contacts", H5T_NATIVE_INT64);
  for (const auto& [name, type] : columns) {
    series_.push_back(h5::ExtendibleDataset::open(series_group_.id(), name, type));
    series_.back().truncate(kept_series);
  }
  const auto has = [](hid_t group, const std::string& name) {
    const std::vector<std::string> names = h5::member_names(group);
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  if ((has_wall_pose_ = has(frames_group_.id(), "wall_pose"))) {
    wall_pose_ = h5::ExtendibleDataset::open(frames_group_.id(), "wall_pose", H5T_NATIVE_DOUBLE);
    wall_pose_.truncate(kept);
  }
  if ((has_wall_load_ = has(series_group_.id(), "wall_load"))) {
    wall_load_ = h5::ExtendibleDataset::open(series_group_.id(), "wall_load", H5T_NATIVE_DOUBLE);
    wall_load_.truncate(kept_series);
  }

  surfaces_group_ = h5::open_group(root, "surfaces");
  for (const std::string& name : h5::member_names(surfaces_group_.id())) {
    h5::Handle group = h5::open_group(surfaces_group_.id(), name);
    SurfaceFrameRecord record;
    record.frame = h5::read_int_attribute(group.id(), "frame");
    if (record.frame >= frames_) {
      group.close();
      h5::remove_link(surfaces_group_.id(), name);
      continue;
    }
    record.time = h5::read_double_attribute(group.id(), "time");
    std::vector<hsize_t> dims;
    h5::read_dataset<std::int64_t>(group.id(), "grain", &dims);
    record.triangle_count = static_cast<std::int64_t>(dims.empty() ? 0 : dims[0]);
    h5::read_dataset<double>(group.id(), "points", &dims);
    record.point_count = static_cast<std::int64_t>(dims.empty() ? 0 : dims[0]);
    surfaces_.push_back(record);
  }
  std::sort(surfaces_.begin(), surfaces_.end(),
            [](const SurfaceFrameRecord& a, const SurfaceFrameRecord& b) { return a.frame < b.frame; });

  h5::write_attribute(root, "complete", std::int64_t{0});
  h5::write_attribute(root, "end_reason", std::string("running"));
  h5::write_attribute(root, "resumed_at_step", from.resume_step);
  const std::int64_t resumes = H5Aexists(root, "resume_count") > 0 ? h5::read_int_attribute(root, "resume_count") : 0;
  h5::write_attribute(root, "resume_count", resumes + 1);
}

RunFileWriter::~RunFileWriter() {
  if (finished_) return;
  try {
    finish(false, "abandoned: the writer was destroyed before the run finished");
  } catch (...) {
    // A destructor must not throw; the .part file stays for inspection.
  }
}

namespace {

// One row [wall][6] of a per-wall dataset, made at its first row (a run
// without such rows has none); `rows` empty appends nothing.
void append_wall_row(hid_t group, const char* name, const std::vector<std::array<double, 6>>& rows, hsize_t chunk,
                     h5::ExtendibleDataset& dataset, bool& made) {
  if (rows.empty()) return;
  if (!made) {
    dataset = h5::ExtendibleDataset(group, name, H5T_NATIVE_DOUBLE, {rows.size(), 6}, chunk);
    made = true;
  }
  dataset.append(rows.data(), 1);
}

}  // namespace

void RunFileWriter::append_frame(const GrainFrame& frame) {
  if (frame.position.size() != grain_count_) throw std::invalid_argument("run.h5: a frame has the wrong grain count");
  frame_time_.append(&frame.time, 1);
  frame_step_.append(&frame.step, 1);
  for (auto& [field, dataset] : frame_fields_) {
    std::vector<double> data;
    if (field == "position") data = flatten(frame.position);
    else if (field == "quaternion") data = flatten(frame.orientation);
    else if (field == "velocity") data = flatten(frame.velocity);
    else if (field == "angular_velocity") data = flatten(frame.angular_velocity);
    dataset.append(data.data(), 1);
  }
  if (contacts_) {
    if (frame.contact_pairs.size() != frame.contact_forces.size())
      throw std::invalid_argument("run.h5: a frame's contact pairs and forces differ in number");
    const hsize_t c = frame.contact_pairs.size();
    contact_pairs_.append(frame.contact_pairs.data(), c);
    contact_force_.append(frame.contact_forces.data(), c);
    contact_rows_ += static_cast<std::int64_t>(c);
    contact_offset_.append(&contact_rows_, 1);
  }
  append_wall_row(frames_group_.id(), "wall_pose", frame.wall_poses, 64, wall_pose_, has_wall_pose_);
  frame_times_.push_back(frame.time);
  last_frame_step_ = frame.step;
  ++frames_;
}

void RunFileWriter::append_series(const SeriesSample& s) {
  const double values[] = {s.kinetic_translational, s.kinetic_rotational, s.potential_gravitational, s.elastic,
                           s.dissipated_damping,    s.dissipated_friction, s.max_speed,              s.max_overlap};
  series_[0].append(&s.time, 1);
  series_[1].append(&s.step, 1);
  for (std::size_t k = 0; k < series_names().size(); ++k) series_[2 + k].append(&values[k], 1);
  series_[2 + series_names().size()].append(&s.pair_contacts, 1);
  series_[3 + series_names().size()].append(&s.wall_contacts, 1);
  append_wall_row(series_group_.id(), "wall_load", s.wall_loads, 256, wall_load_, has_wall_load_);
}

void RunFileWriter::write_surfaces(const BuiltScene& built, const GrainFrame& frame) {
  if (frames_ == 0) throw std::logic_error("run.h5: surfaces are written for an appended frame");
  SurfaceMesh mesh;
  for (std::size_t i = 0; i < built.grains.size(); ++i)
    append_grain_surface(built.shapes[static_cast<std::size_t>(built.grains[i].shape)], frame.position[i],
                         frame.orientation[i], static_cast<std::int64_t>(i), mesh);
  SurfaceFrameRecord record;
  record.frame = frames_ - 1;
  record.time = frame.time;
  record.point_count = static_cast<std::int64_t>(mesh.points.size() / 3);
  record.triangle_count = static_cast<std::int64_t>(mesh.grain.size());
  h5::Handle group = h5::create_group(surfaces_group_.id(), "frame_" + std::to_string(record.frame));
  h5::write_attribute(group.id(), "time", frame.time);
  h5::write_attribute(group.id(), "frame", record.frame);
  h5::write_dataset(group.id(), "points", {mesh.points.size() / 3, 3}, mesh.points);
  h5::write_dataset(group.id(), "triangles", {mesh.grain.size(), 3}, mesh.triangles);
  h5::write_dataset(group.id(), "grain", {mesh.grain.size()}, mesh.grain);
  surfaces_.push_back(record);
}

void RunFileWriter::flush() {
  if (H5Fflush(file_.id(), H5F_SCOPE_GLOBAL) < 0) throw h5::H5Error("HDF5: cannot flush " + part_path_);
}

void RunFileWriter::finish(bool complete, const std::string& end_reason) {
  if (finished_) return;
  finished_ = true;
  h5::write_attribute(file_.id(), "complete", std::int64_t{complete ? 1 : 0});
  h5::write_attribute(file_.id(), "end_reason", end_reason);
  h5::write_attribute(file_.id(), "frame_count", frames_);
  h5::write_attribute(file_.id(), "finished_utc", utc_now());
  frame_fields_.clear();
  series_.clear();
  frame_time_ = h5::ExtendibleDataset();
  frame_step_ = h5::ExtendibleDataset();
  contact_offset_ = h5::ExtendibleDataset();
  contact_pairs_ = h5::ExtendibleDataset();
  contact_force_ = h5::ExtendibleDataset();
  contacts_group_.close();
  frames_group_.close();
  series_group_.close();
  surfaces_group_.close();
  if (H5Fclose(file_.release()) < 0) throw h5::H5Error("HDF5: cannot close " + part_path_);
  if (std::rename(part_path_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error("cannot rename " + part_path_ + " to " + path_);
}


}  // namespace talus::io
