# talus_scene: scene files (TOML), the built scene, run.h5 / run.xdmf,
# checkpoints, progress. Host code only, no Kokkos: GPU builds compile it
# with the host compiler (toml++ does not get through nvcc).
add_library(talus_scene STATIC
  atomic_file.cpp
  scene.cpp
  scene_schema.cpp
  scene_parser.cpp
  toml_text.cpp
  triangle_mesh_file.cpp
  scene_writer.cpp
  scene_reference.cpp
  scene_builder.cpp
  scene_summary.cpp
  h5_file.cpp
  h5_writer.cpp
  surface_mesh.cpp
  wall_surface.cpp
  xdmf_writer.cpp
  checkpoint.cpp
  content_hash.cpp
  cost_model.cpp
  accuracy_findings.cpp
  disk_space.cpp
  json.cpp
  progress.cpp
  sweep.cpp
  slurm_script.cpp
)
target_include_directories(talus_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_scene PUBLIC talus_geometry tomlplusplus::tomlplusplus HDF5::HDF5)
talus_warnings(talus_scene)

# talus_io: the Kokkos side: engine inputs and the time step, the engines
# behind a run, the run driver.
add_library(talus_io STATIC
  engine_setup.cpp
  first_listing.cpp
  run_engine.cpp
  run_driver.cpp
  watchdog.cpp
  bench.cpp
)
target_link_libraries(talus_io PUBLIC talus_scene talus_core)
talus_warnings(talus_io)
