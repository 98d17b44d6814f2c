riasmc_add_qtest(tst_cli SOURCES tst_cli.cpp LIBS riasmc_app Qt6::Gui LABELS app TIMEOUT 300)
add_dependencies(tst_cli riasmc-tuner)
riasmc_add_qtest(tst_cli_guarantees SOURCES tst_cli_guarantees.cpp LIBS Qt6::Core LABELS app
  TIMEOUT 300)
add_dependencies(tst_cli_guarantees riasmc-tuner riasmc_device_sim)
riasmc_add_qtest(tst_run_config SOURCES tst_run_config.cpp LIBS riasmc_app LABELS app)
# identify and compare (the SMA rig's commands): only with the SMA model in the build.
if(NOT sma IN_LIST RIASMC_EXCLUDE)
  riasmc_add_qtest(tst_sma_cli SOURCES tst_sma_cli.cpp LIBS riasmc_app Qt6::Gui LABELS app sma
    TIMEOUT 300)
  add_dependencies(tst_sma_cli riasmc-tuner)
endif()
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
