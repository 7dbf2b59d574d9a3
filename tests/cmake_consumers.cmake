# Consumer tests: a small program using the public API, built three ways from this checkout.
set(_consumer_src "${CMAKE_CURRENT_SOURCE_DIR}/cmake_consumer")
set(_consumer_bin "${CMAKE_CURRENT_BINARY_DIR}/consumers")
set(_generator_args -G "${CMAKE_GENERATOR}")
set(_common_args
  -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
  -DCMAKE_BUILD_TYPE=Release
  -DBIMANUAL_SOURCE_DIR=${PROJECT_SOURCE_DIR})

# 1. find_package against an install tree made from this checkout.
add_test(NAME consumer_install
  COMMAND ${CMAKE_COMMAND} --install "${PROJECT_BINARY_DIR}" --prefix "${_consumer_bin}/prefix")
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test "${_consumer_src}/find_package" "${_consumer_bin}/find_package"
    --build-generator "${CMAKE_GENERATOR}" --build-noclean
    --build-options ${_common_args} -DCMAKE_PREFIX_PATH=${_consumer_bin}/prefix
    --test-command "${_consumer_bin}/find_package/consumer" "${_consumer_bin}/prefix/share/bimanual/skills")
set_tests_properties(consumer_find_package PROPERTIES DEPENDS consumer_install)

# 2. add_subdirectory of the checkout.
add_test(NAME consumer_add_subdirectory
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test "${_consumer_src}/add_subdirectory" "${_consumer_bin}/add_subdirectory"
    --build-generator "${CMAKE_GENERATOR}" --build-noclean
    --build-options ${_common_args}
    --test-command "${_consumer_bin}/add_subdirectory/consumer" "${PROJECT_SOURCE_DIR}/skills")

# 3. FetchContent with SOURCE_DIR pointing at the checkout.
add_test(NAME consumer_fetch_content
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test "${_consumer_src}/fetch_content" "${_consumer_bin}/fetch_content"
    --build-generator "${CMAKE_GENERATOR}" --build-noclean
    --build-options ${_common_args}
    --test-command "${_consumer_bin}/fetch_content/consumer" "${PROJECT_SOURCE_DIR}/skills")
