# EtherCAT backend tests: codec, virtual segment rules, mapping, master, device (UDP on
# 127.0.0.1 only), raw transport in a private network namespace, the simulator program and
# the plugin loader. Helpers: ethercat_test_rig.h (segment served over UDP), paced_loop.h.
set(_ec_helpers ethercat_test_rig.h paced_loop.h)

riasmc_add_qtest(tst_ec_frame SOURCES tst_ec_frame.cpp
  LIBS riasmc_ethercat LABELS ethercat TIMEOUT 30)
riasmc_add_qtest(tst_ec_process_mapping SOURCES tst_ec_process_mapping.cpp
  LIBS riasmc_ethercat LABELS ethercat TIMEOUT 30)
riasmc_add_qtest(tst_virtual_segment SOURCES tst_virtual_segment.cpp
  LIBS riasmc_ethercat_sim LABELS ethercat TIMEOUT 30)
riasmc_add_qtest(tst_ec_master SOURCES tst_ec_master.cpp ${_ec_helpers}
  LIBS riasmc_ethercat_sim LABELS ethercat TIMEOUT 60)
riasmc_add_qtest(tst_ec_coe SOURCES tst_ec_coe.cpp ${_ec_helpers}
  LIBS riasmc_ethercat_sim LABELS ethercat TIMEOUT 60)
riasmc_add_qtest(tst_ethercat_device SOURCES tst_ethercat_device.cpp ${_ec_helpers}
  LIBS riasmc_ethercat_sim LABELS ethercat TIMEOUT 120)
riasmc_add_qtest(tst_ec_raw_transport SOURCES tst_ec_raw_transport.cpp ${_ec_helpers}
  LIBS riasmc_ethercat_sim LABELS ethercat TIMEOUT 60)
riasmc_add_qtest(tst_ethercat_sim_program SOURCES tst_ethercat_sim_program.cpp ${_ec_helpers}
  LIBS riasmc_ethercat LABELS ethercat TIMEOUT 60)
add_dependencies(tst_ethercat_sim_program riasmc-ethercat-sim)
riasmc_add_qtest(tst_ethercat_plugin SOURCES tst_ethercat_plugin.cpp
  LIBS riasmc_device_plugin LABELS ethercat TIMEOUT 30)
add_dependencies(tst_ethercat_plugin riasmc_device_ethercat)

# Benchmark: prints the cyclic round-trip percentiles (ctest -L bench).
add_executable(bench_ethercat_cycle bench_ethercat_cycle.cpp ${_ec_helpers})
target_link_libraries(bench_ethercat_cycle PRIVATE riasmc_ethercat_sim riasmc_warnings)
set_target_properties(bench_ethercat_cycle PROPERTIES AUTOMOC OFF)
add_test(NAME bench_ethercat_cycle COMMAND bench_ethercat_cycle)
set_tests_properties(bench_ethercat_cycle PROPERTIES LABELS bench TIMEOUT 60)

# Benchmark: the round trip over a veth pair, ours and (when built outside the tree) SOEM's
# simple_ng side by side; skipped (77) without the privileges for a network namespace.
add_executable(bench_ethercat_veth bench_ethercat_veth.cpp)
target_link_libraries(bench_ethercat_veth PRIVATE riasmc_ethercat_sim riasmc_warnings)
set_target_properties(bench_ethercat_veth PROPERTIES AUTOMOC OFF)
add_test(NAME bench_ethercat_veth COMMAND bench_ethercat_veth)
set_tests_properties(bench_ethercat_veth PROPERTIES LABELS bench TIMEOUT 120 SKIP_RETURN_CODE 77)

# The command line against the simulator program over UDP (runs, refusals, faults).
riasmc_add_qtest(tst_ethercat_cli SOURCES tst_ethercat_cli.cpp ../common/tuner_process.h
  LABELS ethercat TIMEOUT 120)
add_dependencies(tst_ethercat_cli riasmc-tuner riasmc-ethercat-sim riasmc_device_ethercat)

# The frame parser under libFuzzer (clang++; skipped without it), a fixed number of runs.
find_program(RIASMC_CLANGXX NAMES clang++ clang++-14 clang++-15)
add_test(NAME ethercat_frame_libfuzzer COMMAND sh ${PROJECT_SOURCE_DIR}/tests/serial/run_libfuzzer.sh
  "${RIASMC_CLANGXX}" ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer 200000
  tests/ethercat/fuzz_ec_frame.cpp devices/ethercat/ec_frame.cpp)
set_tests_properties(ethercat_frame_libfuzzer PROPERTIES SKIP_RETURN_CODE 77
  LABELS "ethercat;fuzz" TIMEOUT 300)
