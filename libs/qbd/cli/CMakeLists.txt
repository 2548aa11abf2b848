# blendsim_qbd_cli: the `qbd` command group (AddQbdCommands) that the blendsim client
# registers; blendsim-qbd runs it on its own for development and the CLI tests below.
add_library(blendsim_qbd_cli STATIC
  src/blocked_fit.cc
  src/carr_command.cc
  src/cli.cc
  src/design_command.cc
  src/design_evaluation_report.cc
  src/figures.cc
  src/fit_command.cc
  src/fit_report.cc
  src/fmea_command.cc
  src/json.cc
  src/mixture_fit.cc
  src/optimize_command.cc
  src/par_command.cc
  src/schema_command.cc
  src/space_command.cc
  src/study.cc
  src/study_schema.cc
  src/table_io.cc
  src/text_table.cc
  src/validate_command.cc)
target_include_directories(blendsim_qbd_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(blendsim_qbd_cli
  PUBLIC CLI11::CLI11
  PRIVATE blendsim_warnings blendsim_qbd blendsim_qbd_plot blendsim_common yaml-cpp
          absl::status absl::statusor absl::strings absl::str_format)
# GCC 12 false (maybe-)uninitialized warnings in Eigen's AVX-512 kernels (see ../CMakeLists.txt).
target_compile_options(blendsim_qbd_cli PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)

add_executable(blendsim-qbd main.cc)
target_link_libraries(blendsim-qbd PRIVATE blendsim_qbd_cli blendsim_warnings)
# The qbd.cli.* tests (label unit) run it: `unit_tests` must build it.
set_property(GLOBAL APPEND PROPERTY BLENDSIM_UNIT_TEST_TARGETS blendsim-qbd)

# CLI tests: run blendsim-qbd on the study's tables and require every EXPECT regular expression
# to match its output (and the exit code, and a non-empty plot file where given). Label unit.
set(QBD_STUDY ${PROJECT_SOURCE_DIR}/examples/data/study)
set(QBD_FACTORS --factor fill_level_pct:30:70 --factor speed_rpm:15:25 --factor time_min:9:24)
function(qbd_cli_test name)
  cmake_parse_arguments(ARG "" "RC;FILE;LABEL" "ARGS;EXPECT" ${ARGN})
  if(NOT DEFINED ARG_RC)
    set(ARG_RC 0)
  endif()
  if(NOT DEFINED ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  # Lists travel to the script joined with "@@" (a ";" would split the -D argument).
  string(REPLACE ";" "@@" args "${ARG_ARGS}")
  string(REPLACE ";" "@@" expect "${ARG_EXPECT}")
  add_test(NAME qbd.cli.${name}
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:blendsim-qbd> "-DARGS=${args}"
                   "-DEXPECT=${expect}" -DRC=${ARG_RC} -DFILE=${ARG_FILE}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_output.cmake)
  set_tests_properties(qbd.cli.${name} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT 120)
endfunction()

qbd_cli_test(fit_eq11_table4_drug_content
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response drug_content_pct
       --model x1,x2,x3,x1x2,x2x3 --digits 2 --predict 32,24,24
  EXPECT "intercept +94[.]11 " "x1 +-0[.]50 " "x2 +-0[.]91 " "x3 +0[.]80 " "x1x2 +-2[.]37 "
         "x2x3 +0[.]42 " "Model +36[.]88 +5 +7[.]38 +103[.]25 +<0[.]0001"
         "x1 +1[.]97 +1 +1[.]97 +27[.]58 +0[.]0005" "x2 +6[.]61 +1 +6[.]61 +92[.]48"
         "x1x2 +22[.]47 +1 +22[.]47 +314[.]50" "x2x3 +0[.]71 +1 +0[.]71 +10[.]00 +0[.]0115"
         "Residual +0[.]64 +9 " "Cor Total +37[.]52 +14" "R-squared +0[.]9829"
         "Adj R-squared +0[.]9733" "Pred R-squared +0[.]9274" "32,24,24 +96[.]67 ")
qbd_cli_test(fit_eq12_cu_json
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
       --model x1,x2,x3,x1x3,x2x3 --json --predict 32,24,24
  EXPECT "\"response\":\"cu_pct\"" "\"term\":\"x2x3\",\"estimate\":-3[.]13"
         "\"at\":\"32,24,24\",\"mean\":0[.]0[67]")
qbd_cli_test(fit_cu_quadratic_diagnostics_name_runs_7_and_15
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
  EXPECT "Diagnostics per run"
         "\n7 +5[.]1800 +5[.]5850 +-0[.]4050 +0[.]750 +-1[.]913 +-3[.]307 +1[.]098 "
         "runs beyond the limits:\n  run 7: [|]t[|] > 3, Cook's D > 1"
         "\n  run 15: [|]t[|] > 3, Cook's D > 1")
qbd_cli_test(fit_eq11_diagnostics_json_flags_run_11
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response drug_content_pct
       --model x1,x2,x3,x1x2,x2x3 --json
  EXPECT "\"outlier_t\":4[.]1223"
         "\"run\":\"11\",[^}]*\"cooks_distance\":1[.]4057[^}]*\"flags\":.\"outlier t\""
         "\"flagged_runs\":.(\"[0-9]+\",)*\"11\"")
qbd_cli_test(fit_eq12_vif_and_actual_units_equation
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
       --model x1,x2,x3,x1x3,x2x3 --digits 2
  EXPECT "95% CI high +VIF\n" "x1x3 +1[.]13 .* 1[.]00\n"
         "coded units[^\n]*\n  cu_pct = 5[.]20 [+] 1[.]06 x1 - 0[.]07 x2 - 0[.]60 x3 "
         " - 0[.]60 x3 [+] 1[.]13 x1x3 - 3[.]13 x2x3\n"
         "actual units[^\n]*\n  cu_pct = -17[.]20[0-9]* - 0[.]0710[0-9]* [*] fill_level_pct [+] "
         "[+] 0[.]00751[0-9]* [*] fill_level_pct [*] time_min - 0[.]08353[0-9]* [*] speed_rpm "
         "speed_rpm [*] time_min\n")
qbd_cli_test(fit_summary_drug_content_suggests_2fi
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response drug_content_pct
       --summary
  EXPECT "Linear vs Mean +13[.]6967 +3 +4[.]5656 +2[.]11 +0[.]1573\n"
         "2FI vs Linear +23[.]2026 +3 +7[.]7342 +99[.]49 +<0[.]0001 +suggested\n"
         "Cubic vs Quadratic +0[.]1241 +3 +0[.]0414 +1[.]48 +0[.]4284 +aliased\n"
         "\n2FI +0[.]5659 +6 +0[.]0943 +3[.]36 +0[.]2468 +suggested\n"
         "\nLinear +1[.]4717 +0[.]3650 +0[.]1919 +-0[.]3572 +50[.]9255\n"
         "suggested model: 2FI ")
qbd_cli_test(fit_summary_cu_json_suggests_none
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct --summary
       --json
  EXPECT "\"order\":\"2FI\",\"aliased\":false,[^}]*\"lack_of_fit_p\":0[.]00876"
         "\"order\":\"Cubic\",\"aliased\":true" "\"suggested\":null")
qbd_cli_test(fit_cu_boxcox_suggests_no_transform
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
       --model x1,x2,x3,x1x3,x2x3 --transform boxcox
  EXPECT "best lambda 0[.]8144, log-likelihood -6[.]8951; 95% interval [[]0[.]3902, 1[.]2572[]]"
         "suggested transform: none [(]lambda 1[)]")
qbd_cli_test(fit_cu_log_transform_predictions_back_transformed
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
       --model x1,x2,x3,x1x3,x2x3 --transform log --predict 50,20,16.5 --json
  EXPECT "\"transform\":{\"name\":\"ln\",\"lambda\":0}"
         "\"at\":\"50,20,16[.]5\",\"transformed_mean\":1[.]5577[0-9]*,[^}]*\"median\":4[.]7480")
qbd_cli_test(fit_unknown_transform_is_a_usage_error
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
       --transform bogus
  RC 2 EXPECT "--transform: [(]bogus not in")
qbd_cli_test(fit_cu_diagnostic_plots
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
       --model x1,x2,x3,x1x3,x2x3 --boxcox
       --diagnostic-plots ${CMAKE_CURRENT_BINARY_DIR}/cu_diag
  EXPECT "diagnostic plots: [^\n]*cu_diag-normal[.]png, [^\n]*cu_diag-residuals-predicted[.]png"
         "cu_diag-residuals-run[.]png, [^\n]*cu_diag-predicted-actual[.]png, [^\n]*cu_diag-boxcox"
  FILE ${CMAKE_CURRENT_BINARY_DIR}/cu_diag-boxcox.png)
qbd_cli_test(fmea_table2
  ARGS qbd fmea ${QBD_STUDY}/table2_fmea.csv --plot ${CMAKE_CURRENT_BINARY_DIR}/pareto.png
  EXPECT "filling_level +drug_content +7 +7 +7 +343 +high"
         "rotational_speed +carr_index +5 +7 +3 +105 +medium"
         "order_of_input +drug_content +3 +3 +7 +63 +low" "= 72[.]9"
         "critical process parameters: filling_level, rotational_speed, blending_time"
  FILE ${CMAKE_CURRENT_BINARY_DIR}/pareto.png)
qbd_cli_test(design_bbd_three_factors
  ARGS qbd design --type bbd ${QBD_FACTORS} --center 3
  EXPECT "bbd design: 15 runs, 3 factors" "15 +15 +center +50 +20 +16[.]5")
qbd_cli_test(design_ccd_rotatable_alpha
  ARGS qbd design --type ccd --factors 3
  EXPECT "ccd design: 20 runs, 3 factors, alpha = 1[.]6818" "axial +-1[.]6818 ")
qbd_cli_test(optimize_study_targets
  ARGS qbd optimize ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS}
       --response drug_content_pct:x1,x2,x3,x1x2,x2x3:max:95:105
       --response cu_pct:x1,x2,x3,x1x3,x2x3:min:0:5
  EXPECT "Derringer-Suich desirability" "\n1 +30[.]000 +25[.]000 +24[.]000 "
         "WARNING: cu_pct predicted -0[.]7907 at solution 1, below its physical lower limit 0 "
         "lower limit 0 [(]assumed")
qbd_cli_test(optimize_limits_no_setting_meets_fail_with_exit_3
  ARGS qbd optimize ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS}
       --response drug_content_pct:x1,x2,x3,x1x2,x2x3:max:99:105
       --response cu_pct:x1,x2,x3,x1x3,x2x3:min:0:5
  RC 3 EXPECT "NO SOLUTION, no setting meets every limit" " 0[.]0000\n"
              "blendsim qbd optimize: no factor setting in the search box meets every response's")
