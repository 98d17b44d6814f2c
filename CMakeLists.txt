cmake_minimum_required(VERSION 3.22)
project(riasmc-tuner VERSION 0.1.0 DESCRIPTION "Tuning and monitoring of a robust indirect adaptive sliding-mode controller" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(RIASMC_BUILD_TESTS "Build the QtTest suites and benchmarks" ON)
option(RIASMC_BUILD_GUI "Build the Qt Widgets GUI (OFF: the command line alone, no Qt Widgets/Charts)" ON)
option(RIASMC_WERROR "Treat warnings as errors" OFF)
option(RIASMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# Every binary lands in one folder, so plugins sit beside the executable and tests find both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(RIASMC_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/bin/plugins)

include(GNUInstallDirs)
include(cmake/riasmc.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Qt: only the modules of what is built. Gui draws the plots (PNG) of the command line too;
# SerialPort is the serial backend's; Network (a UDP listener) and Test are the tests'.
set(RIASMC_QT_COMPONENTS Core Gui SerialPort)
if(RIASMC_BUILD_GUI)
  list(APPEND RIASMC_QT_COMPONENTS Widgets Charts)
endif()
if(RIASMC_BUILD_TESTS)
  list(APPEND RIASMC_QT_COMPONENTS Network Test)
endif()
find_package(Qt6 6.2 REQUIRED COMPONENTS ${RIASMC_QT_COMPONENTS})
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

enable_testing()

add_subdirectory(core)
add_subdirectory(devices)
add_subdirectory(resources)
if(RIASMC_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
if(RIASMC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
include(cmake/packaging.cmake)
