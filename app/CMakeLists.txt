file(GLOB SPT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spt/*.cpp)
add_executable(spt ${SPT_CLI_SOURCES})
target_include_directories(spt PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(spt PRIVATE spt_estimator spt_synthesis spt_structure spt_pptbf spt_io spt_vk CLI11::CLI11 nlohmann_json::nlohmann_json)
