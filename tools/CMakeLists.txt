# Command-line tools: every tools/<name>.cpp is the program <name>.
file(GLOB _tools CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(_tool IN LISTS _tools)
  get_filename_component(_name "${_tool}" NAME_WE)
  if(_name STREQUAL "bimanual-ground" AND NOT TARGET bimanual::grounding_http)
    continue()  # grounding talks to a detector and a model over HTTP: needs the libcurl targets
  endif()
  add_executable(${_name} "${_tool}")
  target_link_libraries(${_name} PRIVATE bimanual::bimanual)
  target_compile_definitions(${_name} PRIVATE BIMANUAL_SKILLS_DIR="${BIMANUAL_SKILLS_DIR}")
  set_property(GLOBAL APPEND PROPERTY BIMANUAL_TOOL_TARGETS ${_name})
  if(BIMANUAL_INSTALL)
    install(TARGETS ${_name} RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  endif()
endforeach()

if(TARGET bimanual-ground)
  target_link_libraries(bimanual-ground PRIVATE bimanual::grounding_http bimanual::openai)
endif()

# The model planner of bimanual-plan talks to an OpenAI-compatible server over libcurl.
if(TARGET bimanual::openai)
  target_link_libraries(bimanual-plan PRIVATE bimanual::openai)
  target_compile_definitions(bimanual-plan PRIVATE BIMANUAL_HAS_OPENAI=1)
endif()
