# Test suites: one doctest executable per folder under tests/, one doctest main shared by all.
find_package(doctest REQUIRED)

add_library(bimanual_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(bimanual_doctest_main PUBLIC doctest::doctest)
target_compile_features(bimanual_doctest_main PUBLIC cxx_std_20)

set(BIMANUAL_TEST_WARNINGS "")
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(BIMANUAL_TEST_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
endif()

# bimanual_add_suite(<name> <sources...>): one executable, one ctest test.
function(bimanual_add_suite name)
  add_executable(bimanual_tests_${name} ${ARGN} $<TARGET_OBJECTS:bimanual_doctest_main>)
  target_link_libraries(bimanual_tests_${name} PRIVATE bimanual::bimanual doctest::doctest)
  target_include_directories(bimanual_tests_${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(bimanual_tests_${name} PRIVATE ${BIMANUAL_TEST_WARNINGS})
  target_compile_definitions(bimanual_tests_${name} PRIVATE
    BIMANUAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BIMANUAL_SKILLS_DIR="${BIMANUAL_SKILLS_DIR}")
  add_test(NAME ${name} COMMAND bimanual_tests_${name})
endfunction()

# Every folder of tests/*.cpp is a suite.
file(GLOB _suite_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(_dir IN LISTS _suite_dirs)
  if(_dir STREQUAL "model" AND NOT TARGET bimanual::openai)
    continue()  # the model client suite needs the libcurl client
  endif()
  if(IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${_dir}" AND NOT _dir MATCHES "^(support|cmake_.*|data)$")
    file(GLOB_RECURSE _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/*.cpp")
    if(_sources)
      bimanual_add_suite(${_dir} ${_sources})
    endif()
  endif()
endforeach()

if(TARGET bimanual_tests_model)
  target_link_libraries(bimanual_tests_model PRIVATE bimanual::openai)
endif()
if(TARGET bimanual_tests_grounding AND TARGET bimanual::grounding_http)
  target_link_libraries(bimanual_tests_grounding PRIVATE bimanual::grounding_http bimanual::openai)
  target_compile_definitions(bimanual_tests_grounding PRIVATE BIMANUAL_HAS_GROUNDING_HTTP=1)
endif()

# The tools suite runs the built command-line programs: build them first.
get_property(_tool_targets GLOBAL PROPERTY BIMANUAL_TOOL_TARGETS)
if(TARGET bimanual_tests_tools AND _tool_targets)
  add_dependencies(bimanual_tests_tools ${_tool_targets})
endif()

# The rules core (core/, graph/, planning rules, update and subgoals) built as engines build it:
# no exceptions, no RTTI.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  file(GLOB _rules_core_sources CONFIGURE_DEPENDS
    "${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp"
    "${CMAKE_CURRENT_SOURCE_DIR}/graph/*.cpp"
    "${CMAKE_CURRENT_SOURCE_DIR}/planning/rules*.cpp"
    "${CMAKE_CURRENT_SOURCE_DIR}/planning/update*.cpp"
    "${CMAKE_CURRENT_SOURCE_DIR}/planning/subgoals*.cpp")
  if(_rules_core_sources)
    add_executable(bimanual_tests_rules_core_noexcept ${_rules_core_sources} doctest_main.cpp)
    target_link_libraries(bimanual_tests_rules_core_noexcept PRIVATE bimanual::bimanual doctest::doctest)
    target_include_directories(bimanual_tests_rules_core_noexcept PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
    target_compile_options(bimanual_tests_rules_core_noexcept PRIVATE -fno-exceptions -fno-rtti ${BIMANUAL_TEST_WARNINGS})
    target_compile_definitions(bimanual_tests_rules_core_noexcept PRIVATE
      BIMANUAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BIMANUAL_SKILLS_DIR="${BIMANUAL_SKILLS_DIR}")
    add_test(NAME rules_core_noexcept COMMAND bimanual_tests_rules_core_noexcept)
  endif()
endif()

# The JSON Schemas against the example files and fixtures (python3-jsonschema).
find_program(BIMANUAL_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(BIMANUAL_PYTHON3)
  add_test(NAME io_schemas COMMAND ${BIMANUAL_PYTHON3} "${CMAKE_CURRENT_SOURCE_DIR}/data/io/validate_schemas.py" "${PROJECT_SOURCE_DIR}")
endif()

include(cmake_consumers.cmake)