qbd_cli_test(fit_carr_index_warns_model_not_significant
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response carr_index
  EXPECT "WARNING: model p = 0[.]9044 > 0[.]05" "WARNING: predicted R-squared -4[.]2844 is negative"
         "WARNING: adequate precision 2[.]065 < 4")
qbd_cli_test(fit_factor_as_response_warns_exact_fit
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response speed_rpm
       --model linear --json
  EXPECT "\"warnings\":.\"exact fit: the residuals are zero"
         "the response speed_rpm is also factor x2")
qbd_cli_test(fit_eq12_negative_cu_prediction_warns
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
       --model x1,x2,x3,x1x3,x2x3 --predict 30,25,24 --physical cu_pct:0:100
  EXPECT "WARNING: cu_pct predicted -0[.]7907 at 30,25,24 inside the factor box, below its "
         "below its physical lower limit 0\n"
         "WARNING: cu_pct predicted -0[.]7907 at 30,25,24, below its physical lower limit 0\n")
qbd_cli_test(space_24min_monte_carlo
  ARGS qbd space ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS}
       --response drug_content_pct:x1,x2,x3,x1x2,x2x3:95:105
       --response cu_pct:x1,x2,x3,x1x3,x2x3::5 --at 50,20,24 --grid 11 --monte-carlo
       --draws 2000 --plot ${CMAKE_CURRENT_BINARY_DIR}/operating_space.png
  EXPECT "design space area fraction: 0[.]2" "operating space area fraction: 0[.]"
         "figure: [^\n]*operating_space[.]png\n  Failure probability [(]colour bar"
         "at time [[]min[]] = 24: coefficients t, seed 1, 2000 draws per point"
  FILE ${CMAKE_CURRENT_BINARY_DIR}/operating_space.png)
qbd_cli_test(space_contour_plot
  ARGS qbd space ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS}
       --response drug_content_pct:x1,x2,x3,x1x2,x2x3:95:105 --at 50,20,24
       --plot ${CMAKE_CURRENT_BINARY_DIR}/design_space.png --set-point 32,24,24
  EXPECT "design space area fraction"
         "Colour and labelled contours: predicted drug content [[]%[]] over fill level [[]%[]] and speed [[]rpm[]]"
         "contours every 1 from "
         "Hatched green inside the green line: the design space, where the mean prediction meets the specification limits drug content [[]%[]] in [[]95, 105[]] [(][0-9.]+ % of the plotted plane[)]"
         "Red dashed: drug content [[]%[]] = 95 [(]lower limit[)]"
         "diamonds: the set point [(]32, 24[)]"
  FILE ${CMAKE_CURRENT_BINARY_DIR}/design_space.txt)
# Figures (docs/qbd.md "Figures"): the overlay of optimize with the solutions marked, every
# figure of fit --plot-dir, and an extension pngcairo does not write refused with exit 3.
qbd_cli_test(optimize_overlay_marks_solutions_and_names_the_limits
  ARGS qbd optimize --study ${QBD_STUDY}/study.yaml --show 2
       --plot ${CMAKE_CURRENT_BINARY_DIR}/overlay.png
  EXPECT "figure: [^\n]*overlay[.]png"
         "Shaded yellow: where the mean predictions meet the specification limits drug content [[]%[]] in [[]95, 105[]] and CU [[]%[]] <= 5 [(]2[0-9][.][0-9] % of the plotted plane[)]"
         "CU [[]%[]] = 5 [(]upper limit[)]" "blue diamonds: the set point [(]30, 25[)]"
  FILE ${CMAKE_CURRENT_BINARY_DIR}/overlay.png)
qbd_cli_test(fit_plot_dir_writes_diagnostics_contour_surface_perturbation_interaction
  ARGS qbd fit --study ${QBD_STUDY}/study.yaml --response drug_content_pct --boxcox
       --plot-dir ${CMAKE_CURRENT_BINARY_DIR}/fit_figures
  EXPECT "diagnostic plots: [^\n]*drug_content_pct-normal[.]png, [^\n]*-boxcox[.]png"
         "figure: [^\n]*drug_content_pct-contour[.]png\n  Colour and labelled contours"
         "figure: [^\n]*drug_content_pct-surface[.]png\n  Surface: predicted drug content"
         "figure: [^\n]*drug_content_pct-perturbation[.]png\n  Perturbation: predicted"
         "reference point [(]fill level [[]%[]] = 50, speed [[]rpm[]] = 20, time [[]min[]] = 24[)]"
         "figure: [^\n]*drug_content_pct-interaction[.]png\n  Interaction: predicted drug content [[]%[]] against fill level [[]%[]] with speed [[]rpm[]] at its low [(]15, blue[)] and high [(]25, red[)]"
  FILE ${CMAKE_CURRENT_BINARY_DIR}/fit_figures/drug_content_pct-interaction.png)
