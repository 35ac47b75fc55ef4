// The per-sample model of docs/styles.md and docs/fusion.md on the GPU, for one volume and for
// several alike: the rays, the brick, the clipping, every volume's textures and tables, the
// styles; fusion.glsl adds the fused sample, raycast.frag and slice.frag the march (the CPU
// reference, src/reference_render.cpp, is written apart on purpose). Prepended by
// node/program_cache.cpp with "#version 450 core", the variant's defines and the style struct
// (node/style_uniforms.h):
//   ORTHO            orthographic camera (else perspective)
//   PREINT           pre-integrated classification of one scalar volume (else post)
//   PROJECTION       0 composite, 1 mip, 2 minip, 3 average
//   CLIP_PLANES      clip planes, 0..6;  CLIP_BOX 0/1;  CAPPING 0/1 (one scalar volume)
//   WITH_DEPTH       write the view depth of the first opaque sample to location 1
//   LEAP             skip empty macro cells
//   COUNT_SAMPLES    count the volume textures' samples in an atomic counter (benchmarks)
//   FRONT            rays stop at the opacity the bricks in front leave (node/occlusion.h)
//   VOLUMES          the frame's volumes, 1..4, each with LAYER_FEATURES_i (below)
//   FUSED            RenderParams::fused: projections write every volume's value
//   FUSION_MODE      Fusion, as int
//   STROKES          rays blend the stroke pass's fragments; STROKE_PASS the pass itself;
//                    STROKE_SLOTS the fragments a pixel keeps (StrokeLayer::kSlotsPerPixel)
// Positions are continuous index coordinates q of the global voxel grid, computed the same
// way on every rank from the same uniforms, so that the half-open ownership test gives every
// sample to exactly one brick.

#define CLIP (CLIP_PLANES > 0 || CLIP_BOX)

layout(location = 0) out vec4 outColor;
#if WITH_DEPTH
layout(location = 1) out float outDepth;
#endif

// Pixels and rays.
uniform vec2 pixelOrigin;  // (x0, y0) of the brick's rectangle in frame pixels, y down
uniform vec2 ndcScale;     // (2/W, 2/H)
uniform float pixelStride; // frame pixels a fragment stands for (1; the occlusion pass's corners)
uniform vec3 qEye;         // the camera in index space: p(t) as CameraFrame::pointAt
uniform vec3 qForward;
uniform vec3 qRight;       // halfWidth·right/spacing
uniform vec3 qUp;          // halfHeight·up/spacing
uniform vec3 wForward;     // ... and in world space (direction and step length per unit t)
uniform vec3 wRight;
uniform vec3 wUp;
uniform float ds;          // Δs between sample planes t_k = k·Δs

// The brick and the volume.
uniform vec3 ownedLo;      // owned: ownedLo ≤ q < ownedHiTest per axis
uniform vec3 ownedHiTest;
uniform vec3 volumeHi;     // the volume is the closed index box [0, volumeHi]
uniform vec3 texScale;     // texture coordinate = q·texScale + texOffset
uniform vec3 texOffset;

// Classification: the step, pre-integration (one volume's table over its range) and depth.
uniform float alphaExponent;  // Δs/u
uniform sampler2D preint;     // segments of Δs
uniform sampler2D preintHalf; // segments of Δs/2, for the two halves of a curved segment
uniform vec2 preMap;          // table coordinate v·preMap.x + preMap.y
uniform float preLinear;      // a segment whose midpoint is this far off its chord is curved
uniform float preCurve;       // a second difference above this may hide such a midpoint
uniform float depthThreshold;

