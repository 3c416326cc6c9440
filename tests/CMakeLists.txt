if(NOT TARGET cpsm_cli)
  message(FATAL_ERROR "the tests run the command-line tool: CPSM_TESTS needs CPSM_CLI")
endif()
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(cpsm_scenes STATIC support/scenes.cpp)
target_include_directories(cpsm_scenes PUBLIC support ${PROJECT_SOURCE_DIR}/fuzz)
target_link_libraries(cpsm_scenes PUBLIC cpsm PRIVATE fmt::fmt Boost::headers)

file(GLOB CPSM_TEST_SOURCES CONFIGURE_DEPENDS *_test.cpp)
add_executable(cpsm_tests ${CPSM_TEST_SOURCES})
target_include_directories(cpsm_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cpsm_tests PRIVATE cpsm cpsm_render cpsm_scenes GTest::gtest_main nlohmann_json::nlohmann_json TBB::tbb fmt::fmt Boost::headers PNG::PNG)
target_compile_definitions(cpsm_tests PRIVATE
  CPSM_BINARY="$<TARGET_FILE:cpsm_cli>"
  CPSM_EXAMPLE="$<TARGET_FILE:cpsm_example_solve>"
  CPSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cpsm_tests cpsm_cli cpsm_example_solve)
# Labels, for `ctest -L` / `-LE`: slow (the planner-quality sweep and the tests named Slow, minutes
# each), cli (black-box runs of the program), unit (the rest).
set(CPSM_SLOW_TESTS "PlannerQuality.*:*Slow*")
set(CPSM_CLI_TESTS "Cli.*:Outputs.*:Browser.*:FrontDoor.Example*:FrontDoor.Version*")
gtest_discover_tests(cpsm_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${CPSM_SLOW_TESTS}"
                     PROPERTIES TIMEOUT 900 LABELS slow)
gtest_discover_tests(cpsm_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${CPSM_CLI_TESTS}"
                     PROPERTIES TIMEOUT 900 LABELS cli)
gtest_discover_tests(cpsm_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-${CPSM_SLOW_TESTS}:${CPSM_CLI_TESTS}"
                     PROPERTIES TIMEOUT 900 LABELS unit)
