riasmc_add_qtest(tst_cli SOURCES tst_cli.cpp LIBS riasmc_app Qt6::Gui LABELS app TIMEOUT 300)
add_dependencies(tst_cli riasmc-tuner)
riasmc_add_qtest(tst_run_config SOURCES tst_run_config.cpp LIBS riasmc_app LABELS app)
