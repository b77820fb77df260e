#pragma once
// Energy and contact diagnostics, reduced at output intervals (never needed by
// the step itself). The balance that must close:
//   kinetic (translation + rotation) + gravitational potential + elastic
//   + dissipated (damping + friction) = constant,
// up to the integrator's error (second order in dt).
#include <kernels/contact_law.hpp>
#include <kernels/periodic_box.hpp>
#include <kernels/state.hpp>

namespace talus {

// Narrow-phase work done since the step was built (diagnostics for the
// benchmarks): feature pair listings, and the feature pairs evaluated
// exactly (not skipped by their clearance) summed over the steps, the
// listed feature pairs now, the entries the two lists have room for and how
// often a listing grew them. Zero for spheres.
struct ContactWork {
  long feature_listings = 0;
  long exact_evaluations = 0;
  long listed_feature_pairs = 0;
  long feature_pair_slots = 0;
  long feature_pair_growths = 0;
  long spring_records_per_pair = 0;  // sphero-polyhedra with friction: the springs' block of a grain pair
  long spring_growths = 0;
};

struct EnergyReport {
  Real translational_kinetic = 0;
  Real rotational_kinetic = 0;
  Real gravitational_potential = 0;  // -m g.x, zero at the origin
  Real elastic = 0;                  // springs of all touching contacts
  Real dissipated_damping = 0;       // since the start, by normal damping
  Real dissipated_friction = 0;      // since the start, by tangential slip
  Real max_speed = 0;
  Real max_overlap = 0;
  int pair_contacts = 0;  // touching grain pairs
  int wall_contacts = 0;  // touching grain-wall pairs

  Real kinetic() const { return translational_kinetic + rotational_kinetic; }
  Real mechanical() const { return kinetic() + gravitational_potential + elastic; }
  Real total() const { return mechanical() + dissipated_damping + dissipated_friction; }
};

// Kinetic and potential energies and the largest speed.
// With periodic axes (image has rows) the potential is that of the unwrapped
// positions, so it does not jump when a grain is wrapped.
inline void measure_grain_energy(const GrainState& s, const Vec3 gravity, EnergyReport& r,
                                 const DeviceView<Vec3*>& image = {}, const PeriodicBox& box = {}) {
  auto position = s.position;
  auto velocity = s.velocity;
  auto angular_velocity = s.angular_velocity;
  auto mass = s.mass;
  auto inertia = s.principal_inertia;
  using Policy = Kokkos::RangePolicy<ExecSpace>;
  Kokkos::parallel_reduce(
      "talus::energy::translation", Policy(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& e) { e += Real(0.5) * mass(i) * norm2(velocity(i)); }, r.translational_kinetic);
  Kokkos::parallel_reduce(
      "talus::energy::rotation", Policy(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& e) {
        const Vec3 w = angular_velocity(i), I = inertia(i);
        e += Real(0.5) * (I.x * w.x * w.x + I.y * w.y * w.y + I.z * w.z * w.z);
      },
      r.rotational_kinetic);
  Kokkos::parallel_reduce(
      "talus::energy::potential", Policy(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& e) { e -= mass(i) * dot(gravity, unwrapped(position(i), image, box, i)); },
      r.gravitational_potential);
  Real max_speed2 = 0;
  Kokkos::parallel_reduce(
      "talus::energy::max_speed", Policy(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& m) {
        const Real v2 = norm2(velocity(i));
        if (v2 > m) m = v2;
      },
      Kokkos::Max<Real>(max_speed2));
  r.max_speed = std::sqrt(max_speed2);
}

// Energy dissipated so far, from per-grain running totals.
inline void measure_dissipation(const DeviceView<ContactDissipation*>& grain_lost, EnergyReport& r) {
  using Policy = Kokkos::RangePolicy<ExecSpace>;
  const int n = static_cast<int>(grain_lost.extent(0));
  Kokkos::parallel_reduce(
      "talus::energy::dissipated_damping", Policy(0, n), KOKKOS_LAMBDA(const int i, Real& e) { e += grain_lost(i).damping; },
      r.dissipated_damping);
  Kokkos::parallel_reduce(
      "talus::energy::dissipated_friction", Policy(0, n),
      KOKKOS_LAMBDA(const int i, Real& e) { e += grain_lost(i).friction; }, r.dissipated_friction);
}

}  // namespace talus
