#pragma once
// Precision, execution and memory spaces shared by every kernel.
#include <Kokkos_Core.hpp>

namespace talus {

using Real = double;

using ExecSpace = Kokkos::DefaultExecutionSpace;
using MemSpace = ExecSpace::memory_space;
using HostExecSpace = Kokkos::DefaultHostExecutionSpace;

// A view on the execution space's memory (device memory on a GPU).
template <class DataType>
using DeviceView = Kokkos::View<DataType, MemSpace>;

}  // namespace talus
