# Engine libraries, one per room of docs/DESIGN.md §2. Sources are globbed so each room grows on its own.
# -ffp-contract=off: the C++ reference must not fuse a*b+c (GCC does by default), spec §0.
add_compile_options(-ffp-contract=off)

# A room that is still empty gets an INTERFACE target until its first source appears.
function(spt_engine_room name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

# SPIRV-Tools' optimizer specializes each pipeline's SPIR-V (engine/vk/spirv_specialize.h).
find_package(SPIRV-Tools-opt REQUIRED)
spt_engine_room(spt_vk vk Vulkan::Vulkan spt_shaders SPIRV-Tools-opt)
# Image I/O: PNG through libpng and EXR through OpenEXR, linked; the other formats through
# OpenImageIO in a plugin loaded on demand (engine/io/png_codec.h says why).
find_package(PNG REQUIRED)
find_package(OpenEXR REQUIRED)
spt_engine_room(spt_io io PNG::PNG OpenEXR::OpenEXR ${CMAKE_DL_LIBS})
add_library(spt_oiio MODULE ${CMAKE_CURRENT_SOURCE_DIR}/io/oiio/oiio_plugin.cpp)
target_include_directories(spt_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(spt_oiio PRIVATE PkgConfig::OIIO)
set_target_properties(spt_oiio PROPERTIES PREFIX "lib" OUTPUT_NAME "spt_oiio"
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/app)
target_compile_definitions(spt_io PRIVATE SPT_OIIO_PLUGIN_PATH="$<TARGET_FILE:spt_oiio>")
add_dependencies(spt_io spt_oiio)
# The published PPTBF library (presets/) is compiled into spt_io.
file(GLOB_RECURSE SPT_PRESET_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/presets/*_pptbf_params.txt)
set(SPT_PRESETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/presets_data.cpp)
add_custom_command(OUTPUT ${SPT_PRESETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DPRESET_DIR=${PROJECT_SOURCE_DIR}/presets -DOUT=${SPT_PRESETS_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  DEPENDS ${SPT_PRESET_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  COMMENT "Embedding ${CMAKE_CURRENT_LIST_DIR}/../presets")
target_sources(spt_io PRIVATE ${SPT_PRESETS_CPP})
spt_engine_room(spt_pptbf pptbf spt_vk spt_io glm::glm)
spt_engine_room(spt_structure structure spt_pptbf spt_vk spt_io)
spt_engine_room(spt_synthesis synthesis spt_structure spt_pptbf spt_vk spt_io spt_flann)

# The exemplar analysis' integer dot products (16 × 16 → 32 bits) vectorize only at -O3 with
# GCC 12 (-O2's cost model keeps the reduction scalar: 2.3× slower analysis). Exact integers,
# so the level changes no result.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/synthesis/exemplar.cpp PROPERTIES COMPILE_OPTIONS -O3)