// Every volume's textures and tables (node/layer_textures.h), on the brick's texels; its
// style values are members of styles[i] (node/style_uniforms.h, declared from the parameter
// table before this file).
uniform sampler3D layerVolume[VOLUMES];
uniform sampler1D layerTable[VOLUMES];
uniform sampler3D layerGradient[VOLUMES];  // node/gradient_texture.h: xyz = gradient/scale
uniform sampler1D layerAux[VOLUMES];  // (weight, temporal colour, temporal opacity, gradient opacity)
uniform sampler3D layerRate[VOLUMES];    // temporal enhancement: |∂f/∂t| per texel
uniform vec2 layerRateMap[VOLUMES];      // aux coordinate of a rate r: r·x + y
uniform vec2 layerGoMap[VOLUMES];        // aux coordinate of |∇f|: |∇f|·x + y (gradient opacity)
uniform vec3 layerTemporalColour[VOLUMES];
uniform vec2 layerMap[VOLUMES];         // scalar table coordinate v·x + y
uniform int layerTableSize[VOLUMES];    // label maps: entries, label v at texel v
uniform int layerWeightBy[VOLUMES];     // the volume whose value weights this one
uniform vec2 layerWeightMap[VOLUMES];   // weight table coordinate v·x + y
uniform float layerGradScale[VOLUMES];
uniform float layerEpsilon[VOLUMES];
// What each volume's sample does, fixed per program (node/layer_textures.h, layerIsoCount): code
// for a feature no volume uses is not compiled, since llvmpipe runs both sides of a branch.
//   1 visible, 2 label map, 4 weighted, 8 gradient, 16 temporal, 32 silhouettes, 64 depth
//   cue, shading in bits 7–8 (0 none, 1 Phong, 2 Gooch), 512 gradient opacity, the number of
//   isosurfaces in bits 10–12.
#ifndef LAYER_FEATURES_1
#define LAYER_FEATURES_1 0
#endif
#ifndef LAYER_FEATURES_2
#define LAYER_FEATURES_2 0
#endif
#ifndef LAYER_FEATURES_3
#define LAYER_FEATURES_3 0
#endif
const int kFeatures[4] = int[4](LAYER_FEATURES_0, LAYER_FEATURES_1, LAYER_FEATURES_2, LAYER_FEATURES_3);
#define HAS(i, bit) ((kFeatures[i] & (bit)) != 0)
#define SHADING_OF(i) ((kFeatures[i] >> 7) & 3)
// Whether volume i's samples take styles from its gradient (it may have one for its
// isosurfaces alone); STYLED_0 the same for the preprocessor.
#define STYLED(i) (HAS(i, 8) && (HAS(i, 32 | 512) || SHADING_OF(i) != 0))
#define STYLED_0 \
    ((LAYER_FEATURES_0 & 8) != 0 && ((LAYER_FEATURES_0 & (32 | 512)) != 0 || ((LAYER_FEATURES_0 >> 7) & 3) != 0))
#define ISOS_OF(f) (((f) >> 10) & 7)
#if ISOS_OF(LAYER_FEATURES_0) + ISOS_OF(LAYER_FEATURES_1) + ISOS_OF(LAYER_FEATURES_2) + \
        ISOS_OF(LAYER_FEATURES_3) > 0
#define FUSED_ISO 1
uniform float layerIsoValue[VOLUMES * 4];  // volume i's isosurface j at 4i + j
uniform vec4 layerIsoColour[VOLUMES * 4];
#else
#define FUSED_ISO 0
#endif

// Clipping, in index space: a plane keeps dot(clipPlane.xyz, q) + clipPlane.w ≥ 0.
uniform vec4 clipPlane[6];
uniform vec3 clipNormal[6];   // world normals of the planes, into the kept side
uniform vec3 clipBoxLo;
uniform vec3 clipBoxHi;
uniform vec3 spacingSign;     // sign of the spacing per axis (index axis → world axis)
uniform float capGain;

float infinity() { return uintBitsToFloat(0x7f800000u); }

// pixelNdc of the fragment's frame pixel: FBO row j is frame row y0 + j, so the pixel centre
// (px + ½, py + ½) is pixelOrigin + gl_FragCoord.xy.
// The fragment's frame pixel centre (px + ½, py + ½): FBO row j is frame row y0 + j; with a
// stride s, fragment j stands for frame pixel s·j (the corners of the occlusion pass's tiles).
vec2 framePixelCentre() { return pixelOrigin + (gl_FragCoord.xy - 0.5) * pixelStride + 0.5; }

vec2 fragmentNdc() {
    vec2 p = framePixelCentre();
    return vec2(p.x * ndcScale.x - 1.0, 1.0 - p.y * ndcScale.y);
}

#if FRONT
// Per tile of tileSize² frame pixels, the transmittance the bricks in front of this one leave
// (an estimate from the tile's corners, node/occlusion.h).
uniform sampler2D frontTransmittance;
uniform float tileSize;
float transmittanceInFront() {
    return texelFetch(frontTransmittance, ivec2(framePixelCentre() / tileSize), 0).r;
}
#endif

// q(t) = base + t·dir for the pixel at `ndc` (index space).
void rayOf(vec2 ndc, out vec3 base, out vec3 dir) {
#if ORTHO
    base = qEye + ndc.x * qRight + ndc.y * qUp;
    dir = qForward;
#else
    base = qEye;
    dir = qForward + ndc.x * qRight + ndc.y * qUp;
#endif
}

