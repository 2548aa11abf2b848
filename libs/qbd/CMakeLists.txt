# blendsim_qbd: QbD statistics (FMEA, designs incl. optimal, mixture and blocked designs and
# their evaluation, response surfaces, desirability, design and operating spaces, validation
# regression, powder indices) as pure functions on Eigen types.
# Depends only on blendsim_common, Eigen, Boost.Math/Random (headers) and Abseil.
blendsim_library(blendsim_qbd
  SOURCES
    src/blocks.cc
    src/box_cox.cc
    src/categorical.cc
    src/design.cc
    src/design_evaluation.cc
    src/design_space.cc
    src/desirability.cc
    src/diagnostics.cc
    src/equation.cc
    src/fit_summary.cc
    src/fit_warnings.cc
    src/fmea.cc
    src/mixture_design.cc
    src/optimal_design.cc
    src/powder.cc
    src/proven_ranges.cc
    src/random.cc
    src/regression.cc
    src/response_surface.cc
    src/stepwise.cc
    src/validation.cc
  PUBLIC_DEPS blendsim_common Eigen3::Eigen absl::status absl::statusor
  PRIVATE_DEPS Boost::headers absl::strings)

blendsim_test(qbd_test LABELS unit
  SOURCES
    tests/blocks_test.cc
    tests/box_cox_test.cc
    tests/categorical_test.cc
    tests/design_evaluation_test.cc
    tests/design_space_test.cc
    tests/design_test.cc
    tests/desirability_test.cc
    tests/diagnostics_test.cc
    tests/equation_test.cc
    tests/fit_summary_test.cc
    tests/fit_warnings_test.cc
    tests/fmea_test.cc
    tests/mixture_design_test.cc
    tests/nist_strd_test.cc
    tests/optimal_design_test.cc
    tests/powder_test.cc
    tests/proven_ranges_test.cc
    tests/response_surface_test.cc
    tests/stepwise_test.cc
    tests/study_data.cc
    tests/validation_test.cc
  DEPS blendsim_qbd absl::strings)

# The tests read examples/data/study/ from BLENDSIM_SOURCE_DIR, else from this source tree.
target_compile_definitions(qbd_test PRIVATE BLENDSIM_QBD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# GCC 12 reports false (maybe-)uninitialized warnings inside Eigen's AVX-512 kernels
# (-march=native); they are in Eigen's code, not ours, and would fail -Werror.
foreach(target blendsim_qbd qbd_test)
  target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
endforeach()

add_subdirectory(plot)
add_subdirectory(cli)
