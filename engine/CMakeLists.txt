# Engine libraries, one per room of DESIGN.md §2. Sources are globbed so each room grows on its own.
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

spt_engine_room(spt_vk vk Vulkan::Vulkan spt_shaders)
spt_engine_room(spt_io io OpenImageIO::OpenImageIO)
spt_engine_room(spt_pptbf pptbf spt_vk spt_io glm::glm)
spt_engine_room(spt_structure structure spt_pptbf spt_vk spt_io)
spt_engine_room(spt_synthesis synthesis spt_structure spt_pptbf spt_vk spt_io)
