# The serial backend: protocol codec (shared with the AVR firmware), host device on
# QSerialPort, its Qt plugin, and the pseudo-terminal device simulator.
# Protocol: docs/serial-protocol.md.

# Codec and device-side protocol logic: Qt-free and STL-free (the firmware compiles the same
# sources with avr-g++).
add_library(riasmc_serial_codec STATIC
  codec/crc16.cpp codec/crc16.h
  codec/cobs.cpp codec/cobs.h
  codec/frame_encoder.cpp codec/frame_encoder.h
  codec/frame_decoder.cpp codec/frame_decoder.h
  codec/messages.cpp codec/messages.h
  codec/device_endpoint.cpp codec/device_endpoint.h
  codec/device_hardware.h codec/byte_io.h codec/protocol.h
)
target_include_directories(riasmc_serial_codec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_serial_codec PRIVATE riasmc_warnings)
set_target_properties(riasmc_serial_codec PROPERTIES AUTOMOC OFF)

# Host side: the Device on QSerialPort in its own I/O thread.
add_library(riasmc_serial_host STATIC
  host/serial_device.cpp host/serial_device.h
  host/serial_link.cpp host/serial_link.h
  ../latest_value.h
)
target_include_directories(riasmc_serial_host PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_serial_host PUBLIC riasmc_device riasmc_serial_codec Qt6::Core Qt6::SerialPort
  PRIVATE riasmc_warnings)
set_target_properties(riasmc_serial_host PROPERTIES AUTOMOC OFF)

# The Qt plugin: a factory over SerialDevice.
riasmc_add_device_plugin(riasmc_device_serial
  SOURCES plugin/serial_plugin.cpp plugin/serial.json
  LIBS riasmc_serial_host)

# The device simulator on a pseudo-terminal (library for the tests, program for people).
# The library needs only core/plant.h (header); the program links riasmc_core for --plant sma.
add_library(riasmc_serial_sim STATIC
  sim/serial_simulator.cpp sim/serial_simulator.h
  sim/pseudo_terminal.cpp sim/pseudo_terminal.h
)
target_include_directories(riasmc_serial_sim PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(riasmc_serial_sim PUBLIC riasmc_serial_codec riasmc_device_common Threads::Threads
  PRIVATE riasmc_warnings)
set_target_properties(riasmc_serial_sim PROPERTIES AUTOMOC OFF)

riasmc_add_simulator(riasmc-serial-sim SOURCES sim/sim_main.cpp
  LIBS riasmc_serial_sim riasmc_device_common)

# The AVR firmware (devices/serial/firmware): built by a test when avr-g++ is installed.
find_program(RIASMC_AVR_GXX avr-g++)
find_program(RIASMC_AVR_OBJCOPY avr-objcopy)
find_program(RIASMC_AVR_SIZE avr-size)
set(RIASMC_SERIAL_FIRMWARE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/firmware CACHE INTERNAL "")
# The repository root (this folder is devices/serial).
get_filename_component(_riasmc_serial_repo ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(RIASMC_SERIAL_REPO ${_riasmc_serial_repo} CACHE INTERNAL "")
