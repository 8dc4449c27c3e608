# Google Benchmark executables (build/bin/bench_*). Run by hand or by tests/bench/run.sh; the
# "bench" ctest label runs each once with a tiny time budget so that they cannot rot.
find_package(benchmark REQUIRED)
function(bisnav_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark bisnav_warnings)
  add_test(NAME ${name}_smoke COMMAND ${name} --benchmark_min_time=0.01 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name}_smoke PROPERTIES LABELS bench TIMEOUT 300)
endfunction()

bisnav_add_bench(bench_kinematics SOURCES bench_kinematics.cpp LIBS bisnav_kinematics)
bisnav_add_bench(bench_sim SOURCES bench_sim.cpp LIBS bisnav_simconfig bisnav_sim)
bisnav_add_bench(bench_tick SOURCES bench_tick.cpp LIBS bisnav_mission_runner)
bisnav_add_bench(bench_slam SOURCES bench_slam.cpp LIBS bisnav_slam)
bisnav_add_bench(bench_plan SOURCES bench_plan.cpp LIBS bisnav_planning bisnav_distance_field bisnav_maps bisnav_simconfig bisnav_config)
