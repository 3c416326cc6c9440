# Google Benchmark micro/meso benchmarks, and (when OMPL is installed) the side-by-side
# comparison with OMPL's planners on the same scenes and the same collision test.
add_executable(cpsm_bench cpsm_bench.cpp)
target_link_libraries(cpsm_bench PRIVATE cpsm cpsm_scenes benchmark::benchmark TBB::tbb)

find_package(ompl QUIET)
if(ompl_FOUND OR OMPL_FOUND)
  message(STATUS "OMPL ${OMPL_VERSION} found: building bench/ompl_compare")
  add_executable(ompl_compare ompl_compare.cpp)
  target_include_directories(ompl_compare SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(ompl_compare PRIVATE cpsm cpsm_scenes ${OMPL_LIBRARIES} fmt::fmt TBB::tbb)
endif()