// ∂p/∂t in world space: its length is the ray length per unit of view depth (stepScale).
vec3 worldDir(vec2 ndc) {
#if ORTHO
    return wForward;
#else
    return wForward + ndc.x * wRight + ndc.y * wUp;
#endif
}

bool owned(vec3 q) { return all(greaterThanEqual(q, ownedLo)) && all(lessThan(q, ownedHiTest)); }

// Sample k of the ray q(t) = base + t·dir, t_k = k·Δs.
vec3 samplePoint(vec3 base, vec3 dir, int k) { return base + (float(k) * ds) * dir; }

bool insideVolume(vec3 q) {
    return all(greaterThanEqual(q, vec3(0.0))) && all(lessThanEqual(q, volumeHi));
}

bool kept(vec3 q) {
#if CLIP_PLANES > 0
    for (int i = 0; i < CLIP_PLANES; ++i)
        if (dot(clipPlane[i].xyz, q) + clipPlane[i].w < 0.0) return false;
#endif
#if CLIP_BOX
    if (any(lessThan(q, clipBoxLo)) || any(greaterThan(q, clipBoxHi))) return false;
#endif
    return true;
}

#if COUNT_SAMPLES
layout(binding = 0, offset = 0) uniform atomic_uint sampleCount;
#endif

// Every sample of a volume texture goes through here (volume i, texture coordinate c; literal
// i, so that the sampler index is a constant: llvmpipe then reads one texture, not a switch).
float fetchLayer(const int i, vec3 c) {
#if COUNT_SAMPLES
    atomicCounterIncrement(sampleCount);
#endif
    return textureLod(layerVolume[i], c, 0.0).r;
}

// The first volume at index point q.
float fetch(vec3 q) { return fetchLayer(0, q * texScale + texOffset); }

// NaN/Inf samples are transparent (bit test: immune to fast-math folding of isnan).
bool finite(float v) { return (floatBitsToUint(v) & 0x7f800000u) != 0x7f800000u; }

// [t0, t1] where base + t·dir lies in the box [lo, hi] (slab method); t0 > t1 when it misses.
vec2 slab(vec3 base, vec3 dir, vec3 lo, vec3 hi) {
    vec3 inv = 1.0 / dir;  // ±inf on axes the ray runs parallel to
    vec3 ta = (lo - base) * inv, tb = (hi - base) * inv;
    vec3 tmin = min(ta, tb), tmax = max(ta, tb);
    // A parallel axis gives NaN when base sits exactly on a face: count it as inside.
    tmin = mix(tmin, vec3(-infinity()), isnan(tmin));
    tmax = mix(tmax, vec3(infinity()), isnan(tmax));
    return vec2(max(max(tmin.x, tmin.y), tmin.z), min(min(tmax.x, tmax.y), tmax.z));
}

// Two-sided Blinn–Phong or Gooch of straight colour c with unit normal n (when hasNormal),
// view direction V (towards the eye), clamped to [0, 1], in the lighting of style s: a light at
// the eye (headlight) or from the world direction lightDir, Blinn–Phong's terms, Gooch's warm,
// cool, α and β. Every volume's style goes through here.
vec3 shadeWith(int shading, vec3 c, bool hasNormal, vec3 n, vec3 V, int s) {
    if (shading == 0) return c;
    float nl = 1.0, nh = 0.0;
    if (hasNormal) {
        if (dot(n, V) < 0.0) n = -n;
        vec3 L = styles[s].headlight ? V : styles[s].lightDir;
        nl = dot(n, L);
        nh = max(dot(n, normalize(L + V)), 0.0);
    }
    float spec = hasNormal && styles[s].specular > 0.0
                     ? styles[s].specular * pow(nh, styles[s].shininess)
                     : 0.0;
    vec3 outColour;
    if (shading == 1) {
        outColour = c * (styles[s].ambient + styles[s].diffuse * max(nl, 0.0)) + spec;
    } else {
        float w = 0.5 * (1.0 + nl);
        outColour = w * (styles[s].goochWarm + styles[s].goochBeta * c) +
                    (1.0 - w) * (styles[s].goochCool + styles[s].goochAlpha * c) + spec;
    }
    return clamp(outColour, 0.0, 1.0);
}

// The opacity α' of a step of style s whose classified opacity is α (docs/styles.md, "The
// samples"), `exponent` the step's length over the opacity unit distance (of a table's segment:
// its share of one).
float stepOpacity(float alpha, float exponent, int s) {
    return 1.0 - pow(1.0 - alpha, exponent * styles[s].density);
}

