# Project-wide compile settings and helpers.

add_library(riasmc_warnings INTERFACE)
target_compile_options(riasmc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local
  -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual)
if(RIASMC_WERROR)
  target_compile_options(riasmc_warnings INTERFACE -Werror)
endif()

if(RIASMC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# What the installed programs and plugins are linked with (a binary meant to run with file
# capabilities must be hardened; lintian checks bindnow and relro): full RELRO, symbols bound
# at load time. Link options only: the libraries under them are not rebuilt.
function(riasmc_hardened target)
  target_link_options(${target} PRIVATE -Wl,-z,relro -Wl,-z,now)
endfunction()

# The folder of the tests' fake device backend (tests/devices), apart from the real plugins.
set(RIASMC_FAKE_PLUGIN_DIR ${CMAKE_BINARY_DIR}/bin/test-plugins)

# riasmc_add_qtest(NAME SOURCES src... LIBS lib... [LABELS l...] [TIMEOUT s])
# One QtTest executable registered with CTest; runs with the offscreen platform. It knows
# the build's programs (RIASMC_BIN_DIR), the sources (RIASMC_SOURCE_DIR) and the fake
# backend's folder (FAKE_PLUGIN_DIR).
function(riasmc_add_qtest name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE Qt6::Test riasmc_warnings ${T_LIBS})
  target_compile_definitions(${name} PRIVATE RIASMC_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    RIASMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FAKE_PLUGIN_DIR="${RIASMC_FAKE_PLUGIN_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen;RIASMC_PLUGIN_PATH=${RIASMC_PLUGIN_OUTPUT_DIR}")
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# riasmc_add_simulator(NAME SOURCES src... LIBS lib...): a device simulator program (Qt-free),
# with the version it reports, riasmc_core for its plants (--plant sma), installed beside
# riasmc-tuner.
function(riasmc_add_simulator name)
  cmake_parse_arguments(S "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${S_SOURCES})
  target_link_libraries(${name} PRIVATE ${S_LIBS} riasmc_core riasmc_warnings)
  set_target_properties(${name} PROPERTIES AUTOMOC OFF)
  target_compile_definitions(${name} PRIVATE RIASMC_VERSION="${PROJECT_VERSION}")
  riasmc_hardened(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
