# Tests of the serial backend (devices/serial). The pseudo-terminal tests talk to a real pty.
set(_codec riasmc_serial_codec)
riasmc_add_qtest(tst_crc16 SOURCES tst_crc16.cpp LIBS ${_codec} LABELS serial TIMEOUT 30)
riasmc_add_qtest(tst_serial_device SOURCES tst_serial_device.cpp serial_test_support.h
  LIBS riasmc_serial_host riasmc_serial_sim riasmc_core LABELS serial TIMEOUT 120)
riasmc_add_qtest(tst_cobs SOURCES tst_cobs.cpp LIBS ${_codec} LABELS serial TIMEOUT 30)
riasmc_add_qtest(tst_frame_decoder SOURCES tst_frame_decoder.cpp LIBS ${_codec} LABELS serial TIMEOUT 30)
riasmc_add_qtest(tst_frame_decoder_fuzz SOURCES tst_frame_decoder_fuzz.cpp LIBS ${_codec} LABELS serial TIMEOUT 120)
riasmc_add_qtest(tst_messages SOURCES tst_messages.cpp LIBS ${_codec} LABELS serial TIMEOUT 30)
riasmc_add_qtest(tst_device_endpoint SOURCES tst_device_endpoint.cpp LIBS ${_codec} LABELS serial TIMEOUT 30)
riasmc_add_qtest(tst_latest_value SOURCES tst_latest_value.cpp LIBS riasmc_serial_host LABELS serial TIMEOUT 60)
riasmc_add_qtest(tst_serial_plugin SOURCES tst_serial_plugin.cpp
  LIBS riasmc_device_plugin riasmc_serial_sim LABELS serial TIMEOUT 60)
add_dependencies(tst_serial_plugin riasmc_device_serial)
riasmc_add_qtest(tst_serial_sim SOURCES tst_serial_sim.cpp LIBS riasmc_serial_host LABELS serial TIMEOUT 60)
add_dependencies(tst_serial_sim riasmc-serial-sim)

# The AVR firmware compiles with Debian's gcc-avr (skipped, with a message, without it).
if(RIASMC_AVR_GXX AND RIASMC_AVR_OBJCOPY AND RIASMC_AVR_SIZE)
  add_test(NAME serial_firmware_build COMMAND ${CMAKE_COMMAND}
    -DAVR_GXX=${RIASMC_AVR_GXX} -DAVR_OBJCOPY=${RIASMC_AVR_OBJCOPY} -DAVR_SIZE=${RIASMC_AVR_SIZE}
    -DREPO=${RIASMC_SERIAL_REPO} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/firmware
    -P ${RIASMC_SERIAL_FIRMWARE_DIR}/build_firmware.cmake)
else()
  add_test(NAME serial_firmware_build COMMAND sh -c
    "echo 'avr-g++/avr-objcopy/avr-size not found: firmware build SKIPPED (apt-get install gcc-avr avr-libc binutils-avr, then re-run cmake)'; exit 77")
  set_tests_properties(serial_firmware_build PROPERTIES SKIP_RETURN_CODE 77)
endif()
set_tests_properties(serial_firmware_build PROPERTIES LABELS "serial;firmware" TIMEOUT 120)

# Bonus: the decoder under libFuzzer (clang++), a fixed number of runs.
find_program(RIASMC_CLANGXX NAMES clang++ clang++-14 clang++-15)
set(RIASMC_RUN_LIBFUZZER ${CMAKE_CURRENT_SOURCE_DIR}/run_libfuzzer.sh CACHE INTERNAL "")
add_test(NAME serial_decoder_libfuzzer COMMAND sh ${RIASMC_RUN_LIBFUZZER}
  "${RIASMC_CLANGXX}" ${RIASMC_SERIAL_REPO} ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer 200000
  tests/serial/fuzz_frame_decoder.cpp devices/serial/codec/crc16.cpp devices/serial/codec/cobs.cpp
  devices/serial/codec/frame_encoder.cpp devices/serial/codec/frame_decoder.cpp)
# The message layer (INFO strings and ranges, MEASUREMENT, ERROR) and the host's sanitising of
# device text.
add_test(NAME serial_messages_libfuzzer COMMAND sh ${RIASMC_RUN_LIBFUZZER}
  "${RIASMC_CLANGXX}" ${RIASMC_SERIAL_REPO} ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer 60000
  tests/serial/fuzz_messages.cpp devices/serial/codec/messages.cpp devices/device.cpp)