qbd_cli_test(plot_extension_not_png_svg_pdf_is_refused_with_exit_3
  ARGS qbd space --study ${QBD_STUDY}/study.yaml --plot ${CMAKE_CURRENT_BINARY_DIR}/space.jpg
  RC 3 EXPECT "blendsim qbd space: --plot: cannot write '[^']*space[.]jpg': extension [.]jpg not supported; allowed extensions: [.]png, [.]svg, [.]pdf")
qbd_cli_test(space_plot_as_svg LABEL integration
  ARGS qbd space --study ${QBD_STUDY}/study.yaml --plot ${CMAKE_CURRENT_BINARY_DIR}/space.svg
  FILE ${CMAKE_CURRENT_BINARY_DIR}/space.svg EXPECT "figure: [^\n]*space[.]svg")
qbd_cli_test(fmea_pareto_as_pdf LABEL integration
  ARGS qbd fmea ${QBD_STUDY}/table2_fmea.csv --plot ${CMAKE_CURRENT_BINARY_DIR}/pareto.pdf
  FILE ${CMAKE_CURRENT_BINARY_DIR}/pareto.pdf)
qbd_cli_test(study_file_labels_name_the_figure_axes
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv
       --study ${CMAKE_CURRENT_SOURCE_DIR}/tests/labelled_study.yaml --response cu_pct
       --plot ${CMAKE_CURRENT_BINARY_DIR}/labelled.png
  EXPECT "predicted Content uniformity RSD [[]%[]] over Fill level [[]%[]] and Drum speed [[]rpm[]] [(]Content uniformity RSD [[]%[]] at Blending time [[]min[]] = 24[)]"
         "specification limits Content uniformity RSD [[]%[]] <= 5"
  FILE ${CMAKE_CURRENT_BINARY_DIR}/labelled.txt)
qbd_cli_test(help_lists_the_figure_flags
  ARGS qbd fit --help
  EXPECT "--plot-dir" "-interaction")
qbd_cli_test(validate_table5_confirmation_runs
  ARGS qbd validate ${QBD_STUDY}/table5_optimal_settings.csv --x drug_content_predicted_pct
       --y drug_content_measured_pct --plot ${CMAKE_CURRENT_BINARY_DIR}/fitted_line.png
  EXPECT "[(]n = 5[)]" "R-sq[(]adj[)]" "95% bands"
  FILE ${CMAKE_CURRENT_BINARY_DIR}/fitted_line.png)
qbd_cli_test(carr_fair_flow
  ARGS qbd carr --bulk 0.5 --tapped 0.6
  EXPECT "16[.]67 +1[.]20 +fair")
qbd_cli_test(bad_factor_range_names_the_field
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv --factor fill_level_pct:70:30
       --response cu_pct
  RC 3 EXPECT "factors\\[0\\][.]high must be > 70, got 30")
qbd_cli_test(unknown_column_lists_the_columns
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu
  RC 3 EXPECT "no column 'cu' [(]columns: run, fill_level_pct")
qbd_cli_test(bad_fmea_score_names_the_entry
  ARGS qbd fmea ${CMAKE_CURRENT_SOURCE_DIR}/tests/bad_fmea.yaml
  RC 3 EXPECT "entries\\[1\\][.]severity must be one of 1, 3, 5, 7, 9, got 4")

# Stepwise selection: backward by p at 0.05 from the full quadratic gives the study's Eq. 12
# (and Eq. 11), x2 kept by hierarchy; AICc steps in JSON.
qbd_cli_test(fit_stepwise_backward_gives_eq12_and_names_the_steps
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response cu_pct
       --stepwise backward --alpha-remove 0.05
  EXPECT "step 1: removed x1\\^2 [(]p = 0[.]4111 > alpha to remove 0[.]05"
         "step 4: removed x1x2 [(]p = 0[.]05707 > alpha to remove 0[.]05"
         "x2 [(]p = 0[.]6906 > 0[.]05[)] kept: contained in x2x3"
         "Response cu_pct: 1 [+] x1 [+] x2 [+] x3 [+] x1x3 [+] x2x3 [(]coded")
qbd_cli_test(fit_eliminate_gives_eq11
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response drug_content_pct
       --eliminate 0.05
  EXPECT "Response drug_content_pct: 1 [+] x1 [+] x2 [+] x3 [+] x1x2 [+] x2x3 [(]coded"
         "R-squared +0[.]9829")
qbd_cli_test(fit_stepwise_forward_aicc_json
  ARGS qbd fit ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS} --response drug_content_pct
       --stepwise forward --criterion aicc --json
  EXPECT "\"stepwise\":{\"steps\":.{\"action\":\"entered\",\"term\":\"x2\""
         "\"stop_reason\":\"no allowed move lowers AICc")
# Fixed factors, narrowed ranges, desirability at a point, specification vs desirability.
qbd_cli_test(optimize_fixed_time_narrowed_speed
  ARGS qbd optimize ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS}
       --response drug_content_pct:x1,x2,x3,x1x2,x2x3:max:95:105
       --response cu_pct:x1,x2,x3,x1x3,x2x3:min:0:5 --fix time=16.5 --range speed_rpm=18:22
       --spec cu_pct::5
  EXPECT "search box: speed_rpm in [[]18, 22[]], time_min = 16[.]5"
         "\n1 +30[.]000 +22[.]000 +16[.]500 [^\n]* yes\n")
qbd_cli_test(fix_outside_the_factor_range_is_refused
  ARGS qbd optimize ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS}
       --response cu_pct:x1,x2,x3,x1x3,x2x3:min:0:5 --fix time_min=30
  RC 3 EXPECT "factors\\[2\\] [(]time_min[)][.]fixed must be in the factor's range [[]9, 24[]], got 30")
# Eq. 11 and 12 at the coded point (0, 0, 1): 94.11 + 0.80 = 94.91 < 95 (d = 0) and
# 5.20 - 0.60 = 4.60, d = (5 - 4.6018) / 5 = 0.0796.
qbd_cli_test(desirability_at_named_point
  ARGS qbd desirability ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS}
       --response drug_content_pct:x1,x2,x3,x1x2,x2x3:max:95:105
       --response cu_pct:x1,x2,x3,x1x3,x2x3:min:0:5 --at fill=50,speed=20,time=24
  EXPECT "Desirability at fill_level_pct = 50, speed_rpm = 20, time_min = 24"
         "drug_content_pct +maximize +95 +105 +94[.]9093 +0[.]0000"
         "cu_pct +minimize +0 +5 +4[.]6018 +0[.]0796" "overall D = 0[.]0000")
qbd_cli_test(study_file_fixed_time_space
  ARGS qbd space --study ${QBD_STUDY}/study.yaml --grid 11
  EXPECT "at time_min = 24 [(]mean bound[)]" "cu_pct in [[]-inf, 5[]]"
         "design space area fraction: 0[.]2727")
# The old meaning of lower: 0 for CU (a specification limit in space) is kept: the area is
# 0.2479 against 0.2727 with the new file's upper limit alone (Eq. 12 predicts CU < 0 there).
qbd_cli_test(old_study_file_is_read_with_a_deprecation_warning
  ARGS qbd space --study ${CMAKE_CURRENT_SOURCE_DIR}/tests/old_study.yaml --grid 11 --at 50,20,24
  EXPECT "WARNING: [^\n]*responses\\[1\\]: goal, lower, upper directly in a response are deprecated"
         "Write desirability: {goal, lower, upper, target, weight, importance} and specification"
         "cu_pct in [[]0, 5[]]" "design space area fraction: 0[.]2479")
