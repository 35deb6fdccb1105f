# Every shaders/*.comp is compiled to SPIR-V at build time and embedded in the binaries
# (no runtime file lookup). Shared math lives in shaders/include/*.glsl.
file(GLOB SPT_SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
file(GLOB SPT_SHADER_INCLUDES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/*.glsl
     ${CMAKE_CURRENT_SOURCE_DIR}/include/*.h)

set(SPT_EMBEDDED_SOURCES "")
set(SPT_SHADER_NAMES "")
foreach(src IN LISTS SPT_SHADER_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  set(hdr ${CMAKE_CURRENT_BINARY_DIR}/spirv_${name}.h)
  set(cpp ${CMAKE_CURRENT_BINARY_DIR}/spirv_${name}.cpp)
  add_custom_command(
    OUTPUT ${hdr}
    COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.2 -I${CMAKE_CURRENT_SOURCE_DIR}/include
            --vn spirv_${name} -o ${hdr} ${src}
    DEPENDS ${src} ${SPT_SHADER_INCLUDES}
    COMMENT "glslang: ${name}.comp -> SPIR-V"
    VERBATIM)
  file(WRITE ${cpp}.in "// Generated; do not edit.\n#include <cstddef>\n#include <cstdint>\nextern const uint32_t spirv_${name}[];\n#include \"spirv_${name}.h\"\nextern const size_t spirv_${name}_words = sizeof(spirv_${name}) / sizeof(uint32_t);\n")
  configure_file(${cpp}.in ${cpp} COPYONLY)
  set_source_files_properties(${cpp} PROPERTIES OBJECT_DEPENDS ${hdr})
  list(APPEND SPT_EMBEDDED_SOURCES ${cpp} ${hdr})
  list(APPEND SPT_SHADER_NAMES ${name})
endforeach()

# Registry: name -> words, generated from the list above.
set(reg ${CMAKE_CURRENT_BINARY_DIR}/spirv_registry.cpp)
set(decls "")
set(rows "")
foreach(name IN LISTS SPT_SHADER_NAMES)
  string(APPEND decls "extern const uint32_t spirv_${name}[]; extern const size_t spirv_${name}_words;\n")
  string(APPEND rows "    {\"${name}\", spirv_${name}, spirv_${name}_words},\n")
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/cmake/spirv_registry.cpp.in ${reg} @ONLY)

add_library(spt_shaders STATIC ${SPT_EMBEDDED_SOURCES} ${reg})
target_include_directories(spt_shaders PUBLIC ${PROJECT_SOURCE_DIR})
