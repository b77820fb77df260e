#pragma once
// Contact parameters of a pair, combined from the two sides' materials as the
// reference model (docs/contact_model.md, "Materials"): stiffnesses in
// series, friction the larger of the two grains' (against a wall: the
// wall's own), normal damping from a damping ratio scaled by the reduced mass.
//
// Choices the reference leaves open, fixed here: a grain pair of two
// different materials takes the larger damping ratio (the more dissipative
// side sets the damping); a grain-wall pair takes the wall's, like its
// friction. Identical materials are unaffected by either choice.
#include <kernels/config.hpp>
#include <kernels/compat.hpp>
#include <kernels/restitution.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus {

// One material as given by a scene (grain or wall). A scene may give the
// damping as a restitution coefficient e: damping_ratio_from_restitution(e).
struct Material {
  Real normal_stiffness = 0;      // Kn, N/m (the grain's value; a pair takes two in series)
  Real tangential_stiffness = 0;  // Kt, N/m
  Real damping_ratio = 0;         // zeta in [0, 1): 0 is undamped
  Real friction = 0;              // Coulomb coefficient mu >= 0
};

// Parameters of one contact, ready for the contact law. The damping
// coefficient depends on the reduced mass, so the table keeps the
// dimensionless damping ratio zeta and the law forms c = 2 zeta sqrt(Kn m_red).
struct PairLaw {
  Real normal_stiffness;
  Real tangential_stiffness;
  Real damping_ratio;
  Real friction;
};

KOKKOS_INLINE_FUNCTION Real in_series(Real a, Real b) { return (a + b > 0) ? a * b / (a + b) : Real(0); }
KOKKOS_INLINE_FUNCTION Real reduced_mass(Real m1, Real m2) { return m1 * m2 / (m1 + m2); }

// c = 2 zeta sqrt(Kn m_red)
KOKKOS_INLINE_FUNCTION Real damping_coefficient(const PairLaw& law, Real m_red) {
  return Real(2) * law.damping_ratio * compat::sqrt(law.normal_stiffness * m_red);
}

inline void validate_material(const Material& m, const std::string& what) {
  if (!(m.normal_stiffness > 0))
    throw std::invalid_argument(what + ": normal stiffness must be > 0 (got " + std::to_string(m.normal_stiffness) + " N/m)");
  if (!(m.tangential_stiffness >= 0))
    throw std::invalid_argument(what + ": tangential stiffness must be >= 0 (got " +
                                std::to_string(m.tangential_stiffness) + " N/m)");
  if (!(m.friction >= 0))
    throw std::invalid_argument(what + ": friction must be >= 0 (got " + std::to_string(m.friction) + ")");
  if (!(m.damping_ratio >= 0 && m.damping_ratio < 1))
    throw std::invalid_argument(what + ": damping ratio must be in [0, 1) (got " + std::to_string(m.damping_ratio) +
                                "); give 0 for no damping");
}

inline PairLaw combine_grain_grain(const Material& a, const Material& b) {
  return {in_series(a.normal_stiffness, b.normal_stiffness), in_series(a.tangential_stiffness, b.tangential_stiffness),
          a.damping_ratio > b.damping_ratio ? a.damping_ratio : b.damping_ratio,
          a.friction > b.friction ? a.friction : b.friction};
}

inline PairLaw combine_wall_grain(const Material& wall, const Material& grain) {
  return {in_series(wall.normal_stiffness, grain.normal_stiffness),
          in_series(wall.tangential_stiffness, grain.tangential_stiffness),
          wall.damping_ratio, wall.friction};
}

// Pair laws of every (grain material, grain material) and (wall, grain
// material) combination, on the device. Indexed [material_a][material_b] and
// [wall][material].
struct MaterialTable {
  int material_count = 0;
  int wall_count = 0;
  DeviceView<PairLaw**> grain_grain;
  DeviceView<PairLaw**> wall_grain;

  MaterialTable() = default;
  MaterialTable(const std::vector<Material>& grain_materials, const std::vector<Material>& wall_materials)
      : material_count(static_cast<int>(grain_materials.size())),
        wall_count(static_cast<int>(wall_materials.size())),
        grain_grain("grain_grain_law", grain_materials.size(), grain_materials.size()),
        wall_grain("wall_grain_law", wall_materials.size(), grain_materials.size()) {
    if (grain_materials.empty()) throw std::invalid_argument("MaterialTable: no grain material given");
    for (std::size_t a = 0; a < grain_materials.size(); ++a)
      validate_material(grain_materials[a], "grain material " + std::to_string(a));
    for (std::size_t w = 0; w < wall_materials.size(); ++w)
      validate_material(wall_materials[w], "wall " + std::to_string(w));
    auto gg = Kokkos::create_mirror_view(grain_grain);
    auto wg = Kokkos::create_mirror_view(wall_grain);
    for (std::size_t a = 0; a < grain_materials.size(); ++a)
      for (std::size_t b = 0; b < grain_materials.size(); ++b)
        gg(a, b) = combine_grain_grain(grain_materials[a], grain_materials[b]);
    for (std::size_t w = 0; w < wall_materials.size(); ++w)
      for (std::size_t a = 0; a < grain_materials.size(); ++a)
        wg(w, a) = combine_wall_grain(wall_materials[w], grain_materials[a]);
    Kokkos::deep_copy(grain_grain, gg);
    Kokkos::deep_copy(wall_grain, wg);
  }
};

}  // namespace talus
