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
uniform sampler1D layerWeight[VOLUMES];
uniform vec2 layerMap[VOLUMES];         // scalar table coordinate v·x + y
uniform int layerTableSize[VOLUMES];    // label maps: entries, label v at texel v
uniform int layerFlags[VOLUMES];        // 1 visible, 2 label, 4 weighted, 8 needs a gradient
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

// The fused sample at q (sample k of its ray, view depth t): straight colour, the step's
// opacity and the largest classified opacity (for the depth output). False when it shows
// nothing.
bool fusedSample(vec3 q, int k, float t, float stepScale, vec3 V, out vec3 colour,
                 out float alpha, out float classified) {
    vec3 c = q * texScale + texOffset;
    float v[VOLUMES];
    for (int i = 0; i < VOLUMES; ++i) {
#if COUNT_SAMPLES
        atomicCounterIncrement(sampleCount);
#endif
        v[i] = textureLod(layerVolume[i], c, 0.0).r;
    }
    // Alternating sampling: sample k is volume k mod M's alone, its opacity that of M steps.
    int only = fusionMode == FUSION_ALTERNATE ? ((k % VOLUMES) + VOLUMES) % VOLUMES : -1;
    float exponent = alphaExponent * stepScale * (only >= 0 ? float(VOLUMES) : 1.0);
    vec3 sumC = vec3(0.0);
    float sumA = 0.0, transmit = 1.0, best = 0.0, bestAlpha = 0.0;
    vec3 bestC = vec3(0.0);
    classified = 0.0;
    for (int i = 0; i < VOLUMES; ++i) {
        if (only >= 0 && i != only) continue;
        if ((layerFlags[i] & 1) == 0 || !finite(v[i])) continue;
        vec4 e = classifyLayer(i, v[i]);
        if ((layerFlags[i] & 4) != 0) {
            float w = 0.0;
            for (int j = 0; j < VOLUMES; ++j)
                if (j == layerWeightBy[i]) w = v[j];
            e.a *= finite(w) ? textureLod(layerWeight[i], w * layerWeightMap[i].x +
                                                              layerWeightMap[i].y, 0.0).r
                             : 0.0;
        }
        if (!(e.a > 0.0)) continue;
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
        float a = 1.0 - pow(1.0 - e.a, exponent);
        if (layerCue[i] != 0) depthCued(t, layerCueNear[i], layerCueFar[i], layerCueParams[i], e.rgb, a);
        if (fusionMode == FUSION_CHANNELS) {
            vec3 channel = vec3(i == 0, i == 1, i == 2);
            e.rgb = channel * max(e.r, max(e.g, e.b));
        }
        if (fusionMode == FUSION_PRIORITY) {
            if (e.a > best) {
                best = e.a;
                bestC = e.rgb;
                bestAlpha = a;
            }
            continue;
        }
        sumC += a * e.rgb;
        sumA += a;
        transmit *= 1.0 - a;
        classified = max(classified, e.a);
    }
    if (fusionMode == FUSION_PRIORITY) {
        colour = bestC;
        alpha = bestAlpha;
        classified = best;
    } else {
        // Opacity-weighted colour, opacity 1 − Π(1 − α_i).
        alpha = 1.0 - transmit;
        colour = sumA > 0.0 ? sumC / sumA : vec3(0.0);
    }
    return alpha > 0.0;
}
