#include "core/packing_report.hpp"

#include <kernels/constants.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace talus::core {

PackingReport make_packing_report(const Packing& packing) {
  PackingReport r;
  r.cell_count = packing.cell_count;
  r.rejected_count = static_cast<int>(packing.rejected.size());
  r.removed_count = packing.removed_count;
  r.grain_count = static_cast<int>(packing.grains.size());
  r.prism_volume = packing.prism_volume;
  if (packing.grains.empty()) return r;
  double volume = 0.0, dsum = 0.0, dsq = 0.0, bytes = 0.0;
  double nv = 0.0, ne = 0.0, nf = 0.0;
  double shortest = INFINITY;
  for (const Grain& g : packing.grains) {
    volume += g.mass.volume;
    const double deq = std::cbrt(6.0 * g.mass.volume / kPi);
    dsum += deq;
    dsq += deq * deq;
    const int v = static_cast<int>(g.shape.vertices.size());
    const int e = static_cast<int>(g.shape.edges.size());
    const int f = static_cast<int>(g.shape.faces.size());
    nv += v;
    ne += e;
    nf += f;
    r.vertices_max = std::max(r.vertices_max, v);
    r.edges_max = std::max(r.edges_max, e);
    r.faces_max = std::max(r.faces_max, f);
    for (const auto& edge : g.shape.edges)
      shortest = std::min(shortest, (g.shape.vertices[edge[0]] - g.shape.vertices[edge[1]]).norm());
    bytes += static_cast<double>(sizeof(Grain) - sizeof(Shape) + shape_memory_bytes(g.shape));
  }
  const double n = static_cast<double>(packing.grains.size());
  r.solid_fraction = volume / packing.prism_volume;
  r.equivalent_diameter_mean = dsum / n;
  r.equivalent_diameter_std = std::sqrt(std::max(0.0, dsq / n - r.equivalent_diameter_mean * r.equivalent_diameter_mean));
  r.vertices_mean = nv / n;
  r.edges_mean = ne / n;
  r.faces_mean = nf / n;
  r.memory_per_grain_bytes = bytes / n;
  r.shortest_edge = std::isfinite(shortest) ? shortest : 0.0;
  return r;
}

std::string format_packing_report(const PackingReport& r) {
  std::ostringstream s;
  s << "cells " << r.cell_count << ", rejected " << r.rejected_count << ", removed " << r.removed_count
    << ", grains " << r.grain_count << "\n"
    << "solid fraction " << r.solid_fraction << " (prism volume " << r.prism_volume << " m^3)\n"
    << "equivalent diameter mean " << r.equivalent_diameter_mean << " m, std " << r.equivalent_diameter_std << " m\n"
    << "per grain: vertices mean " << r.vertices_mean << " max " << r.vertices_max << ", edges mean " << r.edges_mean
    << " max " << r.edges_max << ", faces mean " << r.faces_mean << " max " << r.faces_max << "\n"
    << "shortest core edge " << r.shortest_edge << " m\n"
    << "host memory per grain " << r.memory_per_grain_bytes << " bytes\n";
  return s.str();
}

}  // namespace talus::core
