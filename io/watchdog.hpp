#pragma once
// The run's watchdog: a run that has gone wrong stops at once rather than
// writing nonsense. Checked at every energy sample and before every
// checkpoint, so a checkpoint on disk always holds a state that passed:
//   - non-finite state: a position, velocity or energy is NaN or infinite;
//   - cores meeting: the deepest contact overlap reaches kMaxOverlapRatio
//     times the smallest sphero-radius (a sphere's: its radius), twice it
//     being where two grains' cores meet (the overlap is 2 r less the cores'
//     distance) and the contact normal is lost;
//   - energy from nowhere: kinetic plus elastic energy, plus what damping
//     and friction are counted to have dissipated since the start (where
//     the run keeps that account), exceeds kEnergyFactor times what the run
//     had to give (the kinetic and elastic energy at its start plus the
//     work gravity and moving walls have done since), which only an
//     unstable step can produce (a dashpot stepped too coarsely on the
//     lightest grains shows it first in what it dissipates);
//   - a grain leaving the domain (the engine's GrainLeftDomain).
// Each finding names the step, the time, the grains and a hint.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <kernels/energy.hpp>
#include <kernels/rigid_wall.hpp>
#include <kernels/wall_load.hpp>

#include "io/h5_writer.hpp"

namespace talus::io {

inline constexpr double kMaxOverlapRatio = 2.0;
inline constexpr double kEnergyFactor = 2.0;

struct Instability {
  std::string what;         // what went wrong, with the numbers
  std::vector<long> grains;  // the grains it concerns (at most a few)
  std::string hint;         // what to change
};

// A run stopped by its watchdog: the message names the step, the time, the
// grains and the hint.
class RunUnstable : public std::runtime_error {
 public:
  RunUnstable(const Instability& instability, long step, double time);
  const Instability& instability() const { return instability_; }

 private:
  Instability instability_;
};

class Watchdog {
 public:
  // `start`: the energy where the run starts (its release, or the resumed
  // state); `smallest_sphero_radius` of the scene's shapes.
  Watchdog(const EnergyReport& start, double smallest_sphero_radius);
  // The finding, if any. `frame` (a host copy of the state) is asked for
  // only when something is wrong, to name the grains.
  // Work moving walls have done on the grains since the start (the driver
  // integrates their power over the series samples: wall_power).
  void add_wall_work(double joules) { wall_work_ += joules; }
  template <class FrameOf>
  std::optional<Instability> check(const EnergyReport& now, FrameOf&& frame_of) const {
    const Finding f = assess(now);
    if (f == Finding::None) return std::nullopt;
    return describe(f, now, frame_of());
  }

 private:
  enum class Finding { None, NonFinite, Overlap, Energy };
  Finding assess(const EnergyReport& now) const;
  double dissipated_since_start(const EnergyReport& now) const;  // damping and friction, J (bookkeeping on)
  Instability describe(Finding f, const EnergyReport& now, const GrainFrame& frame) const;
  EnergyReport start_;
  double smallest_sphero_radius_;
  double wall_work_ = 0;
};

// The power the walls put into the grains, from their loads (about each
// wall's point) and their motion: -(V . F + omega . (T + (point - pivot) x F)).
double wall_power(const std::vector<RigidWall>& walls, const std::vector<WallLoad>& loads);

// A grain outside the domain, as a finding.
Instability left_domain(const std::string& engine_message, long grain);

}  // namespace talus::io
