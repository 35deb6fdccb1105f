file(GLOB SPT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spt/*.cpp)
add_executable(spt ${SPT_CLI_SOURCES})
target_include_directories(spt PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(spt PRIVATE spt_estimator spt_synthesis spt_structure spt_pptbf spt_io spt_vk CLI11::CLI11 nlohmann_json::nlohmann_json)

# spt view (app/viewer/): GLFW and Dear ImGui 1.86 from Debian (libglfw3-dev, libimgui-dev: its
# static library carries the GLFW and Vulkan backends).
if(SPT_BUILD_VIEWER)
  pkg_check_modules(GLFW3 IMPORTED_TARGET glfw3)
  pkg_check_modules(IMGUI IMPORTED_TARGET imgui)
  if(NOT GLFW3_FOUND OR NOT IMGUI_FOUND)
    message(FATAL_ERROR "spt view needs libglfw3-dev and libimgui-dev (scripts/bootstrap.sh installs them), "
                        "or configure with -DSPT_BUILD_VIEWER=OFF")
  endif()
  file(GLOB SPT_VIEWER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*.cpp)
  target_sources(spt PRIVATE ${SPT_VIEWER_SOURCES})
  target_compile_definitions(spt PRIVATE SPT_WITH_VIEWER=1)
  target_link_libraries(spt PRIVATE PkgConfig::IMGUI PkgConfig::GLFW3)
endif()
