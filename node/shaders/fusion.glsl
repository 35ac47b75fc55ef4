// The fused sample of docs/fusion.md: VOLUMES volumes resampled onto the same brick texels,
// each classified by its own table (a label map by the entry of its label value, never
// interpolated) and styled by its own style, then combined by the scene's fusion mode into one
// straight colour and one step opacity. Included after common.glsl when VOLUMES > 1 or the
// volume is a label map; the CPU reference (src/reference_render.cpp) is written apart.

#define FUSION_ALTERNATE 0
#define FUSION_INTERMIX 1
#define FUSION_WEIGHT 2
#define FUSION_CHANNELS 3
#define FUSION_PRIORITY 4

uniform sampler3D layerVolume[VOLUMES];
uniform sampler1D layerTable[VOLUMES];
uniform sampler3D layerGradient[VOLUMES];
uniform sampler1D layerAux[VOLUMES];     // (weight, temporal colour weight, temporal opacity)
uniform sampler3D layerRate[VOLUMES];    // temporal enhancement: |∂f/∂t| per texel
uniform vec2 layerRateMap[VOLUMES];      // aux coordinate of a rate r: r·x + y
uniform vec3 layerTemporalColour[VOLUMES];
uniform vec2 layerMap[VOLUMES];         // scalar table coordinate v·x + y
uniform int layerTableSize[VOLUMES];    // label maps: entries, label v at texel v
uniform int layerFlags[VOLUMES];  // 1 visible, 2 label, 4 weighted, 8 gradient, 16 temporal
uniform int layerWeightBy[VOLUMES];     // the volume whose value weights this one
uniform vec2 layerWeightMap[VOLUMES];   // weight table coordinate v·x + y
uniform float layerGradScale[VOLUMES];
uniform float layerEpsilon[VOLUMES];
uniform int layerShading[VOLUMES];
uniform int layerHeadlight[VOLUMES];
uniform vec3 layerLightDir[VOLUMES];
uniform vec4 layerLightTerms[VOLUMES];
uniform vec3 layerWarm[VOLUMES];
uniform vec3 layerCool[VOLUMES];
uniform vec2 layerGoochAB[VOLUMES];
uniform int layerSilhouettes[VOLUMES];
uniform vec3 layerSilColour[VOLUMES];
uniform vec3 layerSilParams[VOLUMES];
uniform int layerCue[VOLUMES];
uniform vec3 layerCueNear[VOLUMES];
uniform vec3 layerCueFar[VOLUMES];
uniform vec3 layerCueParams[VOLUMES];
uniform int fusionMode;

// Straight RGBA of volume i at value v.
vec4 classifyLayer(int i, float v) {
    if ((layerFlags[i] & 2) != 0) {
        int label = int(floor(v + 0.5));
        if (label < 0 || label >= layerTableSize[i]) return vec4(0.0);
        return texelFetch(layerTable[i], label, 0);
    }
    return textureLod(layerTable[i], v * layerMap[i].x + layerMap[i].y, 0.0);
}

// What the layers add up to at one sample.
struct FusedSum {
    vec3 sumC;
    float sumA, transmit, best, bestAlpha, classified;
    vec3 bestC;
};

// Volume i's part of the fused sample at texture coordinate c. Called with literal i (one call
// a volume, below), so every sampler index is a constant after inlining: llvmpipe then reads
// one texture, not a switch over all of them.
void addLayer(const int i, vec3 c, float v[VOLUMES], int only, float exponent, float t, vec3 V,
              inout FusedSum f) {
    if (only >= 0 && i != only) return;
    if ((layerFlags[i] & 1) == 0 || !finite(v[i])) return;
    vec4 e = classifyLayer(i, v[i]);
    if ((layerFlags[i] & 4) != 0) {
        // Chosen by comparisons, not an index: a dynamically indexed array goes to memory.
        int j = layerWeightBy[i];
        float w = j == 0 ? v[0] : v[VOLUMES - 1];
#if VOLUMES > 2
        if (j == 1) w = v[1];
#endif
#if VOLUMES > 3
        if (j == 2) w = v[2];
#endif
        e.a *= finite(w) ? textureLod(layerAux[i], w * layerWeightMap[i].x + layerWeightMap[i].y,
                                      0.0).r
                         : 0.0;
    }
    if ((layerFlags[i] & 16) != 0) {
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
    if ((layerFlags[i] & 8) != 0) {
#if COUNT_SAMPLES
        atomicCounterIncrement(sampleCount);
#endif
        vec4 gt = textureLod(layerGradient[i], c, 0.0);
        vec3 g = gt.w < 0.999 ? vec3(0.0) : gt.xyz * layerGradScale[i];
        float gm = length(g);
        bool hasNormal = gm > layerEpsilon[i];
        vec3 n = hasNormal ? -g / gm : vec3(0.0);
        e.rgb = shadeWith(layerShading[i], e.rgb, hasNormal, n, V, layerHeadlight[i] != 0,
                          layerLightDir[i], layerLightTerms[i], layerWarm[i], layerCool[i],
                          layerGoochAB[i]);
        if (layerSilhouettes[i] != 0 && hasNormal)
            e.rgb = silhouetted(e.rgb, n, V, gm, layerSilColour[i], layerSilParams[i]);
    }
    // α' = 1 − (1 − α)^(Δs·stepScale/u), of M steps for alternating sampling.
    float a = 1.0 - pow(1.0 - e.a, exponent);
    if (layerCue[i] != 0) depthCued(t, layerCueNear[i], layerCueFar[i], layerCueParams[i], e.rgb, a);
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

float fetchLayer(const int i, vec3 c) {
#if COUNT_SAMPLES
    atomicCounterIncrement(sampleCount);
#endif
    return textureLod(layerVolume[i], c, 0.0).r;
}

// The fused sample at q (sample k of its ray, view depth t): straight colour, the step's
// opacity and the largest classified opacity (for the depth output). False when it shows
// nothing.
bool fusedSample(vec3 q, int k, float t, float stepScale, vec3 V, out vec3 colour,
                 out float alpha, out float classified) {
    vec3 c = q * texScale + texOffset;
    float v[VOLUMES];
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
