// The fused sample of docs/fusion.md: VOLUMES volumes (one or several) resampled onto the same
// brick texels, each classified by its own table (a label map by the entry of its label value,
// never interpolated) and styled by its own style, then combined by the scene's fusion mode
// into one straight colour and one step opacity; their isosurfaces crossed between samples.
// Included after common.glsl in every program; the CPU reference (src/reference_render.cpp)
// is written apart.

#define FUSION_ALTERNATE 0
#define FUSION_INTERMIX 1
#define FUSION_WEIGHT 2
#define FUSION_CHANNELS 3
#define FUSION_PRIORITY 4
#define fusionMode FUSION_MODE

// What the layers add up to at one sample.
struct FusedSum {
    vec3 sumC;
    float sumA, transmit, best, bestAlpha, classified;
    vec3 bestC;
};

// Volume i's part of the fused sample at texture coordinate c. Called with literal i (one call
// a volume, below), so every sampler index is a constant after inlining: llvmpipe then reads
// one texture, not a switch over all of them.
void addLayer(const int i, vec3 c, vec4 v, int only, float exponent, float t, vec3 V,
              inout FusedSum f) {
    if (only >= 0 && i != only) return;
    if (!HAS(i, 1) || !finite(v[i])) return;
    vec4 e = classifyLayer(i, v[i]);
    if (HAS(i, 4)) {
        // The weighting volume's value picked by a mask, not an index (values sit in a vec4).
        float w = dot(v, vec4(equal(ivec4(0, 1, 2, 3), ivec4(layerWeightBy[i]))));
        e.a *= finite(w) ? textureLod(layerAux[i], w * layerWeightMap[i].x + layerWeightMap[i].y,
                                      0.0).r
                         : 0.0;
    }
    if (HAS(i, 16)) {
        // Temporal enhancement (Lum–Ma): the rate of change at the sample picks how far the
        // colour goes to the temporal colour, and scales the opacity.
        float r = textureLod(layerRate[i], c, 0.0).r;
        vec2 tt = finite(r) ? textureLod(layerAux[i], r * layerRateMap[i].x + layerRateMap[i].y,
                                         0.0).gb
                            : vec2(0.0, 1.0);
        e.rgb = mix(e.rgb, layerTemporalColour[i], tt.x);
        e.a *= tt.y;
    }
    if (!(e.a > 0.0)) return;
    float factor = 1.0;  // gradient opacity: it scales the step's opacity
    if (STYLED(i)) {
        vec3 g = layerGradientAt(i, c);
        float gm = length(g);
        bool hasNormal = gm > layerEpsilon[i];
        vec3 n = hasNormal ? -g / gm : vec3(0.0);
        if (HAS(i, 512)) factor = textureLod(layerAux[i], gm * layerGoMap[i].x + layerGoMap[i].y, 0.0).a;
        e.rgb = shadeWith(SHADING_OF(i), e.rgb, hasNormal, n, V, i);
        if (HAS(i, 32) && hasNormal)
            e.rgb = silhouetted(e.rgb, n, V, gm, i);
    }
    // α' = 1 − (1 − α)^(Δs·stepScale/u), of M steps for alternating sampling.
    float a = stepOpacity(e.a, exponent, i) * factor;
    if (HAS(i, 64)) depthCued(t, i, e.rgb, a);
    if (fusionMode == FUSION_CHANNELS) e.rgb = vec3(i == 0, i == 1, i == 2) * max(e.r, max(e.g, e.b));
    if (fusionMode == FUSION_PRIORITY) {
        if (e.a > f.best) {
            f.best = e.a;
            f.bestC = e.rgb;
            f.bestAlpha = a;
        }
        return;
    }
    f.sumC += a * e.rgb;
    f.sumA += a;
    f.transmit *= 1.0 - a;
    f.classified = max(f.classified, e.a);
}

// Every volume's value at texture coordinate c, in one vec4 (constant components: no array in
// memory); components past VOLUMES are 0.
vec4 fusedValues(vec3 c) {
    vec4 v = vec4(0.0);
    v[0] = fetchLayer(0, c);
#if VOLUMES > 1
    v[1] = fetchLayer(1, c);
#endif
#if VOLUMES > 2
    v[2] = fetchLayer(2, c);
#endif
#if VOLUMES > 3
    v[3] = fetchLayer(3, c);
#endif
    return v;
}

