# blendsim_qbd_plot: PNG figures of QbD results through PLplot (docs/qbd.md "Figures"). Kept out
# of blendsim_qbd so the statistics library has no plotting dependency.
add_library(blendsim_qbd_plot STATIC
  src/canvas.cc
  src/contour_plots.cc
  src/diagnostic_plots.cc
  src/figure_text.cc
  src/model_plots.cc
  src/plot.cc
  src/plot_plane.cc
  src/ternary_plots.cc)
target_include_directories(blendsim_qbd_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(blendsim_qbd_plot
  PUBLIC blendsim_qbd absl::status absl::statusor
  PRIVATE blendsim_warnings PkgConfig::PLPLOT Boost::headers absl::strings absl::str_format)
# GCC 12 false (maybe-)uninitialized warnings in Eigen's AVX-512 kernels (see ../CMakeLists.txt).
target_compile_options(blendsim_qbd_plot PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)

# Each figure rendered into the test's temporary directory from the study's models (Eq. 11 and
# 12), checked through what it reports drawing (levels, legend, colour bar, marked points,
# caption) and through its decoded pixels (libpng). Label unit.
blendsim_test(qbd_plot_test LABELS unit
  SOURCES tests/diagnostic_plots_test.cc tests/figures_test.cc ../tests/study_data.cc
  DEPS blendsim_qbd_plot blendsim_qbd PNG::PNG)
target_include_directories(qbd_plot_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../tests)
target_compile_definitions(qbd_plot_test PRIVATE BLENDSIM_QBD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(qbd_plot_test PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
