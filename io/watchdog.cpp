// The run's watchdog (io/watchdog.hpp).
#include "io/watchdog.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace talus::io {

namespace {

std::string list_of(const std::vector<long>& grains) {
  std::string out;
  for (std::size_t k = 0; k < grains.size(); ++k) out += (k ? ", " : "") + std::to_string(grains[k]);
  return out;
}

bool finite3(const Vector3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
double norm(const Vector3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// The `count` fastest grains, fastest first.
std::vector<long> fastest(const GrainFrame& frame, std::size_t count) {
  std::vector<long> order(frame.velocity.size());
  std::iota(order.begin(), order.end(), 0L);
  const std::size_t n = std::min(count, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n), order.end(), [&](long a, long b) {
    return norm(frame.velocity[static_cast<std::size_t>(a)]) > norm(frame.velocity[static_cast<std::size_t>(b)]);
  });
  order.resize(n);
  return order;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

}  // namespace

RunUnstable::RunUnstable(const Instability& i, long step, double time)
    : std::runtime_error("the run went unstable at step " + std::to_string(step) + " (t = " + number(time) +
                         " s): " + i.what + (i.grains.empty() ? "" : "; grains " + list_of(i.grains)) + ". " + i.hint),
      instability_(i) {}

double Watchdog::dissipated_since_start(const EnergyReport& now) const {
  return std::max(0.0, static_cast<double>((now.dissipated_damping - start_.dissipated_damping) +
                                           (now.dissipated_friction - start_.dissipated_friction)));
}

Watchdog::Watchdog(const EnergyReport& start, double smallest_sphero_radius)
    : start_(start), smallest_sphero_radius_(smallest_sphero_radius) {}

Watchdog::Finding Watchdog::assess(const EnergyReport& now) const {
  if (!std::isfinite(now.kinetic()) || !std::isfinite(now.gravitational_potential) || !std::isfinite(now.elastic) ||
      !std::isfinite(now.max_speed) || !std::isfinite(now.max_overlap))
    return Finding::NonFinite;
  if (smallest_sphero_radius_ > 0 && now.max_overlap >= kMaxOverlapRatio * smallest_sphero_radius_)
    return Finding::Overlap;
  const double gravity_work = std::max(0.0, static_cast<double>(start_.gravitational_potential - now.gravitational_potential));
  const double available = start_.kinetic() + start_.elastic + gravity_work + wall_work_;
  // A floor of round-off on the potential energy, for a scene that starts at rest with nothing to give.
  const double floor = 1e-9 * std::fabs(static_cast<double>(start_.gravitational_potential)) + 1e-300;
  if (now.kinetic() + now.elastic + dissipated_since_start(now) > kEnergyFactor * available + floor)
    return Finding::Energy;
  return Finding::None;
}

Instability Watchdog::describe(Finding f, const EnergyReport& now, const GrainFrame& frame) const {
  Instability i;
  switch (f) {
    case Finding::NonFinite: {
      for (std::size_t g = 0; g < frame.position.size() && i.grains.size() < 5; ++g)
        if (!finite3(frame.position[g]) || !finite3(frame.velocity[g]) ||
            (g < frame.angular_velocity.size() && !finite3(frame.angular_velocity[g])))
          i.grains.push_back(static_cast<long>(g));
      i.what = "the state is not finite (NaN or infinite " +
               std::string(i.grains.empty() ? "energy" : "position, velocity or angular velocity") + ")";
      i.hint = "The time step is too large for the stiffest contacts (lower simulation.safety_factor or "
               "simulation.dt), or the input places grains on top of each other";
      break;
    }
    case Finding::Overlap: {
      i.what = "a contact overlaps by " + number(now.max_overlap) + " m, at least " + number(kMaxOverlapRatio) +
               " times the smallest sphero-radius " + number(smallest_sphero_radius_) +
               " m: the grains' cores meet";
      // The pair pressed hardest: the deepest overlap where the stiffness is one.
      std::size_t deepest = frame.contact_forces.size();
      for (std::size_t k = 0; k < frame.contact_forces.size(); ++k)
        if (deepest == frame.contact_forces.size() || norm(frame.contact_forces[k]) > norm(frame.contact_forces[deepest]))
          deepest = k;
      if (deepest < frame.contact_pairs.size())
        i.grains = {static_cast<long>(frame.contact_pairs[deepest][0]), static_cast<long>(frame.contact_pairs[deepest][1])};
      else
        i.grains = fastest(frame, 3);
      i.hint = "The input places grains overlapping, or the contacts are too soft for the load (raise "
               "normal_stiffness) or the time step too large (lower simulation.safety_factor); the grains named "
               "are the pair pressed hardest (or, against a wall, the fastest)";
      break;
    }
    case Finding::Energy: {
      const double gravity_work =
          std::max(0.0, static_cast<double>(start_.gravitational_potential - now.gravitational_potential));
      const double dissipated = dissipated_since_start(now);
      i.what = "kinetic plus elastic energy " + number(now.kinetic() + now.elastic) + " J" +
               (dissipated > 0 ? ", with the " + number(dissipated) + " J damping and friction are counted to "
                                 "have dissipated since the start," : "") + " is more than " +
               number(kEnergyFactor) + " times what the run had to give (" +
               number(start_.kinetic() + start_.elastic + gravity_work + wall_work_) +
               " J: its kinetic and elastic energy at the start and the work of gravity" +
               (wall_work_ > 0 ? " and of the moving walls" : "") + " since)";
      i.grains = fastest(frame, 3);
      i.hint = "Energy from nowhere comes from an unstable step: lower simulation.safety_factor (or simulation.dt), "
               "or, where simulation.dt_mass scales dt by a heavier grain than the lightest, set dt_mass = "
               "\"lightest\" (a Voronoi packing's slivers need it); the grains named are the fastest";
      break;
    }
    case Finding::None: break;
  }
  return i;
}

Instability left_domain(const std::string& engine_message, long grain) {
  Instability i;
  i.what = engine_message;
  if (grain >= 0) i.grains.push_back(grain);
  i.hint = "A grain flung out fast points to an unstable step (lower simulation.safety_factor); one that falls or "
           "rolls out needs a larger domain or walls";
  return i;
}

double wall_power(const std::vector<RigidWall>& walls, const std::vector<WallLoad>& loads) {
  double power = 0;
  for (std::size_t k = 0; k < walls.size() && k < loads.size(); ++k) {
    const RigidWall& w = walls[k];
    if (!w.moving) continue;
    const Vec3 about_pivot = loads[k].torque + cross(w.point - w.pivot, loads[k].force);
    power -= dot(w.velocity, loads[k].force) + dot(w.angular_velocity, about_pivot);
  }
  return power;
}

}  // namespace talus::io
