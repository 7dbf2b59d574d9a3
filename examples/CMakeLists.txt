# Numbered examples: every examples/NN_<name>.cpp is the program example_NN_<name>.
file(GLOB _examples CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9]_*.cpp")
foreach(_example IN LISTS _examples)
  get_filename_component(_name "${_example}" NAME_WE)
  add_executable(example_${_name} "${_example}")
  target_link_libraries(example_${_name} PRIVATE bimanual::bimanual)
  target_compile_definitions(example_${_name} PRIVATE
    BIMANUAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BIMANUAL_SKILLS_DIR="${BIMANUAL_SKILLS_DIR}")
endforeach()
