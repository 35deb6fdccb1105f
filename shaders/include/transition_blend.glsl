// The blend of a transition's two sides (docs/transitions.md), shared by the PPTBF transition and
// the structure passes (C++: pptbf::transitionBlend, engine/pptbf/transition.h). Each side's value
// is measured in its own scale s (its field's maximum over its statistics window), so that two
// fields of different ranges weigh alike: s_t·((1 − t)·a/s_a + t·b/s_b), s_t = (1 − t)·s_a + t·s_b.
// Exactly a at t = 0 and b at t = 1; a where a = b and s_a = s_b.
#ifndef TRANSITION_BLEND_GLSL
#define TRANSITION_BLEND_GLSL
float transitionBlend(float a, float b, float t, float sa, float sb) {
    if (t == 0.0) return a;
    if (t == 1.0) return b;
    if (sa == sb) {
        if (a == b) return a;
        precise float m = (a * (1.0 - t)) + (b * t);
        return m;
    }
    precise float st = (sa * (1.0 - t)) + (sb * t);
    precise float r = st * (((1.0 - t) * (a / sa)) + (t * (b / sb)));
    return r;
}
#endif
