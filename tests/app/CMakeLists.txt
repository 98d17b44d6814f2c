riasmc_add_qtest(tst_cli SOURCES tst_cli.cpp LIBS riasmc_app Qt6::Gui LABELS app TIMEOUT 300)
add_dependencies(tst_cli riasmc-tuner)
riasmc_add_qtest(tst_run_config SOURCES tst_run_config.cpp LIBS riasmc_app LABELS app)
# identify and compare (the SMA rig's commands): only with the SMA model in the build.
if(NOT sma IN_LIST RIASMC_EXCLUDE)
  riasmc_add_qtest(tst_sma_cli SOURCES tst_sma_cli.cpp LIBS riasmc_app Qt6::Gui LABELS app sma
    TIMEOUT 300)
  add_dependencies(tst_sma_cli riasmc-tuner)
endif()
# The tuner: weight modes, evaluation, spaces, tune/plan/shard/merge as the real binary.
if(NOT sma IN_LIST RIASMC_EXCLUDE)
  riasmc_add_qtest(tst_tune SOURCES tst_tune.cpp LIBS riasmc_app Qt6::Gui LABELS app sma
    TIMEOUT 600)
  add_dependencies(tst_tune riasmc-tuner)
endif()
