# The translation layer: spec files <-> JobSpec proto, validation, plans and cost, proto ->
# domain types. Its public headers (include/) hold proto and plain types only and it links the
# engine and the blending library PRIVATE, so a target that links blendsim_spec (the server)
# reaches no engine; the engine-facing headers (engine/include: translate.h, blend_plan.h) come
# with the INTERFACE target blendsim_spec_engine, for the runner.
blendsim_library(blendsim_spec
  SOURCES src/bulk_tests.cc src/calibration.cc src/enum_values.cc src/plan.cc src/resources.cc src/spec_files.cc src/study.cc src/sweep.cc src/spec_io.cc src/validate.cc src/limits.cc src/translate.cc
  PUBLIC_DEPS blendsim_proto blendsim_common blendsim_qbd absl::status absl::statusor
  PRIVATE_DEPS blendsim_dem blendsim_blend yaml-cpp absl::strings)
target_include_directories(blendsim_spec PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/engine/include)

add_library(blendsim_spec_engine INTERFACE)
target_include_directories(blendsim_spec_engine INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/engine/include)
target_link_libraries(blendsim_spec_engine INTERFACE blendsim_spec blendsim_dem blendsim_blend)

blendsim_test(spec_test LABELS unit
  SOURCES tests/bulk_kinds_test.cc tests/plan_test.cc tests/spec_files_test.cc tests/resources_test.cc tests/spec_io_test.cc tests/study_test.cc
          tests/validate_test.cc tests/contact_law_spec_test.cc
  DEPS blendsim_spec_engine)
target_compile_definitions(spec_test PRIVATE BLENDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
