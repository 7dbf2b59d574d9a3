# Install rules: headers, skills, the exported targets and a package config.
include(CMakePackageConfigHelpers)

set(BIMANUAL_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/bimanual")
set(BIMANUAL_DATA_DIR "${CMAKE_INSTALL_DATADIR}/bimanual")

install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/skills/" DESTINATION "${CMAKE_INSTALL_DATADIR}/bimanual/skills")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/schemas/" DESTINATION "${CMAKE_INSTALL_DATADIR}/bimanual/schemas")

install(TARGETS bimanual EXPORT bimanualTargets)
install(EXPORT bimanualTargets NAMESPACE bimanual:: DESTINATION "${BIMANUAL_CMAKE_DIR}")
export(EXPORT bimanualTargets NAMESPACE bimanual:: FILE "${PROJECT_BINARY_DIR}/bimanualTargets.cmake")

if(TARGET bimanual_openai)
  set(BIMANUAL_HAS_OPENAI TRUE)
else()
  set(BIMANUAL_HAS_OPENAI FALSE)
endif()
configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/bimanualConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/bimanualConfig.cmake"
  INSTALL_DESTINATION "${BIMANUAL_CMAKE_DIR}"
  PATH_VARS BIMANUAL_DATA_DIR)
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/bimanualConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion
  ARCH_INDEPENDENT)
install(FILES
  "${PROJECT_BINARY_DIR}/bimanualConfig.cmake"
  "${PROJECT_BINARY_DIR}/bimanualConfigVersion.cmake"
  DESTINATION "${BIMANUAL_CMAKE_DIR}")
install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/bimanual")
