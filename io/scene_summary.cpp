#include "io/scene_summary.hpp"

#include "io/json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "io/scene_schema.hpp"

namespace talus::io {

std::int64_t planned_steps(const Scene& scene, double dt) {
  const double end = scene.simulation.end == EndCondition::Duration ? scene.simulation.duration
                                                                    : scene.simulation.max_duration;
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(end / dt)));
}

SceneSummary summarize(const Scene& scene, const BuiltScene& built) {
  SceneSummary s;
  s.source = scene.source;
  s.grains = static_cast<std::int64_t>(built.grains.size());
  s.shapes = static_cast<std::int64_t>(built.shapes.size());
  s.total_mass = built.total_mass;
  s.solid_volume = built.solid_volume;
  s.lo = built.lo;
  s.hi = built.hi;
  if (scene.domain.lo) s.domain_lo = *scene.domain.lo;
  if (scene.domain.hi) s.domain_hi = *scene.domain.hi;
  s.periodic = scene.domain.periodic;

  ShapeStatistics& st = s.shape_statistics;
  double vertices = 0, edges = 0, faces = 0;
  st.sphero_radius_min = std::numeric_limits<double>::infinity();
  for (const core::Shape& shape : built.shapes) {
    st.sphero_radius_min = std::min(st.sphero_radius_min, shape.sphero_radius);
    st.sphero_radius_max = std::max(st.sphero_radius_max, shape.sphero_radius);
    if (shape.is_sphere()) {
      ++st.spheres;
      continue;
    }
    ++st.polyhedra;
    vertices += static_cast<double>(shape.vertices.size());
    edges += static_cast<double>(shape.edges.size());
    faces += static_cast<double>(shape.faces.size());
    st.vertices_max = std::max<std::int64_t>(st.vertices_max, static_cast<std::int64_t>(shape.vertices.size()));
    st.edges_max = std::max<std::int64_t>(st.edges_max, static_cast<std::int64_t>(shape.edges.size()));
    st.faces_max = std::max<std::int64_t>(st.faces_max, static_cast<std::int64_t>(shape.faces.size()));
  }
  if (built.shapes.empty()) st.sphero_radius_min = 0;
  if (st.polyhedra > 0) {
    st.vertices_mean = vertices / static_cast<double>(st.polyhedra);
    st.edges_mean = edges / static_cast<double>(st.polyhedra);
    st.faces_mean = faces / static_cast<double>(st.polyhedra);
  }
  st.bounding_radius_min = std::numeric_limits<double>::infinity();
  for (const BuiltGrain& g : built.grains) {
    st.bounding_radius_min = std::min(st.bounding_radius_min, g.bounding_radius);
    st.bounding_radius_max = std::max(st.bounding_radius_max, g.bounding_radius);
  }
  if (built.grains.empty()) st.bounding_radius_min = 0;

  for (const GeneratorReport& g : built.generators) {
    GeneratorSummary gs;
    gs.name = g.name;
    gs.cells = g.packing.cell_count;
    gs.rejected = g.packing.rejected_count;
    gs.removed = g.packing.removed_count;
    gs.grains = g.packing.grain_count;
    gs.prism_volume = g.packing.prism_volume;
    gs.solid_fraction = g.packing.solid_fraction;
    gs.equivalent_diameter_mean = g.packing.equivalent_diameter_mean;
    gs.equivalent_diameter_std = g.packing.equivalent_diameter_std;
    s.generators.push_back(gs);
  }
  for (const FillReport& f : built.fills)
    s.fills.push_back({f.name, f.grains, f.region_volume, f.solid_volume / f.region_volume});
  s.dt = built.time_step.dt;
  s.time_scale = built.time_step.time_scale;
  s.stability_limit = built.time_step.stability_limit;
  s.impact = built.time_step.impact;
  s.dt_reason = built.time_step.reason;
  if (scene.simulation.end == EndCondition::Duration) {
    s.end = "duration " + schema::format_number(scene.simulation.duration) + " s";
  } else {
    s.end = "rest (kinetic energy < " + schema::format_number(scene.simulation.rest_kinetic_energy_ratio) +
            " of its peak), at most " + schema::format_number(scene.simulation.max_duration) + " s";
  }
  s.steps = planned_steps(scene, s.dt);
  const std::int64_t frame_steps =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(scene.output.frame_interval / s.dt)));
  s.frames = 1 + s.steps / frame_steps + (s.steps % frame_steps != 0 ? 1 : 0);
  s.device_bytes = estimated_device_bytes(scene, built);
  s.feature_pairs_per_grain = scene.simulation.feature_pairs_per_grain;
  return s;
}