// Silhouettes of style s: colour towards its colour where the unit normal n turns away from V,
// only where the gradient magnitude gm is large.
vec3 silhouetted(vec3 colour, vec3 n, vec3 V, float gm, int s) {
    float e = clamp(styles[s].silSharpness * (1.0 - abs(dot(n, V)) / styles[s].silThreshold), 0.0,
                    1.0);
    float m = clamp(2.0 * gm / styles[s].silGradient - 1.0, 0.0, 1.0);
    return mix(colour, styles[s].silColour, e * m);
}

// Depth cueing of style s at view depth t.
void depthCued(float t, int s, inout vec3 colour, inout float alpha) {
    float d = clamp((t - styles[s].cueNearDepth) / (styles[s].cueFarDepth - styles[s].cueNearDepth),
                    0.0, 1.0);
    colour *= mix(vec3(1.0), mix(styles[s].cueNear, styles[s].cueFar, d), styles[s].cueStrength);
    alpha *= 1.0 - styles[s].cueStrength * d;
}

// Volume i's gradient at texture coordinate c: central differences one texel either way along
// each axis of the brick's texture, in data units per world unit — one fetch of its gradient
// texture (node/gradient_texture.h), whose trilinear filter gives exactly that; near a
// non-finite value (w < 1), no gradient. Literal i, as fetchLayer.
vec3 layerGradientAt(const int i, vec3 c) {
#if COUNT_SAMPLES
    atomicCounterIncrement(sampleCount);
#endif
    vec4 g = textureLod(layerGradient[i], c, 0.0);
    return g.w < 0.999 ? vec3(0.0) : g.xyz * layerGradScale[i];
}

// Straight RGBA of volume i at value v: its table at v, a label map's entry of its label.
vec4 classifyLayer(int i, float v) {
    if (HAS(i, 2)) {
        int label = int(floor(v + 0.5));
        if (label < 0 || label >= layerTableSize[i]) return vec4(0.0);
        return texelFetch(layerTable[i], label, 0);
    }
    return textureLod(layerTable[i], v * layerMap[i].x + layerMap[i].y, 0.0);
}

// The lit colour of a surface of volume i (an isosurface crossing, a cap) with outward normal
// `normal` (any length; none when zero), by `shading`.
vec3 litSurface(int shading, vec3 c, vec3 normal, vec3 V, int i) {
    float len = length(normal);
    return shadeWith(shading, c, len > 0.0, len > 0.0 ? normal / len : normal, V, i);
}

// Front to back: acc += (1 − acc.a)·(C·α, α); depth at the first sample whose classified
// opacity reaches the threshold.
void accumulate(inout vec4 acc, inout float depth, vec3 colour, float alpha, float classified,
                float t) {
#if WITH_DEPTH
    if (depth == infinity() && classified >= depthThreshold && alpha > 0.0) depth = t;
#endif
    acc += (1.0 - acc.a) * vec4(colour * alpha, alpha);
}

#if PREINT
// Pre-integrated classification of the one volume's segment from value v to the next sample's
// vb, through vm halfway, over the share `span` of the step (less than 1 where it ends at the
// volume's face): straight colour and the step's opacity. False when it shows nothing. The
// table assumes the value runs linearly over the segment; where the midpoint departs from the
// chord by more than a table bin, the segment is integrated as two halves through it: front
// half over back half, C = C1 + (1 − α1)·C2.
bool classifySegment(float v, float vb, float vm, float span, float stepScale, out vec3 colour,
                     out float alpha, out float classified) {
    vec4 e;
    if (abs(vm - 0.5 * (v + vb)) <= preLinear) {
        e = textureLod(preint, vec2(v, vb) * preMap.x + preMap.y, 0.0);
    } else {
        vec4 e1 = textureLod(preintHalf, vec2(v, vm) * preMap.x + preMap.y, 0.0);
        vec4 e2 = textureLod(preintHalf, vec2(vm, vb) * preMap.x + preMap.y, 0.0);
        e = e1 + (1.0 - e1.a) * e2;
    }
    classified = e.a;
    colour = e.a > 0.0 ? e.rgb / e.a : vec3(0.0);
    // The table is for a segment of Δs; this one is Δs·stepScale·span long (exact for the
    // constant segments that end at a face).
    alpha = stepOpacity(e.a, stepScale * span, 0);
    return alpha > 0.0;
}

