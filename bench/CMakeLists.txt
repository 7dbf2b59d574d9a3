# Benchmarks (Google Benchmark): every bench/<name>.cpp is the program bench_<name>.
file(GLOB _benches CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(_bench IN LISTS _benches)
  get_filename_component(_name "${_bench}" NAME_WE)
  add_executable(bench_${_name} "${_bench}")
  target_link_libraries(bench_${_name} PRIVATE bimanual::bimanual benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(bench_${_name} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_compile_definitions(bench_${_name} PRIVATE
    BIMANUAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BIMANUAL_SKILLS_DIR="${BIMANUAL_SKILLS_DIR}")
endforeach()
