#pragma once
// How deep the fastest impact a scene can hold presses into a contact, and
// the time step below which it cannot carry a grain's core through.
//
// A linear spring stops a body of mass m arriving at speed v within the
// overlap v sqrt(m / Kn) (damping only shortens it). A grain's core reaches a
// wall when the overlap equals its sphero-radius r, another core when it
// equals r_a + r_b; past that the contact normal is lost and the grain goes
// through. The first step of a contact may add up to v dt to the spring's
// overlap, so a contact holds while depth + v dt < r. The speed is bounded by
// the scene's initial speeds (with each grain's spin at its bounding radius)
// plus free fall across the domain's height along gravity, plus the fastest
// moving wall's surface anywhere in the domain: conservative.
// The struct is host-only (io's scene summary carries it); the bound itself
// is computed in talus_core.
#include <cmath>
#include <cstdio>
#include <string>

namespace talus {

struct SceneDescription;

struct ImpactBound {
  double speed = 0;          // m/s, the largest a grain can reach (initial + free fall)
  double depth = 0;          // m, deepest spring overlap at that speed, over every contact law
  double sphero_radius = 0;  // m, what that contact may overlap before the cores meet (r or r_a + r_b)
  double stiffness = 0;      // N/m, the contact law's normal stiffness of that worst case
  double mass = 0;           // kg, the (reduced) mass pressed into it
  bool wall = false;         // the worst case is a grain on a wall
  // Largest dt with depth + speed dt <= sphero_radius: 0 when the springs
  // alone are too soft (depth >= sphero_radius), infinite for a scene at rest
  // without gravity.
  double time_step_limit = 0;

  bool too_soft() const { return depth >= sphero_radius; }
  // Whether `dt` would let the fastest impact through. Never where the
  // springs alone are too soft: no dt helps there (inspect says so).
  bool refuses(double dt) const { return !too_soft() && dt > time_step_limit; }
  // The normal stiffness the worst contact law needs so that depth is half
  // its sphero-radius: m (2 v / r)^2.
  double stiffness_needed() const {
    return sphero_radius > 0 ? mass * std::pow(2 * speed / sphero_radius, 2) : 0;
  }
  // One sentence with the numbers, for messages.
  std::string describe() const {
    char text[400];
    std::snprintf(text, sizeof text,
                  "a grain can reach %.3g m/s (its initial speed plus free fall across the domain); on the softest "
                  "%s contact (Kn %.3g N/m, mass %.3g kg) that presses the contact %.3g m deep, of the %.3g m before "
                  "the cores meet",
                  speed, wall ? "grain-wall" : "grain-grain", stiffness, mass, depth, sphero_radius);
    return text;
  }
};

ImpactBound impact_bound(const SceneDescription& scene);

}  // namespace talus
