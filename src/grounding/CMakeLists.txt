# The HTTP detector adapter (libcurl): its own target `bimanual::grounding_http`, so that the
# header-only grounding code links nothing.
if(TARGET bimanual_grounding_http)
  return()
endif()

find_package(CURL REQUIRED)   # the standard FindCURL module
find_package(Threads REQUIRED)

add_library(bimanual_grounding_http "${CMAKE_CURRENT_SOURCE_DIR}/http_detector.cpp")
add_library(bimanual::grounding_http ALIAS bimanual_grounding_http)
set_target_properties(bimanual_grounding_http PROPERTIES
  EXPORT_NAME grounding_http
  POSITION_INDEPENDENT_CODE ON)
target_compile_features(bimanual_grounding_http PUBLIC cxx_std_20)
target_link_libraries(bimanual_grounding_http
  PUBLIC bimanual::bimanual Threads::Threads
  PRIVATE CURL::libcurl)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(bimanual_grounding_http PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
endif()

if(BIMANUAL_INSTALL)
  install(TARGETS bimanual_grounding_http EXPORT bimanualTargets
    ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()