# Proven acceptable ranges at Table 5's first setting (32 %, 24 rpm, 24 min): time sits on its
# upper bound, so a centred box has no room there; fill and speed reach their bounds.
qbd_cli_test(par_at_table5_setting
  ARGS qbd par ${QBD_STUDY}/table3_box_behnken.csv ${QBD_FACTORS}
       --response drug_content_pct:x1,x2,x3,x1x2,x2x3:95:105
       --response cu_pct:x1,x2,x3,x1x3,x2x3::5 --at 32,24,24 --draws 2000
  EXPECT "fill_level_pct +32[.]000 +30[.]000 +34[.]000 +0[.]1000"
         "speed_rpm +24[.]000 +23[.]000 +25[.]000 +0[.]2000"
         "time_min +24[.]000 +24[.]000 +24[.]000 +0[.]0000")
qbd_cli_test(par_robust_set_point_json
  ARGS qbd par --study ${QBD_STUDY}/study.yaml --draws 1000 --json
  EXPECT "\"robust_set_point\":true" "\"exact\":true" "\"worst_failure\":0[.]00[0-9]")
# Optimal, mixture and blocked designs and their evaluation (docs/qbd.md "Optimal and mixture
# designs"). The 3^2 factorial is the D-optimal 9-run design for the quadratic; its
# D-efficiency 46.22 %, G-efficiency 82.76 % and 97.40 % of the continuous D-optimum are
# libs/qbd/tests/reference/optimal_designs.out's.
qbd_cli_test(design_d_optimal_nine_runs_is_the_3x3_factorial
  ARGS qbd design --type d-optimal --factors 2 --runs 9 --evaluate
  EXPECT "d-optimal design: 9 runs, 2 factors, model quadratic [(]6 terms[)]"
         "\n9 +9 +1[.]0000 +1[.]0000\n" "D-efficiency 46[.]22 %" "G-efficiency 82[.]76 %"
         "approximate D-optimum on the candidates: 97[.]40 %" "x1\\^2 +1[.]0000 +0[.]7071 +1[.]0000 +49[.]0\n")
qbd_cli_test(design_i_optimal_constraint_removes_candidates_json
  ARGS qbd design --type i-optimal --factor lubricant_pct:0:1 --factor glidant_pct:0:1
       --constraint "1*x1+1*x2<=1.5" --levels 5 --runs 10 --json
  EXPECT "\"criterion\":\"I\"" "\"candidate_count\":22,\"removed_by_constraints\":3"
         "\"constraints\":.\"1[*]x1[+]1[*]x2<=1[.]5\"")
qbd_cli_test(design_d_optimal_from_a_candidate_file
  ARGS qbd design --type d-optimal --factor lubricant_mg:0:10 --factor glidant_mg:0:10
       --candidates ${CMAKE_CURRENT_SOURCE_DIR}/tests/candidates.csv --model 2fi --runs 6
       --evaluate
  EXPECT "candidates: 10 from [^\n]*candidates[.]csv" "region: the 10 candidates of")
qbd_cli_test(design_simplex_lattice_with_a_process_factor
  ARGS qbd design --type simplex-lattice --component api --component filler:0.2:1
       --component binder --degree 2 --process speed_rpm:15:25 --evaluate
  EXPECT "simplex-lattice design: 12 runs, 3 components [{]3, 2[}], 1 process factor"
         "implied bounds: api [[]0, 0[.]8[]], filler [[]0[.]2, 1[]], binder [[]0, 0[.]8[]]"
         "x1x2z1 ")
qbd_cli_test(design_simplex_centroid_seven_blends
  ARGS qbd design --type simplex-centroid --factors 3
  EXPECT "simplex-centroid design: 7 runs, 3 components" "\n7 +centroid +7 ")
qbd_cli_test(design_full_factorial_blocks_confound_abc
  ARGS qbd design --type full --factors 3 --blocks 2 --center 2
  EXPECT "blocks: 2 by confounding [(]generators ABC; confounded with blocks: ABC[)], orthogonal")
qbd_cli_test(design_too_few_optimal_runs_is_refused_with_exit_3
  ARGS qbd design --type d-optimal --factors 3 --runs 5
  RC 3 EXPECT "--runs must be in \\[10, 10000\\] [(]at least the 10 model terms[)], got 5")
qbd_cli_test(design_component_bounds_are_checked
  ARGS qbd design --type simplex-lattice --component a:0.6:1 --component b:0.5:1
  RC 3 EXPECT "--component: the lower bounds of the components sum to 1[.]1")
