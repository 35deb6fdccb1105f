// The uniforms of one side of a transition at t (docs/transitions.md §1; the floats interpolated,
// the host-derived constants recomputed in between), shared by the side stages
// (shaders/pptbf_side.comp) and their pre-passes at a band's uniform t (pptbf_side_cells.comp,
// pptbf_side_borders.comp): one function, so cached and in-place points and borders agree bit for
// bit. Needs the PPTBF_BATCH form of the inputs (PptbfUniformsT).
#ifndef PPTBF_TRANSITION_UNIFORMS_GLSL
#define PPTBF_TRANSITION_UNIFORMS_GLSL

// (a·(1 − t)) + (b·t): exactly a at t = 0 and exactly b at t = 1 (finite a, b).
float transitionMix(float a, float b, float t) {
    precise float r = (a * (1.0 - t)) + (b * t);
    return r;
}
float transitionLerpKept(float a, float b, float t) { return a == b ? a : transitionMix(a, b, t); }
// A constant derived on the host from a parameter: the host's at the ends (and where A and B
// share the parameter), `computed` (from the interpolated parameter) in between.
float transitionDerived(float pa, float pb, float da, float db, float t, float computed) {
    if (pa == pb || t == 0.0) return da;
    if (t == 1.0) return db;
    return computed;
}

// The uniforms side s (its own integer switches and coordinate constants) uses at t.
// raw.xyz: the parameters behind derived constants: aniso η, phase φ0 (radians), thickness τ.
PptbfUniformsT transitionUniforms(PptbfUniformsT s, PptbfUniformsT a, PptbfUniformsT b, vec4 rawA, vec4 rawB,
                                  float t) {
    PptbfUniformsT r = s;
    r.jitter = transitionLerpKept(a.jitter, b.jitter, t);
    r.seedJitter = s.jitter;  // the draws stay keyed by the side's own points
    r.larp = transitionLerpKept(a.larp, b.larp, t);
    r.wnorm = transitionLerpKept(a.wnorm, b.wnorm, t);
    r.wsmooth = transitionLerpKept(a.wsmooth, b.wsmooth, t);
    r.wblend = transitionLerpKept(a.wblend, b.wblend, t);
    r.sigwcell = transitionLerpKept(a.sigwcell, b.sigwcell, t);
    r.expSig = transitionDerived(a.sigwcell, b.sigwcell, a.expSig, b.expSig, t, exp(-1.0 * r.sigwcell));
    r.fnorm = transitionLerpKept(a.fnorm, b.fnorm, t);
    r.correl = transitionLerpKept(a.correl, b.correl, t);
    r.sigcos = transitionLerpKept(a.sigcos, b.sigcos, t);
    r.sigcosvar = transitionLerpKept(a.sigcosvar, b.sigcosvar, t);
    r.curvature = transitionLerpKept(a.curvature, b.curvature, t);
    r.orientation = transitionLerpKept(a.orientation, b.orientation, t);
    float aniso = transitionLerpKept(rawA.x, rawB.x, t);
    r.pow2aniso = transitionDerived(rawA.x, rawB.x, a.pow2aniso, b.pow2aniso, t, exp2(aniso));
    float phase = transitionLerpKept(rawA.y, rawB.y, t);
    r.cosPhase = transitionDerived(rawA.y, rawB.y, a.cosPhase, b.cosPhase, t, cos(phase));
    r.sinPhase = transitionDerived(rawA.y, rawB.y, a.sinPhase, b.sinPhase, t, sin(phase));
    precise float thick = transitionLerpKept(rawA.z, rawB.z, t);
    precise float thickExp = 1.0 / (0.0001 + thick);
    r.thickExp = transitionDerived(rawA.z, rawB.z, a.thickExp, b.thickExp, t, thickExp);
    return r;
}

#ifdef PPTBF_TRANSITION_SIDES
// Side `side`'s uniforms at t from the pair's (pptbfBatchUniforms[0..1]) and the sides' raw
// parameters (the includer's `sides`, PPTBF_TRANSITION_SIDE_FIELDS[2]): the one call of the
// stages and of their pre-passes.
PptbfUniformsT transitionSideUniforms(int side, float t) {
    PptbfUniformsT a = pptbfBatchUniforms[0], b = pptbfBatchUniforms[1];
    vec4 rawA = vec4(sides[0].aniso, sides[0].phase, sides[0].thickness, 0.0);
    vec4 rawB = vec4(sides[1].aniso, sides[1].phase, sides[1].thickness, 0.0);
    return transitionUniforms(side == 0 ? a : b, a, b, rawA, rawB, t);
}
#endif

#endif