// The one volume's gradient at index point q (for its segments' styles).
vec3 gradientAt(vec3 q) { return layerGradientAt(0, q * texScale + texOffset); }

// The gradient's styles of the one volume at one point, for straight colour c: rgb shaded and
// silhouetted, a the gradient-opacity factor (1 without).
vec4 styledPoint(vec3 c, vec3 g, vec3 V) {
    float gm = length(g);
    bool hasNormal = gm > layerEpsilon[0];
    vec3 n = hasNormal ? -g / gm : vec3(0.0);
    float factor = 1.0;
    if (HAS(0, 512)) factor = textureLod(layerAux[0], gm * layerGoMap[0].x + layerGoMap[0].y, 0.0).a;
    vec3 colour = shadeWith(SHADING_OF(0), c, hasNormal, n, V, 0);
    if (HAS(0, 32) && hasNormal) colour = silhouetted(colour, n, V, gm, 0);
    return vec4(colour, factor);
}

// The styles of a pre-integrated segment at view depth t: Simpson's rule over the segment from
// the gradients at its front g0, middle g1 and back g2, each point's colour weighted by its
// gradient opacity (the factor scales the step's opacity); then depth cueing. False when
// nothing is left to show.
bool styleSegment(float t, vec3 g0, vec3 g1, vec3 g2, vec3 V, inout vec3 colour,
                  inout float alpha) {
#if STYLED_0
    vec4 s0 = styledPoint(colour, g0, V), s1 = styledPoint(colour, g1, V);
    vec4 s2 = styledPoint(colour, g2, V);
    float f = (s0.a + 4.0 * s1.a + s2.a) / 6.0;
    if (!(f > 0.0)) return false;
    colour = (s0.a * s0.rgb + 4.0 * s1.a * s1.rgb + s2.a * s2.rgb) / (6.0 * f);
    alpha *= f;
#endif
    if (HAS(0, 64)) depthCued(t, 0, colour, alpha);
    return alpha > 0.0;
}
#endif

#if CAPPING
// Where the ray enters the kept region through a clip surface while inside the volume, the
// data there, opacity min(1, α·capGain), lit with the surface's normal. Only the brick that
// owns the entry point draws it.
void cap(inout vec4 acc, inout float depth, vec3 base, vec3 dir, vec3 V) {
    float tIn = -infinity(), tOut = infinity();
    vec3 normal = vec3(0.0);
#if CLIP_PLANES > 0
    for (int i = 0; i < CLIP_PLANES; ++i) {
        float d0 = dot(clipPlane[i].xyz, base) + clipPlane[i].w;
        float d1 = dot(clipPlane[i].xyz, dir);
        if (d1 == 0.0) {
            if (d0 < 0.0) return;
            continue;
        }
        float t = -d0 / d1;
        if (d1 > 0.0) {
            if (t > tIn) {
                tIn = t;
                normal = -clipNormal[i];
            }
        } else {
            tOut = min(tOut, t);
        }
    }
#endif
#if CLIP_BOX
    vec3 inv = 1.0 / dir;
    vec3 ta = (clipBoxLo - base) * inv, tb = (clipBoxHi - base) * inv;
    vec3 tmin = min(ta, tb), tmax = max(ta, tb);
    for (int a = 0; a < 3; ++a) {
        if (isnan(tmin[a]) || isinf(inv[a])) continue;
        if (tmin[a] > tIn) {
            tIn = tmin[a];
            normal = vec3(0.0);
            normal[a] = (dir[a] > 0.0 ? -1.0 : 1.0) * spacingSign[a];
        }
        tOut = min(tOut, tmax[a]);
    }
    if (any(isinf(inv)) && (any(lessThan(base, clipBoxLo)) || any(greaterThan(base, clipBoxHi))))
        return;
#endif
    vec2 vol = slab(base, dir, vec3(0.0), volumeHi);
#if !ORTHO
    vol.x = max(vol.x, 0.0);
    if (!(tIn > 0.0)) return;
#endif
    if (!(tIn > vol.x && tIn <= vol.y && tIn <= tOut)) return;
    vec3 q = base + tIn * dir;
    if (!owned(q)) return;
    float v = fetch(q);
    if (!finite(v)) return;
    vec4 c = classifyLayer(0, v);
    float alpha = min(1.0, c.a * capGain);
    if (!(alpha > 0.0)) return;
    accumulate(acc, depth, litSurface(SHADING_OF(0), c.rgb, normal, V, 0), alpha, alpha, tIn);
}
#endif
