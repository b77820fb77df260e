#pragma once
// The one place where Kokkos 3, 4 and 5 differ for talus. Everything else uses
// the stable core API (View, RangePolicy, TeamPolicy, parallel_for/reduce/scan).
#include <Kokkos_Core.hpp>

#include <string>

// Kokkos 3.x defines KOKKOS_VERSION as MAJOR*10000 + MINOR*100 + PATCH, as do 4 and 5.
#ifndef KOKKOS_VERSION
#error "talus needs Kokkos 3.4 or newer (KOKKOS_VERSION undefined)"
#endif
#define TALUS_KOKKOS_VERSION_MAJOR (KOKKOS_VERSION / 10000)
#define TALUS_KOKKOS_VERSION_MINOR ((KOKKOS_VERSION / 100) % 100)
#define TALUS_KOKKOS_VERSION_PATCH (KOKKOS_VERSION % 100)

namespace talus::compat {

// Kokkos 4 moved the math functions into namespace Kokkos (sqrt, fabs, ...);
// Kokkos 3.4 has them as Kokkos::Experimental. One spelling for talus code.
#if KOKKOS_VERSION >= 40000
using Kokkos::fabs;
using Kokkos::sqrt;
using Kokkos::cos;
using Kokkos::sin;
using Kokkos::exp;
using Kokkos::log;
using Kokkos::floor;
#else
using Kokkos::Experimental::fabs;
using Kokkos::Experimental::sqrt;
using Kokkos::Experimental::cos;
using Kokkos::Experimental::sin;
using Kokkos::Experimental::exp;
using Kokkos::Experimental::log;
using Kokkos::Experimental::floor;
#endif

// Command-line option that sets the host thread count at Kokkos::initialize
// (renamed in Kokkos 4; the old spelling is deprecated there).
inline std::string threads_argument(int threads) {
#if KOKKOS_VERSION >= 40000
  return "--kokkos-num-threads=" + std::to_string(threads);
#else
  return "--kokkos-threads=" + std::to_string(threads);
#endif
}

}  // namespace talus::compat
