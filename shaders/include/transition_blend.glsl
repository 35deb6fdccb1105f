// The blend of a transition's two sides (docs/transitions.md), shared by the PPTBF transition and
// the structure passes (C++: pptbf::transitionBlend, engine/pptbf/transition.h). A side is
// (T, below, above): its raw threshold and the median distance to it of its statistics field's
// values below and above it. Each side's value becomes its margin to its threshold in those units,
// dev = (v − T)/(v ≥ T ? above : below) (the median background pixel sits at −1, the median
// foreground pixel at +1, on both sides alike), the margins are mixed, and the mix is mapped back
// with the mixed threshold and units: T_t + s_t·((1 − t)·dev_a + t·dev_b). So the binary of the
// blend (value > T_t) weighs both structures alike whatever their fields' ranges, and the blend is
// exactly a at t = 0 and b at t = 1. The default side (0, 1, 1) makes it the plain mix.
#ifndef TRANSITION_BLEND_GLSL
#define TRANSITION_BLEND_GLSL
float transitionMargin(float v, vec3 s) {
    precise float d = v - s.x;
    return d >= 0.0 ? d / s.z : d / s.y;
}
float transitionBlend(float a, float b, float t, vec3 sa, vec3 sb) {
    if (t == 0.0) return a;
    if (t == 1.0) return b;
    if (a == b && sa == sb) return a;
    precise float m = ((1.0 - t) * transitionMargin(a, sa)) + (t * transitionMargin(b, sb));
    precise float T = (sa.x * (1.0 - t)) + (sb.x * t);
    precise float u = m >= 0.0 ? (sa.z * (1.0 - t)) + (sb.z * t) : (sa.y * (1.0 - t)) + (sb.y * t);
    precise float r = T + u * m;
    return r;
}
#endif