# McLean & Anderson's flare (libs/qbd/tests/mixture_design_test.cc derives the 8 vertices and
# 12 edges by hand): the vertices' mean is the published centroid (0.5, 0.2225, 0.2225, 0.055).
set(QBD_FLARE --component mg:0.4:0.6 --component nano3:0.1:0.5 --component srno3:0.1:0.5)
qbd_cli_test(design_extreme_vertices_flare_with_edge_and_overall_centroids
  ARGS qbd design --type extreme-vertices ${QBD_FLARE} --component binder:0.03:0.08
       --edge-centroids --centroid
  EXPECT "extreme-vertices design: 21 runs, 4 components [(]8 vertices, 12 edge centroids, overall centroid[)]"
         "
1 +vertex +1 +0[.]4 +0[.]47 +0[.]1 +0[.]03 " "
10 +edge +10 +0[.]5 +0[.]37 +0[.]1 +0[.]03 "
         "
21 +centroid +21 +0[.]5 +0[.]2225 +0[.]2225 +0[.]055 ")
qbd_cli_test(design_extreme_vertices_lower_above_upper_names_the_bound
  ARGS qbd design --type extreme-vertices --component mg:0.4:0.6 --component nano3:0.1:0.05
       --component binder:0.03:0.08
  RC 3 EXPECT "--component: components\\[1\\] [(]nano3[)][.]upper must be in [(]0[.]1, 1[]], got 0[.]05")
# tests/flare_extreme_vertices.csv is the --csv output of the first test; the D-optimal exchange
# chooses 14 of its 21 blends for the quadratic in the three independent fractions (the binder is
# 1 minus their sum; the same space as the Scheffé quadratic).
qbd_cli_test(design_d_optimal_from_extreme_vertices
  ARGS qbd design --type d-optimal --factor mg:0.4:0.6 --factor nano3:0.1:0.5
       --factor srno3:0.1:0.5
       --candidates ${CMAKE_CURRENT_SOURCE_DIR}/tests/flare_extreme_vertices.csv
       --model quadratic --runs 14
  EXPECT "d-optimal design: 14 runs, 3 factors, model quadratic [(]10 terms[)]"
         "candidates: 21 from [^\n]*flare_extreme_vertices[.]csv")

# Mixture and blocked fits from a study file (label integration). Reference values: the
# published ones (Cornell 2002 sec. 2.7; Montgomery, Design and Analysis of Experiments,
# Example 7.2) and R's lm (../tests/reference/fit_kinds.R, its output fit_kinds.out).
set(QBD_FIT_DATA ${CMAKE_CURRENT_SOURCE_DIR}/tests/data)
qbd_cli_test(fit_mixture_cornell_yarn_elongation LABEL integration
  ARGS qbd fit --study ${QBD_FIT_DATA}/yarn_elongation.yaml --predict 0.5,0,0.5
  EXPECT "Scheffé mixture model x1 [+] x2 [+] x3 [+] x1x2 [+] x1x3 [+] x2x3 [(]no intercept[)]"
         "\nx1 +11[.]7000 +0[.]6037 +- +- " "\nx1x2 +19[.]0000 +2[.]6082 +7[.]28 +<0[.]0001"
         "\nx2x3 +-9[.]6000 +2[.]6082 +-3[.]68 +0[.]0051"
         "Linear Mixture +50[.]9200 +2 " "Model +128[.]2960 +5 " "Residual +6[.]5600 +9 "
         "Cor Total +134[.]8560 +14" "R-squared +0[.]9514" "Adj R-squared +0[.]9243"
         "Pred R-squared +0[.]8643" "PRESS +18[.]2950" "Adeq precision +13[.]890"
         "\n10 +11[.]8000 +10[.]5000 +1[.]3000 +0[.]333 +1[.]865 +2[.]245 +0[.]290 "
         "0[.]5,0,0[.]5 +16[.]9000 +0[.]4929 +15[.]7850 +18[.]0150 +14[.]6699 +19[.]1301")
qbd_cli_test(fit_mixture_lower_bound_gives_the_same_pseudocomponent_model LABEL integration
  ARGS qbd fit ${QBD_FIT_DATA}/yarn_elongation_shifted.csv --component polyethylene:0.1:1
       --component polystyrene --component polypropylene --response elongation
       --model quadratic --json --predict 0.55,0,0.45
  EXPECT "\"kind\":\"mixture\"" "\"pseudocomponent_range\":0[.]9[,}]"
         "\"term\":\"x1x2\",\"estimate\":19(,|[.]0000000000)"
         "\"term\":\"x2x3\",\"estimate\":-9[.]6(,|0000000000)" "\"mean\":16[.]9(,|0000000000)")
qbd_cli_test(fit_mixture_term_list_drops_x2x3 LABEL integration
  ARGS qbd fit ${QBD_FIT_DATA}/yarn_elongation.csv --component polyethylene --component polystyrene
       --component polypropylene --response elongation --model x1,x2,x3,x1x2,x1x3
  EXPECT "x1 [+] x2 [+] x3 [+] x1x2 [+] x1x3 [(]no intercept[)]" "Residual +16[.]4343 +10 ")
qbd_cli_test(fit_mixture_row_not_summing_to_one_is_refused LABEL integration RC 3
  ARGS qbd fit ${QBD_FIT_DATA}/yarn_elongation.csv --component polyethylene --component polystyrene
       --response elongation
  EXPECT "yarn_elongation[.]csv row 8: the components sum to 0[.]5, not 1")
qbd_cli_test(fit_mixture_refuses_stepwise LABEL integration RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/yarn_elongation.yaml --stepwise backward
  EXPECT "--stepwise is not available for a mixture fit")
qbd_cli_test(optimize_refuses_a_mixture_study LABEL integration RC 3
  ARGS qbd optimize --study ${QBD_FIT_DATA}/yarn_elongation.yaml
  EXPECT "components: mixture and blocked studies are fitted by `qbd fit` only")
qbd_cli_test(fit_blocked_montgomery_filtration_two_blocks LABEL integration
  ARGS qbd fit --study ${QBD_FIT_DATA}/filtration_two_blocks.yaml --predict 1,0,-1,1
  EXPECT "16 runs in 2 blocks [(]column block[)]" "\nintercept +60[.]0625 +1[.]1413 "
         "\nx1x3 +-9[.]0625 +1[.]1413 +-7[.]94 " "\n1 +8 +-9[.]3125" "\n2 +8 +9[.]3125"
         "Block +1387[.]5625 +1 +1387[.]5625 +- +-" "Model +5535[.]8125 +5 "
         "x1 +1870[.]5625 +1 +1870[.]5625 +89[.]76 " "x3 +390[.]0625 +1 "
         "x4 +855[.]5625 +1 " "x1x3 +1314[.]0625 +1 " "x1x4 +1105[.]5625 +1 "
         "Residual +187[.]5625 +9 +20[.]8403" "Cor Total +7110[.]9375 +15"
         "R-squared +0[.]9672" "Adj R-squared +0[.]9490" "Pred R-squared +0[.]8964"
         "PRESS +592[.]7901" "Adeq precision +24[.]838"
         "1,0,-1,1 +90[.]6250 +2[.]7956 +84[.]3010 +96[.]9490 +78[.]5155 +102[.]7345")
qbd_cli_test(fit_blocked_json_from_flags LABEL integration
  ARGS qbd fit ${QBD_FIT_DATA}/filtration_two_blocks.csv --factor temperature:-1:1
       --factor pressure:-1:1 --factor concentration:-1:1 --factor stir_rate:-1:1
       --block-column block --response filtration_rate --model x1,x3,x4,x1x3,x1x4 --json
  EXPECT "\"kind\":\"blocked\"" "\"block\":\"1\",\"runs\":8,\"effect\":-9[.]3125"
         "\"source\":\"Block\",\"ss\":1387[.]5625" "\"pred_r_squared\":0[.]8964264750")
qbd_cli_test(study_file_blocks_without_column_is_refused LABEL integration RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/bad_blocks.yaml
  EXPECT "blocks[.]colum is not a field; did you mean column[?] [(]fields: column[)]")
qbd_cli_test(design_evaluate_fds_plot LABEL integration
  ARGS qbd design --type full --factors 3 --levels 2,2,2 --model linear --evaluate
       --plot ${CMAKE_CURRENT_BINARY_DIR}/fds.png
  FILE ${CMAKE_CURRENT_BINARY_DIR}/fds.png
  EXPECT "fraction +0[.]00 +0[.]10 +0[.]20 +0[.]30 +0[.]40 +0[.]50 +0[.]60 +0[.]70 +0[.]80 +0[.]90 +1[.]00\n"
         "figure: [^\n]*fds[.]png" "SPV = p = 4")
qbd_cli_test(design_plot_without_evaluate_is_refused LABEL integration RC 3
  ARGS qbd design --type bbd --factors 3 --plot ${CMAKE_CURRENT_BINARY_DIR}/fds.png
  EXPECT "--plot draws the fraction-of-design-space curve of --evaluate: give --evaluate")
qbd_cli_test(study_file_misspelt_field_names_the_path_and_the_nearest_field LABEL integration RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/misspelt_component.yaml
  EXPECT "components[[]1[]][.]uper is not a field; did you mean upper[?] [(]fields: column, lower, upper[)]")
qbd_cli_test(schema_prints_the_study_fields_the_reader_accepts LABEL integration
  ARGS qbd schema
  EXPECT "^[{]\"[$]schema\":\"https://json-schema[.]org/draft/2020-12/schema\""
         "\"additionalProperties\":false"
         "\"components\":[{][^{]*\"type\":\"array\",\"items\":[{]\"type\":\"object\""
         "\"upper\":[{]\"description\":\"upper bound, fraction in [(]lower, 1. [(]default 1[)]\",\"type\":\"number\",\"exclusiveMinimum\":0,\"maximum\":1[}]"
         "\"range\":[{]\"description\":\"[^\"]*\",\"type\":\"array\",\"items\":[{]\"type\":\"number\"[}],\"minItems\":2,\"maxItems\":2"
         "\"required\":.\"data\".")

# Constrained mixtures and their figures (docs/qbd.md "Mixture designs", "Figures"). The flare's
# six face centroids and its acceptance 0.2902 of the L-simplex are derived in
# ../tests/mixture_design_test.cc; the actual-component equation of the shifted yarn data is the
# hand expansion of Cornell's model with x1' = (x1 - 0.1) / 0.9.
qbd_cli_test(design_extreme_vertices_flare_face_centroids
  ARGS qbd design --type extreme-vertices ${QBD_FLARE} --component binder:0.03:0.08
       --face-centroids
  EXPECT "extreme-vertices design: 14 runs, 4 components [(]8 vertices, 6 face centroids[)]"
         "\n9 +face +9 +0[.]4 +0[.]2725 +0[.]2725 +0[.]055 "
         "\n13 +face +13 +0[.]5 +0[.]235 +0[.]235 +0[.]03 ")
qbd_cli_test(design_face_centroids_need_four_components RC 3
  ARGS qbd design --type extreme-vertices --component a:0.1:0.6 --component b:0.1:0.6
       --component c:0.1:0.6 --face-centroids
  EXPECT "face centroids of dimension 2[.][.]2 need at least 4 components, got 3")
qbd_cli_test(design_extreme_vertices_evaluate_samples_the_constrained_region
  ARGS qbd design --type extreme-vertices ${QBD_FLARE} --component binder:0.03:0.08
       --edge-centroids --face-centroids --centroid --evaluate --seed 1
  EXPECT "region: the constrained mixture region [(]the implied bounds above, sum = 1[)], sampled uniformly: 20000 draws [(]seed 1[)] by rejection from the L-simplex [(]acceptance 29[.][0-9] %[)]"
         "27 runs, 10 terms, 17 residual df")
qbd_cli_test(fit_mixture_equation_in_actual_components LABEL integration
  ARGS qbd fit ${QBD_FIT_DATA}/yarn_elongation_shifted.csv --component polyethylene:0.1:1
       --component polystyrene --component polypropylene --response elongation --model quadratic
  EXPECT "Equation in actual component fractions"
         "elongation = 11[.]7000 polyethylene [+] 6[.]7988 polystyrene [+] 15[.]5148 polypropylene [+] 23[.]4568 polyethylene[*]polystyrene [+] 14[.]0741 polyethylene[*]polypropylene - 11[.]8519 polystyrene[*]polypropylene")
qbd_cli_test(fit_mixture_ternary_contour LABEL integration
  ARGS qbd fit --study ${QBD_FIT_DATA}/yarn_elongation.yaml
       --plot ${CMAKE_CURRENT_BINARY_DIR}/yarn_ternary.png
  FILE ${CMAKE_CURRENT_BINARY_DIR}/yarn_ternary.png
  EXPECT "figure: [^\n]*yarn_ternary[.]png"
         "over the ternary plane of polyethylene [(]bottom left[)], polystyrene [(]bottom right[)] and polypropylene [(]top[)]"
         "contours every 1 from 10 to 17[.] Axes: the component fractions" "the 15 design runs")
qbd_cli_test(fit_blocked_contour_of_the_average_block LABEL integration
  ARGS qbd fit --study ${QBD_FIT_DATA}/filtration_two_blocks.yaml
       --plot ${CMAKE_CURRENT_BINARY_DIR}/filtration_contour.png
  FILE ${CMAKE_CURRENT_BINARY_DIR}/filtration_contour.png
  EXPECT "figure: [^\n]*filtration_contour[.]png" "average block [(]block effects 0[)]")

# --block draws a chosen block: its surface is the average block's shifted by the block effect
# (Montgomery's filtration, effects -9.3125 and +9.3125), so the contour levels move from the
# average's 50..70 to 40..60 and 60..80, and the caption names the block.
qbd_cli_test(fit_blocked_contour_of_a_chosen_block LABEL integration
  ARGS qbd fit --study ${QBD_FIT_DATA}/filtration_two_blocks.yaml --block 2
       --plot ${CMAKE_CURRENT_BINARY_DIR}/filtration_contour_block2.png
  FILE ${CMAKE_CURRENT_BINARY_DIR}/filtration_contour_block2.png
  EXPECT "[(]filtration rate, block 2 [(]block effect [+]9[.]3125 added[)] at concentration = 0, stir rate = 0[)]; contours every 5 from 60 to 80[.]")
qbd_cli_test(fit_blocked_plot_dir_of_block_1 LABEL integration
  ARGS qbd fit --study ${QBD_FIT_DATA}/filtration_two_blocks.yaml --block 1
       --plot-dir ${CMAKE_CURRENT_BINARY_DIR}/filtration_block1
  FILE ${CMAKE_CURRENT_BINARY_DIR}/filtration_block1/filtration_rate-surface.png
  EXPECT "block 1 [(]block effect -9[.]3125 added[)][^\n]*contours every 5 from 40 to 60[.]")
qbd_cli_test(fit_blocked_unknown_block_names_the_blocks LABEL integration RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/filtration_two_blocks.yaml --block 3
       --plot ${CMAKE_CURRENT_BINARY_DIR}/filtration_contour_block3.png
  EXPECT "--block '3' is not a block of block [(]blocks 1, 2[)]")
qbd_cli_test(fit_block_without_blocks_is_refused RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/two_blenders.yaml --block 2
       --plot ${CMAKE_CURRENT_BINARY_DIR}/two_blenders_contour.png
  EXPECT "--block draws a blocked fit's block; the study has no blocks")

# Categorical factors (docs/qbd.md "Categorical factors"). Montgomery's battery life (Example 5.1,
# tests/data/battery_life.csv): both factors categorical give Table 5.5 (materials 10683.72 on
# 2 df, temperature 39118.72 on 2, interaction 9613.78 on 4, error 18230.75 on 27); temperature
# numeric with a square gives per material the quadratic through its published cell means
# (M1: 134.75, 57.25, 57.50 at 15, 70, 125 F: 57.25 - 38.625 x2 + 38.875 x2^2).
qbd_cli_test(fit_categorical_battery_life_montgomery_table_5_5
  ARGS qbd fit ${QBD_FIT_DATA}/battery_life.csv --factor material=M1,M2,M3
       --factor temperature_f=15,70,125 --response life_h --model x1,x2,x1x2 --digits 2
  EXPECT "\nx1 +10683[.]72 +2 +5341[.]86 +7[.]91 +0[.]0020\n" "\nx2 +39118[.]72 +2 "
         "\nx1x2 +9613[.]78 +4 +2403[.]44 +3[.]56 +0[.]0186\n" "\nResidual +18230[.]75 +27 "
         "\nCor Total +77646[.]97 +35" "\nx1x2\\[M1\\]\\[15\\] ")
qbd_cli_test(fit_categorical_equation_per_level_and_level_predictions
  ARGS qbd fit --study ${QBD_FIT_DATA}/battery_life.yaml --digits 3 --predict M3,70
       --predict material=M2,temperature_f=125
  EXPECT "\nx1\\[M1\\] +-50[.]333 " "\nx1x2\\^2\\[M2\\] "
         "at material = M1:\n  coded:  life_h = 57[.]250 - 38[.]625 x2 [+] 38[.]875 x2\\^2\n"
         "at material = M3:\n  coded:  life_h = 145[.]750 - 29[.]250 x2 - 31[.]000 x2\\^2\n"
         "\nx1 +16552[.]667 +2 " "\nM3,70 +145[.]750 " "\nmaterial=M2,temperature_f=125 +49[.]500 ")
qbd_cli_test(fit_categorical_unknown_level_names_the_levels RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/battery_life.yaml --predict M4,70
  EXPECT "--predict: level 'M4' of material is not one of M1, M2, M3")
qbd_cli_test(fit_categorical_square_is_refused_by_name RC 3
  ARGS qbd fit ${QBD_FIT_DATA}/battery_life.csv --factor material=M1,M2,M3
       --factor temperature_f:15:125 --response life_h --model x1,x2,x1^2
  EXPECT "model term 'x1\\^2': x1 [(]material[)] is categorical [(]levels M1, M2, M3[)]; a categorical factor has no square")
# Stepwise treats a categorical term as one group: forward selection enters temperature, material
# and their interaction (the last at Table 5.5's p 0.0186, on 4 df) and stops with all three.
qbd_cli_test(fit_categorical_stepwise_forward_keeps_material_temperature_and_interaction
  ARGS qbd fit ${QBD_FIT_DATA}/battery_life.csv --factor material=M1,M2,M3
       --factor temperature_f=15,70,125 --response life_h --model x1,x2,x1x2 --stepwise forward
  EXPECT "step 1: entered x2 [(]p = 9[.]513e-06 "
         "step 2: entered x1 [(]p = 0[.]006515 " "step 3: entered x1x2 [(]p = 0[.]01861 < alpha"
         "stopped: no eligible term has p < 0[.]05"
         "Response life_h: 1 [+] x1 [+] x2 [+] x1x2 [(]coded units[)], 36 runs"
         "\nx1x2 +9613[.]7778 +4 ")
# The fit summary's orders over categorical factors (no square of one): Linear vs Mean is
# Table 5.5's materials + temperature (10683.72 + 39118.72 on 2 + 2 df), 2FI vs Linear its
# interaction (9613.78 on 4 df, F 3.56, p 0.0186); a quadratic adds nothing and is left out.
qbd_cli_test(fit_categorical_summary_battery_life_orders
  ARGS qbd fit ${QBD_FIT_DATA}/battery_life.csv --factor material=M1,M2,M3
       --factor temperature_f=15,70,125 --response life_h --model x1,x2,x1x2 --summary
  EXPECT "\nLinear vs Mean +49802[.]4444 +4 " "\n2FI vs Linear +9613[.]7778 +4 +2403[.]4444 +3[.]56 +0[.]0186 +suggested\n"
         "\nResidual +18230[.]7500 +27 " "suggested model: 2FI ")
qbd_cli_test(fit_categorical_summary_without_a_quadratic_order
  ARGS qbd fit ${QBD_FIT_DATA}/battery_life.csv --factor material=M1,M2,M3
       --factor temperature_f=15,70,125 --response life_h --model x1,x2,x1x2 --summary --json
  EXPECT "\"order\":\"2FI\",\"aliased\":false,\"rank\":9,[^{}]*\"pred_r_squared\":0[.]58259[0-9]*[}].,\"suggested\":\"2FI\"")
# Maximising life over 60..160 h: each material's best temperature; M2 at 15 F predicts its cell
# mean 155.75, d = (155.75 - 60) / 100 = 0.9575.
qbd_cli_test(optimize_categorical_best_level_and_per_level_rows
  ARGS qbd optimize --study ${QBD_FIT_DATA}/battery_life.yaml
  EXPECT "at each of 3 level combinations" "\nmaterial = M2 +15[.]000 +155[.]750 +0[.]9575 +yes\n"
         "\nmaterial = M1 +15[.]000 +134[.]750 " "best levels: material = M2")
qbd_cli_test(desirability_categorical_at_a_level
  ARGS qbd desirability --study ${QBD_FIT_DATA}/battery_life.yaml --at material=M1,temperature=70
  EXPECT "Desirability at temperature_f = 70, material = M1" "life_h +maximize +60 +160 +57[.]2500 +0[.]0000")
# Every term of tests/data/two_blenders.yaml interacts with the blender, so blender B's map is
# the map of the quadratic fitted to B's runs alone (two_blenders_b.csv, no categorical factor).
qbd_cli_test(space_categorical_fixed_level_is_the_level_fitted_alone
  ARGS qbd space --study ${QBD_FIT_DATA}/two_blenders.yaml --grid 11 --fix blender=B
  EXPECT "at blender = B [(]mean bound[)]" "design space area fraction: 0[.]5620\n")
qbd_cli_test(space_of_blender_b_runs_alone
  ARGS qbd space ${QBD_FIT_DATA}/two_blenders_b.csv --factor fill_pct:20:60
       --factor speed_rpm:15:25 --response y:quadratic:44:52 --grid 11
  EXPECT "design space area fraction: 0[.]5620\n")
qbd_cli_test(space_categorical_maps_every_level_json
  ARGS qbd space --study ${QBD_FIT_DATA}/two_blenders.yaml --grid 11 --json
  EXPECT "\"maps\":.[{]\"levels\":\"blender = A\"" "[{]\"levels\":\"blender = B\"")
# Fit figures per level: one contour per blender (FILE-A.png, FILE-B.png), each of the level's
# fit over the numeric factors, or the one level --at names; blender B's contour spans its own
# range (36..50, the B quadratic of two_blenders.yaml) not A's (46..58).
qbd_cli_test(fit_categorical_contour_per_level
  ARGS qbd fit --study ${QBD_FIT_DATA}/two_blenders.yaml
       --plot ${CMAKE_CURRENT_BINARY_DIR}/two_blenders_contour.png
  FILE ${CMAKE_CURRENT_BINARY_DIR}/two_blenders_contour-B.png
  EXPECT "figure: [^\n]*two_blenders_contour-A[.]png\n[^\n]*[(]y [(]blender = A[)][)]; contours every 2 from 46 to 58"
         "figure: [^\n]*two_blenders_contour-B[.]png\n[^\n]*[(]y [(]blender = B[)][)]; contours every 2 from 36 to 50")
qbd_cli_test(fit_categorical_plot_dir_at_one_level
  ARGS qbd fit --study ${QBD_FIT_DATA}/two_blenders.yaml --at blender=B
       --plot-dir ${CMAKE_CURRENT_BINARY_DIR}/two_blenders_b_figures
  FILE ${CMAKE_CURRENT_BINARY_DIR}/two_blenders_b_figures/y-B-perturbation.png
  EXPECT "figure: [^\n]*y-B-contour[.]png" "figure: [^\n]*y-B-surface[.]png"
         "figure: [^\n]*y-B-interaction[.]png")
qbd_cli_test(fit_categorical_axis_is_refused_by_name RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/two_blenders.yaml --axes 1,3
       --plot ${CMAKE_CURRENT_BINARY_DIR}/two_blenders_contour.png
  EXPECT "--axes: x3 [(]blender[)] is categorical: it cannot be an axis of the map")
qbd_cli_test(fit_categorical_plot_needs_two_numeric_factors RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/battery_life.yaml
       --plot ${CMAKE_CURRENT_BINARY_DIR}/battery_contour.png
  EXPECT "--plot and --plot-dir draw a plane of two numeric factors; the study has 1 numeric")
# Proven acceptable ranges at one level: without coefficient uncertainty the box depends on the
# mean equations alone, and blender B's is the quadratic fitted to B's runs alone (see above),
# so both give the same ranges.
qbd_cli_test(par_categorical_at_a_level_is_the_level_fitted_alone
  ARGS qbd par --study ${QBD_FIT_DATA}/two_blenders.yaml --coefficients none
       --at 40,20,B
  EXPECT "at blender = B [(]the level's fit[)]" "\nfill_pct +40[.]000 +37[.]193 +42[.]807 +0[.]1404\n"
         "\nspeed_rpm +20[.]000 +19[.]307 +20[.]693 +0[.]1387\n")
qbd_cli_test(par_of_blender_b_runs_alone
  ARGS qbd par ${QBD_FIT_DATA}/two_blenders_b.csv --factor fill_pct:20:60
       --factor speed_rpm:15:25 --response y:quadratic:44:52 --coefficients none --at 40,20
  EXPECT "\nfill_pct +40[.]000 +37[.]193 +42[.]807 +0[.]1404\n"
         "\nspeed_rpm +20[.]000 +19[.]307 +20[.]693 +0[.]1387\n")
qbd_cli_test(par_categorical_needs_a_level RC 3
  ARGS qbd par --study ${QBD_FIT_DATA}/two_blenders.yaml
  EXPECT "factors\\[2\\] [(]blender[)] is categorical [(]levels A, B[)]: proven acceptable ranges are ranges of numeric factors at one level; give --fix FACTOR=LEVEL")

# Designs with categorical factors: the numeric design crossed with every level combination
# (docs/qbd.md "Categorical factors"). A 3 x 2 general full factorial with two replicates has
# 3 * 2 * 2 = 12 runs (Montgomery, Design and Analysis of Experiments, sec. 5.3); the crossed
# design's D-efficiency is the product of its parts' (a Kronecker product's determinant): 100 %
# for x1 on two levels times 100 * 3^(2/3 - 1) = 69.34 % for one replicate of an effect-coded
# three-level factor (../tests/categorical_test.cc, QbdCategoricalDesign.*).
qbd_cli_test(design_general_factorial_3x2_two_replicates
  ARGS qbd design --type full --factor material=M1,M2,M3 --factor temp=T1,T2 --replicates 2
  EXPECT "full design: 12 runs, 2 factors [(]0 numeric x 6 level combinations of material, temp[)], 2 replicates"
         "run +std +type +material +temp\n" "\n1 +1 +factorial +M1 +T1\n"
         "\n6 +6 +factorial +M3 +T2\n" "\n12 +12 +factorial +M3 +T2\n")
qbd_cli_test(design_crossed_factorial_csv_names_the_levels
  ARGS qbd design --type full --factor fill:30:70 --factor blender=A,B,C --model x1,x2,x1x2
       --evaluate --csv
  EXPECT "^run,std,type,fill,blender\n1,1,level,30,A\n2,2,level,70,A\n3,3,level,30,B\n"
         "\n6,6,level,70,C\n")
qbd_cli_test(design_crossed_factorial_d_efficiency_is_the_product
  ARGS qbd design --type full --factor fill:30:70 --factor blender=A,B,C --model x1,x2,x1x2
       --evaluate
  EXPECT "1 [+] x1 [+] x2[[]A[]] [+] x2[[]B[]] [+] x1x2[[]A[]] [+] x1x2[[]B[]]"
         "x every level combination of blender [(]3[)], equally weighted"
         "D-efficiency 69[.]34 % ")
qbd_cli_test(design_d_optimal_crossed_candidates_full_rank
  ARGS qbd design --type d-optimal --factor fill:30:70 --factor speed:15:25
       --factor blender=A,B,C --model x1,x2,x3,x1x2,x1^2,x2^2,x1x3,x2x3 --runs 16 --evaluate
       --json
  EXPECT "\"model\":\"1 [+] x1 [+] x2 [+] x3[[]A[]] [+] x3[[]B[]] [+] x1x2 [+] x1\\^2 [+] x2\\^2 [+] x1x3[[]A[]] [+] x1x3[[]B[]] [+] x2x3[[]A[]] [+] x2x3[[]B[]]\""
         "\"candidates\":\"3-level grid x 3 level combinations\",\"candidate_count\":27"
         "[{]\"name\":\"blender\",\"levels\":.\"A\",\"B\",\"C\".[}]"
         "\"levels\":.\"C\".[}]" "\"runs\":16,\"terms_count\":12,\"residual_df\":4")
qbd_cli_test(design_d_optimal_from_candidates_with_a_level_column
  ARGS qbd design --type d-optimal --factor fill:30:70 --factor blender=A,B
       --candidates ${CMAKE_CURRENT_SOURCE_DIR}/tests/candidates_with_levels.csv
       --model x1,x2,x1x2 --runs 6 --csv
  EXPECT "^run,candidate,fill,blender\n" ",30,A\n" ",70,B\n")
qbd_cli_test(design_box_behnken_of_categorical_factors_only_is_refused RC 3
  ARGS qbd design --type bbd --factor blender=A,B
  EXPECT "--type bbd needs a numeric factor; categorical factors alone make a full [(]general[)] factorial")
qbd_cli_test(design_categorical_square_in_the_model_is_refused RC 3
  ARGS qbd design --type d-optimal --factor fill:30:70 --factor blender=A,B --model x1,x2,x2^2
  EXPECT "model term 'x2\\^2': x2 [(]blender[)] is categorical [(]levels A, B[)]")

# The study file's value ranges: the schema validates every study file of the repository, and
# each kind of range the reader refuses (naming the field path and the range) it refuses too.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME qbd.cli.study_schema_ranges_and_example_files
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_study_schema.py
                 $<TARGET_FILE:blendsim-qbd> ${PROJECT_SOURCE_DIR})
