# Google Benchmark micro/meso benchmarks, and (when OMPL is installed) the side-by-side
# comparison with OMPL's planners on the same scenes and the same collision test.
add_executable(cpsm_bench cpsm_bench.cpp)
target_link_libraries(cpsm_bench PRIVATE cpsm cpsm_scenes benchmark::benchmark TBB::tbb fmt::fmt Boost::headers)

# Programs that write raw CSV for docs/BENCHMARKS.md (bench/run_all).
add_executable(schedule_compare schedule_compare.cpp)
target_link_libraries(schedule_compare PRIVATE cpsm cpsm_scenes fmt::fmt TBB::tbb)
add_executable(scale scale.cpp)
target_link_libraries(scale PRIVATE cpsm cpsm_scenes fmt::fmt)
add_executable(lattice_alone lattice_alone.cpp)
target_include_directories(lattice_alone PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lattice_alone PRIVATE cpsm cpsm_scenes fmt::fmt TBB::tbb)

find_package(ompl QUIET)
if(ompl_FOUND OR OMPL_FOUND)
  message(STATUS "OMPL ${OMPL_VERSION} found: building bench/planner_compare")
  add_executable(planner_compare planner_compare.cpp)
  target_include_directories(planner_compare SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(planner_compare PRIVATE cpsm cpsm_scenes ${OMPL_LIBRARIES} fmt::fmt TBB::tbb)
endif()

find_package(pagmo QUIET)
if(pagmo_FOUND)
  message(STATUS "pagmo2 found: building bench/pagmo_compare")
  add_executable(pagmo_compare pagmo_compare.cpp)
  target_link_libraries(pagmo_compare PRIVATE cpsm cpsm_scenes Pagmo::pagmo fmt::fmt)
endif()
add_executable(coordination_compare coordination_compare.cpp)
target_link_libraries(coordination_compare PRIVATE cpsm cpsm_scenes fmt::fmt TBB::tbb)
