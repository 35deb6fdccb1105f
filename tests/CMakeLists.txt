# One executable per tests/*_test.cpp (one process = one Vulkan context shared by its tests),
# run by CTest with the validation layer on. Helpers shared by tests live in tests/support/.
file(GLOB SPT_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
file(GLOB SPT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(SPT_BUILD_VIEWER)
  # The viewer's tests run a small window manager on their Xvfb (support/window_manager.h).
  find_package(X11 REQUIRED)
else()
  list(FILTER SPT_TEST_SUPPORT EXCLUDE REGEX "window_manager\\.cpp$")
  list(FILTER SPT_TEST_SOURCES EXCLUDE REGEX "viewer_test\\.cpp$")
endif()
add_library(spt_test_support STATIC ${SPT_TEST_SUPPORT})
target_include_directories(spt_test_support PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
# The tests read the reference images with OpenImageIO itself (and compare spt's own PNG/EXR
# reading with it).
target_link_libraries(spt_test_support PUBLIC GTest::gtest spt_estimator spt_synthesis spt_structure spt_pptbf spt_io
                      spt_vk PkgConfig::OIIO)
target_compile_definitions(spt_test_support PUBLIC
  SPT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPT_BUILD_DIR="${PROJECT_BINARY_DIR}"
  SPT_CLI_PATH="$<TARGET_FILE:spt>")
if(SPT_BUILD_VIEWER)
  target_link_libraries(spt_test_support PUBLIC X11::X11)
endif()

foreach(src IN LISTS SPT_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE spt_test_support GTest::gtest_main)
  add_dependencies(${name} spt)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "SPT_VALIDATION=1;SPT_PIPELINE_CACHE_DIR=${CMAKE_BINARY_DIR}/pipeline-cache"
    TIMEOUT 1800)
endforeach()
# The cluster test bounds each of its steps itself; this is the backstop.
set_tests_properties(db_slurm_test PROPERTIES TIMEOUT 600)

# The long tests start first when ctest runs tests in parallel (scripts/test.sh: one per core), so
# the short ones fill the other core instead of waiting behind them.
foreach(name pptbf_gpu_test pptbf_reference_test synthesis_quality_test pptbf_batch_test viewer_test db_cli_test
             estimate_cli_test)
  if(TEST ${name})
    set_tests_properties(${name} PROPERTIES COST 100)
  endif()
endforeach()