set_tests_properties(qbd.cli.study_schema_ranges_and_example_files PROPERTIES LABELS unit
                     TIMEOUT 120)
# A mixture study's total (tests/data/yarn_elongation_percent.yaml: the shifted yarn blends in
# percent): the equation in amounts a_i = 100 x_i, each degree-m coefficient the actual-fraction
# one over 100^m (23.4568 / 100^2 for polyethylene*polystyrene); tests/check_mixture_total.py
# evaluates it at five blends against the pseudocomponent model's predictions (1e-10).
qbd_cli_test(fit_mixture_equation_in_original_units LABEL integration
  ARGS qbd fit --study ${QBD_FIT_DATA}/yarn_elongation_percent.yaml
  EXPECT "Equation in original units [(]amounts a_i = 100 x_i, the study's total"
         "elongation = 0[.]11700000 polyethylene [+] 0[.]06798765 polystyrene [+] 0[.]15514815 polypropylene [+] 0[.]00234568 polyethylene[*]polystyrene [+] 0[.]00140741 polyethylene[*]polypropylene - 0[.]00118519 polystyrene[*]polypropylene\n")
add_test(NAME qbd.cli.mixture_total_equation_equals_the_pseudocomponent_model
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_mixture_total.py
                 $<TARGET_FILE:blendsim-qbd> ${QBD_FIT_DATA}/yarn_elongation_percent.yaml)
