# talus_io: scene files (TOML), HDF5 + XDMF output, checkpoints.
add_library(talus_io STATIC
  scene.cpp
  scene_schema.cpp
  scene_parser.cpp
  scene_writer.cpp
  scene_reference.cpp
  scene_builder.cpp
  h5_file.cpp
  h5_writer.cpp
  surface_mesh.cpp
  xdmf_writer.cpp
  checkpoint.cpp
  progress.cpp
  run_driver.cpp
  run_engine.cpp
  scene_summary.cpp
)
target_link_libraries(talus_io PUBLIC talus_polyhedra tomlplusplus::tomlplusplus HDF5::HDF5)
talus_warnings(talus_io)
