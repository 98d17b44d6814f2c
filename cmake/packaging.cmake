# Installation (GNUInstallDirs), man pages, shell completion, AppStream metainfo and the
# Debian package (CPack: `cpack -G DEB` in the build folder, or `cmake --build . -t package`).
#
#   bin/riasmc-tuner, riasmc-serial-sim, riasmc-ethercat-sim
#   lib/riasmc-tuner/plugins/        device backends (found relative to the executable)
#   share/riasmc-tuner/presets/      the built-in presets as files, to copy and edit
#   share/riasmc-tuner/tools/        riasmc_run.py and riasmc_load_run.m (run loaders)
#   share/doc/riasmc-tuner/          README, LICENSE, docs/
#   share/man/man1/                  generated with help2man from --help at build time
#   share/bash-completion/completions/
#   share/metainfo/, share/applications/, share/icons/

set(RIASMC_METAINFO ${PROJECT_SOURCE_DIR}/resources/io.github.riasmc.Tuner.metainfo.xml)

install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(DIRECTORY resources/presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/riasmc-tuner/presets
        FILES_MATCHING PATTERN "*.json")
install(FILES resources/tools/riasmc_run.py resources/tools/riasmc_load_run.m
        DESTINATION ${CMAKE_INSTALL_DATADIR}/riasmc-tuner/tools)
install(FILES ${RIASMC_METAINFO} DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
foreach(program riasmc-tuner riasmc-serial-sim riasmc-ethercat-sim)
  install(FILES resources/completion/riasmc-tuner
          DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME ${program})
endforeach()

# Man pages from each program's --help and --version.
find_program(RIASMC_HELP2MAN help2man)
if(RIASMC_HELP2MAN)
  set(_pages)
  foreach(program IN ITEMS riasmc-tuner riasmc-serial-sim riasmc-ethercat-sim)
    if(NOT TARGET ${program})
      continue()
    endif()
    if(program STREQUAL "riasmc-tuner")
      set(_name "tuning and monitoring of a robust indirect adaptive sliding-mode controller")
    elseif(program STREQUAL "riasmc-serial-sim")
      set(_name "a RIASMC serial device simulated on a pseudo-terminal")
    else()
      set(_name "a virtual EtherCAT segment coupled to a plant")
    endif()
    set(_page ${CMAKE_BINARY_DIR}/man/${program}.1)
    # ENVIRONMENT, FILES and EXIT STATUS sections (resources/man/PROGRAM.h2m); "—" as the
    # roff em dash (groff showed ??? for the UTF-8 character); the installed page gzip'ed
    # (-n: no time stamp, so the package is reproducible).
    set(_include ${PROJECT_SOURCE_DIR}/resources/man/${program}.h2m)
    add_custom_command(OUTPUT ${_page} ${_page}.gz
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
      COMMAND ${CMAKE_COMMAND} -E env QT_QPA_PLATFORM=offscreen LC_ALL=C.UTF-8
              ${RIASMC_HELP2MAN} --locale=C.UTF-8 --no-info --no-discard-stderr --section=1
              --include=${_include}
              --name=${_name} --output=${_page} $<TARGET_FILE:${program}>
      COMMAND sed -i "s/—/\\\\(em/g" ${_page}
      COMMAND sh -c "gzip -9n < '${_page}' > '${_page}.gz'"
      DEPENDS ${program} ${_include}
      COMMENT "man page of ${program} (help2man)" VERBATIM)
    list(APPEND _pages ${_page})
    list(APPEND _gz ${_page}.gz)
  endforeach()
  add_custom_target(riasmc_man ALL DEPENDS ${_pages})
  install(FILES ${_gz} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(WARNING "help2man not found: no man pages (Debian: apt install help2man)")
endif()

# Debian's copyright file (machine-readable format) and changelog (gzip'ed) in the doc folder.
set(_debdoc ${CMAKE_BINARY_DIR}/debian-doc)
file(MAKE_DIRECTORY ${_debdoc})
file(READ ${PROJECT_SOURCE_DIR}/LICENSE _license)
file(WRITE ${_debdoc}/copyright
"Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/
Upstream-Name: riasmc-tuner
Source: https://github.com/riasmc/riasmc-tuner

Files: *
Copyright: RIASMC Tuner developers
License: GPL-3

License: GPL-3
 This program is free software: you can redistribute it and/or modify it under the
 terms of the GNU General Public License version 3 as published by the Free Software
 Foundation.
 .
 On Debian systems, the complete text of the GNU General Public License version 3 can be
 found in /usr/share/common-licenses/GPL-3.
")
string(TIMESTAMP _date "%a, %d %b %Y %H:%M:%S +0000" UTC)
file(WRITE ${_debdoc}/changelog.Debian
"riasmc-tuner (${PROJECT_VERSION}) unstable; urgency=medium

  * Package built from the project's sources (see README.md for the changes).

 -- RIASMC Tuner developers <riasmc-tuner@users.noreply.github.com>  ${_date}
")
add_custom_command(OUTPUT ${_debdoc}/changelog.Debian.gz
  COMMAND sh -c "gzip -9n < changelog.Debian > changelog.Debian.gz"
  WORKING_DIRECTORY ${_debdoc} DEPENDS ${_debdoc}/changelog.Debian VERBATIM)
add_custom_target(riasmc_debian_doc ALL DEPENDS ${_debdoc}/changelog.Debian.gz)
install(FILES ${_debdoc}/copyright ${_debdoc}/changelog.Debian.gz DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_PACKAGE_NAME riasmc-tuner)
set(CPACK_PACKAGE_VENDOR "RIASMC Tuner developers")
set(CPACK_PACKAGE_CONTACT "RIASMC Tuner developers <riasmc-tuner@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "A desktop application and command line to tune and monitor a robust indirect adaptive\n sliding-mode controller on a simulated plant, a serial device or an EtherCAT segment.")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON) # Depends: computed by dpkg-shlibdeps
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-pandas, octave, plotjuggler")
include(CPack)
