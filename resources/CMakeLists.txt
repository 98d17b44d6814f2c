# Presets (JSON), icons and the .desktop file, built into the binary as Qt resources.
file(GLOB RIASMC_PRESET_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/presets/*.json)
add_library(riasmc_resources STATIC resources.cpp)
target_link_libraries(riasmc_resources PUBLIC Qt6::Core)
qt_add_resources(riasmc_resources "riasmc_presets" PREFIX "/" FILES ${RIASMC_PRESET_FILES})
qt_add_resources(riasmc_resources "riasmc_desktop" PREFIX "/" FILES icons/riasmc-tuner.svg
                 riasmc-tuner.desktop)
install(FILES riasmc-tuner.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES icons/riasmc-tuner.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
# The tuning guide, which the GUI's Tuning tab opens (with the plot it shows).
install(FILES ${PROJECT_SOURCE_DIR}/docs/tuning-guide.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/images/tuning/pareto.png
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/images/tuning)
install(FILES ${PROJECT_SOURCE_DIR}/docs/images/gui-tuning-1600x1000.png
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/images)
