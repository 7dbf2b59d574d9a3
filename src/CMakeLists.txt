# The OpenAI-compatible HTTP client (libcurl): the library's one compiled part, its own target
# `bimanual::openai`, so that the header-only rules core links nothing.
if(TARGET bimanual_openai)
  return()
endif()

find_package(CURL)   # the standard FindCURL module
if(NOT CURL_FOUND)
  message(WARNING "bimanual: libcurl not found; bimanual::openai is not built (set BIMANUAL_BUILD_OPENAI=OFF to silence)")
  return()
endif()
find_package(Threads REQUIRED)

file(GLOB _bimanual_openai_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/openai/*.cpp")
add_library(bimanual_openai ${_bimanual_openai_sources})
add_library(bimanual::openai ALIAS bimanual_openai)
set_target_properties(bimanual_openai PROPERTIES
  EXPORT_NAME openai
  POSITION_INDEPENDENT_CODE ON)
target_compile_features(bimanual_openai PUBLIC cxx_std_20)
target_include_directories(bimanual_openai PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/openai")
target_link_libraries(bimanual_openai
  PUBLIC bimanual::bimanual Threads::Threads
  PRIVATE CURL::libcurl)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(bimanual_openai PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
endif()

if(BIMANUAL_INSTALL)
  install(TARGETS bimanual_openai EXPORT bimanualTargets
    ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()

# The HTTP detector adapter for grounding, also over libcurl.
add_subdirectory(grounding)
