# talus_io: scene files (TOML), HDF5 + XDMF output, checkpoints.
add_library(talus_io INTERFACE)
target_link_libraries(talus_io INTERFACE talus_core tomlplusplus::tomlplusplus HDF5::HDF5)
