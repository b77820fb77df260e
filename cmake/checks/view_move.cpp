// Configure-time check (cmake/CheckKokkosViewMove.cmake): a View assigned
// from a temporary, the way talus builds every buffer. Exit 0 when it holds.
#include <Kokkos_Core.hpp>

int main(int argc, char** argv) {
  Kokkos::initialize(argc, argv);
  int status = 1;
  {
    Kokkos::View<double*, Kokkos::HostSpace> view;
    view = Kokkos::View<double*, Kokkos::HostSpace>("moved", 4);
    status = view.extent(0) == 4 ? 0 : 2;
  }
  Kokkos::finalize();
  return status;
}
