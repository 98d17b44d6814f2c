# The package and what comes with it: the .deb built by CPack, installed into a
# scratch root and run there; AppStream metainfo; man pages; bash completion; the docs.
set(_check ${CMAKE_CURRENT_SOURCE_DIR}/check_package.sh)
set(_env "SOURCE_DIR=${PROJECT_SOURCE_DIR}" "BUILD_DIR=${CMAKE_BINARY_DIR}")

add_test(NAME tst_package_deb COMMAND bash ${_check} deb)
set_tests_properties(tst_package_deb PROPERTIES LABELS "package" TIMEOUT 400
  ENVIRONMENT "${_env}" RUN_SERIAL TRUE)
add_test(NAME tst_package_metainfo COMMAND bash ${_check} metainfo)
add_test(NAME tst_package_man_pages COMMAND bash ${_check} man)
add_test(NAME tst_package_bash_completion COMMAND bash ${_check} completion)
add_test(NAME tst_package_docs_self_contained COMMAND bash ${_check} docs)
add_test(NAME tst_package_user_presets COMMAND bash ${_check} user-presets)
set_tests_properties(tst_package_metainfo tst_package_man_pages tst_package_bash_completion
  tst_package_docs_self_contained tst_package_user_presets
  PROPERTIES LABELS "package" TIMEOUT 120 ENVIRONMENT "${_env}")
