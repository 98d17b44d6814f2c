riasmc_add_qtest(tst_cli SOURCES tst_cli.cpp LIBS riasmc_app Qt6::Gui LABELS app TIMEOUT 300)
add_dependencies(tst_cli riasmc-tuner)
riasmc_add_qtest(tst_cli_guarantees SOURCES tst_cli_guarantees.cpp LIBS Qt6::Core LABELS app
  TIMEOUT 300)
add_dependencies(tst_cli_guarantees riasmc-tuner riasmc_device_sim)
riasmc_add_qtest(tst_run_config SOURCES tst_run_config.cpp LIBS riasmc_app LABELS app)
# The run controller headless: transitions, refusals, E-STOP, faults (the fake backend).
riasmc_add_qtest(tst_run_controller SOURCES tst_run_controller.cpp LIBS riasmc_app LABELS app
  TIMEOUT 180)
add_dependencies(tst_run_controller riasmc-tuner riasmc_device_sim) # the fake backend: tests/devices
riasmc_add_qtest(tst_cli_options SOURCES tst_cli_options.cpp LIBS riasmc_app LABELS app)
# identify and compare (the SMA rig's commands).
riasmc_add_qtest(tst_sma_cli SOURCES tst_sma_cli.cpp LIBS riasmc_app Qt6::Gui LABELS app sma
  TIMEOUT 300)
add_dependencies(tst_sma_cli riasmc-tuner)
# run --health: the starving warning on a constant reference, none on the shipped presets.
riasmc_add_qtest(tst_health_cli SOURCES tst_health_cli.cpp LIBS riasmc_app LABELS app sma
  TIMEOUT 300)
add_dependencies(tst_health_cli riasmc-tuner)
# calibrate and run --twin (the calibration experiment recorded, fitted, the twin's alarm).
riasmc_add_qtest(tst_calibrate_cli SOURCES tst_calibrate_cli.cpp LIBS Qt6::Core LABELS app sma
  TIMEOUT 600)
add_dependencies(tst_calibrate_cli riasmc-tuner riasmc_device_sim)
# The streaming runner: flat RSS, runs larger than memory, SIGKILL at any time.
riasmc_add_qtest(tst_streaming SOURCES tst_streaming.cpp LIBS riasmc_core LABELS app TIMEOUT 300)
add_dependencies(tst_streaming riasmc-tuner riasmc_device_sim)
# Benchmark: whole-process steps/s with and without CSV, peak RSS 10^5..10^7 steps.
add_executable(bench_run bench_run.cpp)
target_link_libraries(bench_run PRIVATE riasmc_warnings)
target_compile_definitions(bench_run PRIVATE RIASMC_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(bench_run riasmc-tuner riasmc_device_sim)
add_test(NAME bench_run COMMAND bench_run)
set_tests_properties(bench_run PROPERTIES LABELS bench TIMEOUT 600
  ENVIRONMENT "RIASMC_PLUGIN_PATH=${RIASMC_PLUGIN_OUTPUT_DIR}")
# The tuner: weight modes, evaluation, spaces, tune/plan/shard/merge as the real binary.
riasmc_add_qtest(tst_tune SOURCES tst_tune.cpp LIBS riasmc_app Qt6::Gui LABELS app sma
  TIMEOUT 600)
add_dependencies(tst_tune riasmc-tuner)
riasmc_add_qtest(bench_tune SOURCES bench_tune.cpp LIBS riasmc_app LABELS bench TIMEOUT 600)
# The launchers on GNU parallel and a real single-node Slurm started by the test (skipped,
# with the reason, where the daemons cannot start).
add_test(NAME tst_tune_launchers
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tune_slurm_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(tst_tune_launchers PROPERTIES LABELS "app;sma" TIMEOUT 600 SKIP_RETURN_CODE 77)
# Run files (CSV + sidecar) read by pandas, Octave and the loaders of resources/tools.
riasmc_add_qtest(tst_run_files SOURCES tst_run_files.cpp LIBS riasmc_app LABELS app TIMEOUT 300)
add_dependencies(tst_run_files riasmc-tuner)
# The command-line conventions of every program: --help, --version, --opt=value, locales,
# and the live UDP stream.
riasmc_add_qtest(tst_cli_conventions SOURCES tst_cli_conventions.cpp LIBS riasmc_app Qt6::Network
  LABELS app TIMEOUT 300)
add_dependencies(tst_cli_conventions riasmc-tuner riasmc-serial-sim riasmc-ethercat-sim)
# The third hardening pass (docs/guarantees.md): input files, empty values, duplicate keys,
# each command's --help and --version, standard output errors, same-file outputs, byte names.
riasmc_add_qtest(tst_cli_hardening SOURCES tst_cli_hardening.cpp LIBS Qt6::Core LABELS app
  TIMEOUT 300)
add_dependencies(tst_cli_hardening riasmc-tuner)