set_tests_properties(serial_decoder_libfuzzer serial_messages_libfuzzer PROPERTIES
  SKIP_RETURN_CODE 77 LABELS "serial;fuzz" TIMEOUT 300)

# The pty timing test (>= 99 % fresh cycles at 200 Hz) must not share the CPUs with other
# tests: the pty's kernel worker runs at normal priority.
set_tests_properties(tst_serial_device PROPERTIES RUN_SERIAL TRUE)

# The command line against the simulator program on a pty (exit codes, the record, refusals).
riasmc_add_qtest(tst_serial_cli SOURCES tst_serial_cli.cpp ../common/tuner_process.h
  LABELS serial TIMEOUT 120)
add_dependencies(tst_serial_cli riasmc-tuner riasmc-serial-sim riasmc_device_serial)
set_tests_properties(tst_serial_cli PROPERTIES RUN_SERIAL TRUE)

# The command line against a hostile device (tests/serial/hostile_device.h) on a real pty.
riasmc_add_qtest(tst_serial_hostile SOURCES tst_serial_hostile.cpp hostile_device.h
  ../common/tuner_process.h LIBS riasmc_serial_sim LABELS serial TIMEOUT 180)
add_dependencies(tst_serial_hostile riasmc-tuner riasmc_device_serial)

# The firmware itself in simavr (Debian libsimavr-dev): tests/serial/avr_board.* is the
# harness, the ELF comes from serial_firmware_build (a fixture), the host is the plugin.
find_path(RIASMC_SIMAVR_INCLUDE_DIR sim_avr.h PATH_SUFFIXES simavr)
find_library(RIASMC_SIMAVR_LIBRARY simavr)
if(RIASMC_SIMAVR_INCLUDE_DIR AND RIASMC_SIMAVR_LIBRARY AND RIASMC_AVR_GXX AND RIASMC_AVR_OBJCOPY
   AND RIASMC_AVR_SIZE)
  riasmc_add_qtest(tst_serial_avr SOURCES tst_serial_avr.cpp avr_board.cpp avr_board.h board_clock_run.h
    LIBS riasmc_device_plugin riasmc_serial_sim riasmc_engine ${RIASMC_SIMAVR_LIBRARY}
    LABELS "serial;firmware" TIMEOUT 180)
  target_include_directories(tst_serial_avr SYSTEM PRIVATE ${RIASMC_SIMAVR_INCLUDE_DIR})
  target_compile_definitions(tst_serial_avr PRIVATE
    RIASMC_AVR_FIRMWARE_ELF="${CMAKE_CURRENT_BINARY_DIR}/firmware/riasmc_serial_fw.elf")
  add_dependencies(tst_serial_avr riasmc_device_serial)
  # A minute on a board 0.5 % fast and one 0.5 % slow (prints; label bench).
  riasmc_add_qtest(bench_serial_clock SOURCES bench_serial_clock.cpp avr_board.cpp avr_board.h
    board_clock_run.h LIBS riasmc_device_plugin riasmc_serial_sim riasmc_engine
    ${RIASMC_SIMAVR_LIBRARY} LABELS bench TIMEOUT 300)
  target_include_directories(bench_serial_clock SYSTEM PRIVATE ${RIASMC_SIMAVR_INCLUDE_DIR})
  target_compile_definitions(bench_serial_clock PRIVATE
    RIASMC_AVR_FIRMWARE_ELF="${CMAKE_CURRENT_BINARY_DIR}/firmware/riasmc_serial_fw.elf")
  add_dependencies(bench_serial_clock riasmc_device_serial)
  set_tests_properties(bench_serial_clock PROPERTIES FIXTURES_REQUIRED avr_firmware RUN_SERIAL TRUE)
  set_tests_properties(serial_firmware_build PROPERTIES FIXTURES_SETUP avr_firmware)
  set_tests_properties(tst_serial_avr PROPERTIES FIXTURES_REQUIRED avr_firmware RUN_SERIAL TRUE)
  # Under the asan preset: what simavr itself never frees (see simavr.supp).
  set_property(TEST tst_serial_avr APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/simavr.supp:print_suppressions=0")
else()
  add_test(NAME tst_serial_avr COMMAND sh -c
    "echo 'simavr or avr-g++ not found: firmware-in-simavr test SKIPPED (apt-get install libsimavr-dev gcc-avr avr-libc binutils-avr, then re-run cmake)'; exit 77")
  set_tests_properties(tst_serial_avr PROPERTIES SKIP_RETURN_CODE 77 LABELS "serial;firmware")
endif()
