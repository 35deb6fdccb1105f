#version 450
// Multiplies a float buffer by a factor: the engine's smoke test (tests/vk_engine_test.cpp).
// binding 0: float data[]; push: uint count; float factor. Spec constant 0: added offset.
layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) buffer Data { float data[]; };
layout(push_constant) uniform Push { uint count; float factor; } pc;
layout(constant_id = 0) const float kOffset = 0.0;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < pc.count) data[i] = data[i] * pc.factor + kOffset;
}