namespace {

std::string g(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

std::string mib(double bytes) { return g(bytes / (1024.0 * 1024.0)) + " MiB"; }

std::string vec(const Vector3& v) { return "(" + g(v[0]) + ", " + g(v[1]) + ", " + g(v[2]) + ")"; }

std::string json_number(double v) { return std::isfinite(v) ? schema::format_number(v) : "null"; }

std::string json_vec(const Vector3& v) {
  return "[" + json_number(v[0]) + ", " + json_number(v[1]) + ", " + json_number(v[2]) + "]";
}

}  // namespace

std::string format_summary(const SceneSummary& s, const std::string& backend, std::int64_t threads) {
  std::ostringstream out;
  const ShapeStatistics& st = s.shape_statistics;
  out << "scene      " << s.source << "\n"
      << "grains     " << s.grains << " (" << st.polyhedra << " sphero-polyhedra, " << st.spheres
      << " sphere shapes), " << s.shapes << " shapes\n";
  if (st.polyhedra > 0)
    out << "features   vertices " << g(st.vertices_mean) << " mean / " << st.vertices_max << " max, edges "
        << g(st.edges_mean) << " / " << st.edges_max << ", faces " << g(st.faces_mean) << " / " << st.faces_max
        << "\n";
  out << "radii      bounding " << g(st.bounding_radius_min) << " to " << g(st.bounding_radius_max)
      << " m, sphero " << g(st.sphero_radius_min) << " to " << g(st.sphero_radius_max) << " m\n"
      << "mass       " << g(s.total_mass) << " kg, solid volume " << g(s.solid_volume) << " m^3\n"
      << "bounds     " << vec(s.lo) << " to " << vec(s.hi) << " m\n"
      << "domain     " << vec(s.domain_lo) << " to " << vec(s.domain_hi) << " m";
  for (std::size_t a = 0; a < s.periodic.size(); ++a) out << (a ? ", " : ", periodic in ") << s.periodic[a];
  out << "\n";
  for (const GeneratorSummary& gs : s.generators)
    out << "column     " << gs.name << ": " << gs.cells << " cells, " << gs.rejected << " rejected, " << gs.removed
        << " removed, " << gs.grains << " grains, solid fraction " << g(gs.solid_fraction) << ", d_eq "
        << g(gs.equivalent_diameter_mean) << " +- " << g(gs.equivalent_diameter_std) << " m\n";
  for (const FillSummary& f : s.fills)
    out << "fill       " << f.name << ": " << f.grains << " grains, solid fraction " << g(f.solid_fraction)
        << " of the region's " << g(f.region_volume) << " m^3\n";
  out << "dt         " << g(s.dt) << " s (" << s.dt_reason << "; one-contact limit " << g(s.stability_limit)
      << " s)\n"
      << "impact     up to " << g(s.impact.speed) << " m/s: " << g(s.impact.depth) << " m deep into the softest "
      << (s.impact.wall ? "wall" : "grain") << " contact, of the " << g(s.impact.sphero_radius)
      << " m before cores meet; "
      << (s.impact.too_soft() ? "too soft for one contact to stop it (Kn " + g(s.impact.stiffness_needed()) +
                                    " N/m would): a grain landing on one vertex or edge may reach its core"
                              : "dt limit " + g(s.impact.time_step_limit) + " s")
      << "\n"
      << "end        " << s.end << ": " << s.steps << " steps" << (s.end.rfind("rest", 0) == 0 ? " at most" : "")
      << ", " << s.frames << " frames\n"
      << "backend    " << backend << ", " << threads << " threads\n"
      << "memory     about " << mib(s.device_bytes) << " of " << (backend == "OpenMP" || backend == "Serial" ? "host" : "device")
      << " memory for the run (state, pair buffers, shapes"
      << (st.polyhedra > 0 ? ", " + std::to_string(s.feature_pairs_per_grain) +
                                 " feature pair slots per grain, grown to a quarter more than a listing needs"
                           : std::string())
      << ")\n";
  if (const auto& l = s.first_listing) {
    const double n = static_cast<double>(std::max<std::int64_t>(l->grains, 1));
    out << "listing    at the packing (measured in " << g(l->seconds) << " s): " << l->candidate_pairs
        << " candidate pairs (" << g(l->candidate_pairs / n) << " per grain)";
    if (st.polyhedra > 0)
      out << ", " << l->listed_feature_pairs << " feature pairs listed (" << g(l->listed_feature_pairs / n)
          << " per grain) in " << l->feature_pair_slots << " slots";
    out << "; memory with it about " << mib(l->device_bytes) << " (a flow that touches more pairs lists more)\n";
  }
  return out.str();
}

std::string format_summary_json(const SceneSummary& s) {
  const ShapeStatistics& st = s.shape_statistics;
  std::ostringstream out;
  out << "{\n"
      << "  \"scene\": " << json_string(s.source) << ",\n"
      << "  \"grains\": " << s.grains << ",\n"
      << "  \"shapes\": " << s.shapes << ",\n"
      << "  \"total_mass\": " << json_number(s.total_mass) << ",\n"
      << "  \"solid_volume\": " << json_number(s.solid_volume) << ",\n"
      << "  \"bounding_box\": {\"lo\": " << json_vec(s.lo) << ", \"hi\": " << json_vec(s.hi) << "},\n"
      << "  \"domain\": {\"lo\": " << json_vec(s.domain_lo) << ", \"hi\": " << json_vec(s.domain_hi) << "},\n"
      << "  \"shape_statistics\": {\"polyhedra\": " << st.polyhedra << ", \"spheres\": " << st.spheres
      << ", \"vertices_mean\": " << json_number(st.vertices_mean) << ", \"vertices_max\": " << st.vertices_max
      << ", \"edges_mean\": " << json_number(st.edges_mean) << ", \"edges_max\": " << st.edges_max
      << ", \"faces_mean\": " << json_number(st.faces_mean) << ", \"faces_max\": " << st.faces_max
      << ", \"sphero_radius_min\": " << json_number(st.sphero_radius_min)
      << ", \"sphero_radius_max\": " << json_number(st.sphero_radius_max)
      << ", \"bounding_radius_min\": " << json_number(st.bounding_radius_min)
      << ", \"bounding_radius_max\": " << json_number(st.bounding_radius_max) << "},\n"
      << "  \"generators\": [";
  for (std::size_t i = 0; i < s.generators.size(); ++i) {
    const GeneratorSummary& gs = s.generators[i];
    out << (i ? ", " : "") << "{\"name\": " << json_string(gs.name) << ", \"cells\": " << gs.cells
        << ", \"rejected\": " << gs.rejected << ", \"removed\": " << gs.removed << ", \"grains\": " << gs.grains
        << ", \"prism_volume\": " << json_number(gs.prism_volume)
        << ", \"solid_fraction\": " << json_number(gs.solid_fraction)
        << ", \"equivalent_diameter_mean\": " << json_number(gs.equivalent_diameter_mean)
        << ", \"equivalent_diameter_std\": " << json_number(gs.equivalent_diameter_std) << "}";
  }
  out << "],\n"
      << "  \"fills\": [";
  for (std::size_t i = 0; i < s.fills.size(); ++i)
    out << (i ? ", " : "") << "{\"name\": " << json_string(s.fills[i].name) << ", \"grains\": " << s.fills[i].grains
        << ", \"region_volume\": " << json_number(s.fills[i].region_volume)
        << ", \"solid_fraction\": " << json_number(s.fills[i].solid_fraction) << "}";
  out << "],\n"
      << "  \"dt\": " << json_number(s.dt) << ",\n"
      << "  \"dt_reason\": " << json_string(s.dt_reason) << ",\n"
      << "  \"time_scale\": " << json_number(s.time_scale) << ",\n"
      << "  \"stability_limit\": " << json_number(s.stability_limit) << ",\n"
      << "  \"impact\": {\"speed\": " << json_number(s.impact.speed) << ", \"depth\": " << json_number(s.impact.depth)
      << ", \"sphero_radius\": " << json_number(s.impact.sphero_radius)
      << ", \"time_step_limit\": " << json_number(s.impact.time_step_limit)
      << ", \"too_soft\": " << (s.impact.too_soft() ? "true" : "false") << "},\n"
      << "  \"end\": " << json_string(s.end) << ",\n"
      << "  \"steps\": " << s.steps << ",\n"
      << "  \"frames\": " << s.frames << ",\n"
      << "  \"memory_bytes\": {\"OpenMP\": " << json_number(s.device_bytes) << ", \"Cuda\": "
      << json_number(s.device_bytes) << ", \"HIP\": " << json_number(s.device_bytes) << "},\n"
      << "  \"feature_pair_slots_per_grain\": " << s.feature_pairs_per_grain << ",\n"
      << "  \"predicted_wall_seconds\": "
      << (s.cost_known ? "{\"low\": " + json_number(s.cost_low_seconds) + ", \"high\": " +
                             json_number(s.cost_high_seconds) + "}"
                       : std::string("null"))
      << ",\n"
      << "  \"cost\": " << json_string(s.cost) << ",\n"
      << "  \"first_listing\": ";
  if (const auto& l = s.first_listing) {
    out << "{\"candidate_pairs\": " << l->candidate_pairs << ", \"listed_feature_pairs\": " << l->listed_feature_pairs
        << ", \"feature_pair_slots\": " << l->feature_pair_slots << ", \"seconds\": " << json_number(l->seconds)
        << ", \"memory_bytes\": " << json_number(l->device_bytes) << "}";
  } else {
    out << "null";
  }
  out << "\n}\n";
  return out.str();
}

}  // namespace talus::io