set_tests_properties(qbd.cli.mixture_total_equation_equals_the_pseudocomponent_model
                     PROPERTIES LABELS integration TIMEOUT 120)
qbd_cli_test(study_file_total_without_components_is_refused LABEL integration RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/battery_life_with_total.yaml
  EXPECT "total: the mixture total applies to a mixture study; give components")
qbd_cli_test(fit_mixture_ternary_slice_of_four_components LABEL integration
  ARGS qbd fit --study ${QBD_FIT_DATA}/four_components_speed.yaml --axes 1,2,4
       --at 0.25,0.25,0.3,0.2,20 --plot ${CMAKE_CURRENT_BINARY_DIR}/four_components_slice.png
  FILE ${CMAKE_CURRENT_BINARY_DIR}/four_components_slice.png
  EXPECT "ternary plane of a [(]bottom left[)], b [(]bottom right[)] and d [(]top[)]"
         "A slice: c = 0[.]3 [(]x'3 = 0[.]3[)] held, the plotted three sharing 0[.]7"
         "Process factors at speed = 20" "2 runs have none of the three components"
         "the 28 design runs")
qbd_cli_test(fit_mixture_ternary_axes_must_differ LABEL integration RC 3
  ARGS qbd fit --study ${QBD_FIT_DATA}/four_components_speed.yaml --axes 1,2,2
       --plot ${CMAKE_CURRENT_BINARY_DIR}/four_components_slice.png
  EXPECT "--axes '1,2,2': three different components")
