// Shared by the GLSL shaders (glslang, through `#include`) and the C++ engine (included inside a
// namespace by engine/*/gpu_interface.h): every binding number, push-constant layout and shared
// constant of a shader is written once, in the *_interface.h beside this file.
//   SPT_CONST(type, name, value)  a constant (GLSL const, C++ inline constexpr)
//   SPT_FIELD(type, name)         one member of a block's field list, e.g.
//                                 layout(push_constant) uniform P { X_FIELDS(SPT_FIELD) } pc;
// Field types are int, uint, float, ivec2 and ivec4 (C++: int32_t, uint32_t, float, glm::ivec2,
// glm::ivec4, declared by the including header); vectors come first in each list so that the C++
// struct has the std430 offsets (static_asserts in the engine check them).
#ifndef SPT_INTERFACE_H
#define SPT_INTERFACE_H

#ifdef __cplusplus
#define SPT_CONST(type, name, value) inline constexpr type name = value;
#else
#define SPT_CONST(type, name, value) const type name = value;
#endif
#define SPT_FIELD(type, name) type name;

#endif