// The fused sample of values v (fusedValues at texture coordinate c; sample k of its ray,
// view depth t): straight colour, the step's opacity and the largest classified opacity (for
// the depth output). False when it shows nothing.
bool fusedSample(vec4 v, vec3 c, int k, float t, float stepScale, vec3 V, out vec3 colour,
                 out float alpha, out float classified) {
    // Alternating sampling: sample k is volume k mod M's alone, its opacity that of M steps.
    int only = -1;
    if (fusionMode == FUSION_ALTERNATE) only = ((k % VOLUMES) + VOLUMES) % VOLUMES;
    float exponent = alphaExponent * stepScale * (only >= 0 ? float(VOLUMES) : 1.0);
    FusedSum f = FusedSum(vec3(0.0), 0.0, 1.0, 0.0, 0.0, 0.0, vec3(0.0));
    addLayer(0, c, v, only, exponent, t, V, f);
#if VOLUMES > 1
    addLayer(1, c, v, only, exponent, t, V, f);
#endif
#if VOLUMES > 2
    addLayer(2, c, v, only, exponent, t, V, f);
#endif
#if VOLUMES > 3
    addLayer(3, c, v, only, exponent, t, V, f);
#endif
    if (fusionMode == FUSION_PRIORITY) {
        colour = f.bestC;
        alpha = f.bestAlpha;
        classified = f.best;
    } else {
        // Opacity-weighted colour, opacity 1 − Π(1 − α_i).
        alpha = 1.0 - f.transmit;
        colour = f.sumA > 0.0 ? f.sumC / f.sumA : vec3(0.0);
        classified = f.classified;
    }
    return alpha > 0.0;
}

#if PROJECTION != 0
// Fused projections (docs/fusion.md): which of v's components a projection takes, the visible
// volumes with a finite value there.
bvec4 projectedLayers(vec4 v) {
    bvec4 use = bvec4(false);
    for (int i = 0; i < VOLUMES; ++i) use[i] = HAS(i, 1) && finite(v[i]);
    return use;
}

// Whether some visible volume's classified opacity at v reaches the depth threshold.
bool projectedOpaque(vec4 v, bvec4 use) {
    bool opaque = false;
    for (int i = 0; i < VOLUMES; ++i)
        if (use[i] && classifyLayer(i, v[i]).a >= depthThreshold) opaque = true;
    return opaque;
}
#endif

#if FUSED_ISO
// Isosurface crossings between two samples, nearest first: view depth and premultiplied lit
// colour (colour per hit, not the volume: a sampler may only be picked by a constant).
struct FusedHits {
    float t[VOLUMES * 4];
    vec4 c[VOLUMES * 4];
    int n;
};

// Volume i's isosurfaces crossed between the samples (tp, vp) and (t, v) of the ray base + s·dir
// (both values finite): a bracketed secant on its texture (regula falsi with the Illinois
// step, 6 iterations: from a bracket of one step to ~1e-6 of it), lit by its shading (none:
// Phong) with its own gradient. Volume i's features give the count; literal i, as addLayer.
void layerCrossings(const int i, vec3 base, vec3 dir, float tp, vec4 vp, float t, vec4 v, vec3 V,
                    inout FusedHits h) {
    if (!HAS(i, 1) || !finite(vp[i]) || !finite(v[i])) return;
    for (int j = 0; j < ISOS_OF(kFeatures[i]); ++j) {
        float w = layerIsoValue[4 * i + j];
        if ((vp[i] < w) == (v[i] < w)) continue;
        float a = tp, b = t, fa = vp[i] - w, fb = v[i] - w;
        int held = 0;
        for (int it = 0; it < 6; ++it) {
            float m = (a * fb - b * fa) / (fb - fa);
            float fm = fetchLayer(i, (base + m * dir) * texScale + texOffset) - w;
            if ((fm < 0.0) == (fa < 0.0)) {
                a = m;
                fa = fm;
                if (held == 1) fb *= 0.5;
                held = 1;
            } else {
                b = m;
                fb = fm;
                if (held == -1) fa *= 0.5;
                held = -1;
            }
        }
        float th = (a * fb - b * fa) / (fb - fa);
        vec3 ph = base + th * dir;
        if (!kept(ph)) continue;
        vec3 g = layerGradientAt(i, ph * texScale + texOffset);
        int mode = SHADING_OF(i) == 0 ? 1 : SHADING_OF(i);
        vec4 col = layerIsoColour[4 * i + j];
        vec3 lit = litSurface(mode, col.rgb, -g, V, i);
        // Insertion by depth.
        int at = h.n++;
        while (at > 0 && h.t[at - 1] > th) {
            h.t[at] = h.t[at - 1];
            h.c[at] = h.c[at - 1];
            --at;
        }
        h.t[at] = th;
        h.c[at] = vec4(lit, col.a);
    }
}

// Every volume's isosurfaces crossed between the samples (tp, vp) and (t, v), composited
// nearest first. An isosurface is a surface of its own volume whatever the fusion mode.
void fusedCrossings(inout vec4 acc, inout float depth, vec3 base, vec3 dir, float tp, vec4 vp,
                    float t, vec4 v, vec3 V) {
    FusedHits h;
    h.n = 0;
    layerCrossings(0, base, dir, tp, vp, t, v, V, h);
#if VOLUMES > 1
    layerCrossings(1, base, dir, tp, vp, t, v, V, h);
#endif
#if VOLUMES > 2
    layerCrossings(2, base, dir, tp, vp, t, v, V, h);
#endif
#if VOLUMES > 3
    layerCrossings(3, base, dir, tp, vp, t, v, V, h);
#endif
    for (int n = 0; n < h.n; ++n) accumulate(acc, depth, h.c[n].rgb, h.c[n].a, h.c[n].a, h.t[n]);
}
#endif
