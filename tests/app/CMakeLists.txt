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
