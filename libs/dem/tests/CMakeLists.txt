# DEM tests: unit (parsers, validation, rules) and physics (scenario tests against closed forms).
blendsim_test(dem_unit_test LABELS unit
  SOURCES materials_test.cc stl_test.cc config_test.cc chunk_queue_test.cc hertz_batch_test.cc
          law_parameters_test.cc chunk_plan_test.cc wall_contacts_test.cc
          rebuild_test.cc golden_state_test.cc memory_report_test.cc law_batch_kernel_test.cc
  DEPS blendsim_dem)
target_include_directories(dem_unit_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
# Checkpoint files written by earlier versions of the engine (golden_state_test.cc).
target_compile_definitions(dem_unit_test PRIVATE
  BLENDSIM_DEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

blendsim_test(dem_physics_test LABELS physics TIMEOUT 300
  SOURCES impact_test.cc rolling_jkr_test.cc conservation_test.cc mesh_neighbor_test.cc
          static_friction_test.cc coulomb_cap_test.cc linear_spring_dashpot_test.cc
  DEPS blendsim_dem)
target_compile_options(dem_physics_test PRIVATE -O2)
target_include_directories(dem_physics_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
# Checkpoint files written by earlier versions of the engine (conservation_test.cc).
target_compile_definitions(dem_physics_test PRIVATE
  BLENDSIM_DEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
