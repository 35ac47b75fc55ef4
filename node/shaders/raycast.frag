// Ray casting one brick, one fragment a pixel of the brick's rectangle, for one volume and for
// several. The samples are the global ones, t_k = k·Δs, each drawn by the brick that owns it;
// front to back, each the fused sample of every volume there (node/shaders/fusion.glsl; the
// one volume's pre-integrated segment with PREINT) after the isosurfaces crossed since the
// sample before, with early termination at `ertThreshold` and leaps over empty macro cells: a
// cell no volume can show anything in (and that holds no isovalue) is left at its far side
// after its first sample; for one volume's projections, a cell that cannot change the ray's
// max/min. With STROKES, the stroke fragments of the pixel (the stroke pass's lists,
// stroke.frag) are blended over at their view depths as the ray passes them.

uniform float ertThreshold;
uniform vec3 rayLo;      // the samples worth taking lie in the index box [rayLo, rayHi]
uniform vec3 rayHi;
uniform sampler3D occupancy;  // per macro cell: > 0 where the classification can show something
uniform sampler3D cellRange;  // per macro cell: (min, max) of the texels its samples touch
uniform vec3 cellOrigin;      // cell c spans cellOrigin + [c, c + 1)·cellSize (index space)
uniform vec3 cellSize;
uniform ivec3 cellCount;
#if PROXY
// Where the ray enters the first occupied block and leaves the last (node/empty_space.h,
// rasterized by the proxy pass); +inf/−inf where it meets none.
uniform sampler2D rayEnter;
uniform sampler2D rayLeave;
#endif

#if STROKES
layout(r32ui, binding = 1) uniform readonly uimage2D strokeHeads;  // fragments a pixel got
layout(std430, binding = 2) readonly buffer StrokeNodes { uvec4 strokeNodes[]; };
uniform int strokeRowLength;
// The pixel's stroke fragments (its slots, stroke.frag) are taken in the order of their key
// (view depth, then opacity): the next one is found by a walk over the slots, with no array to
// sort (most pixels have none or a few), and a sample costs one compare with its depth.
uint strokeFirst = 0u;  // the pixel's first slot
int strokeCount = 0;
float strokeAhead = 1.0 / 0.0;  // the next key's depth (+inf: none left)
float strokeAheadA = 0.0;
float strokeLastD = -1.0 / 0.0;  // the key last blended
float strokeLastA = 0.0;

bool keyBefore(float d1, float a1, float d2, float a2) { return d1 < d2 || (d1 == d2 && a1 < a2); }

void findNextStroke() {
    float bd = 1.0 / 0.0, ba = 0.0;
    for (int s = 0; s < strokeCount; ++s) {
        uvec4 n = strokeNodes[strokeFirst + uint(s)];
        float d = uintBitsToFloat(n.x), a = unpackHalf2x16(n.z).y;
        if (keyBefore(strokeLastD, strokeLastA, d, a) && keyBefore(d, a, bd, ba)) {
            bd = d;
            ba = a;
        }
    }
    strokeAhead = bd;
    strokeAheadA = ba;
}

void gatherStrokes() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    strokeCount = int(min(imageLoad(strokeHeads, pixel).r, uint(STROKE_SLOTS)));
    strokeFirst = (uint(pixel.y) * uint(strokeRowLength) + uint(pixel.x)) * uint(STROKE_SLOTS);
    if (strokeCount > 0) findNextStroke();
}

// The fragments in front of view depth t, in key order, over what the ray holds:
// C = C + (1 − α)·Cs.
void blendStrokes(inout vec4 acc, float t) {
    while (strokeAhead <= t && !isinf(strokeAhead)) {
        for (int s = 0; s < strokeCount; ++s) {
            uvec4 n = strokeNodes[strokeFirst + uint(s)];
            vec4 c = vec4(unpackHalf2x16(n.y), unpackHalf2x16(n.z));
            if (uintBitsToFloat(n.x) == strokeAhead && c.a == strokeAheadA)
                acc += (1.0 - acc.a) * c;
        }
        strokeLastD = strokeAhead;
        strokeLastA = strokeAheadA;
        findNextStroke();
    }
}
#endif

ivec3 cellOf(vec3 q) {
    return clamp(ivec3(floor((q - cellOrigin) / cellSize)), ivec3(0), cellCount - 1);
}

// The first sample index past the far side of `cell` along the ray.
int pastCell(ivec3 cell, vec3 base, vec3 dir) {
    vec3 lo = cellOrigin + vec3(cell) * cellSize;
    return int(ceil(slab(base, dir, lo, lo + cellSize).y / ds));
}

void main() {
    float ert = ertThreshold;
#if FRONT
    // Early termination across bricks: the ray stops once the light the front bricks let
    // through, times this brick's, is down to 1 − ertThreshold.
    {
        float front = transmittanceInFront();
        if (front <= 1.0 - ertThreshold) {
            outColor = vec4(0.0);
#if WITH_DEPTH
            outDepth = infinity();
#endif
            return;
        }
        ert = 1.0 - (1.0 - ertThreshold) / front;
    }
#endif
    vec2 ndc = fragmentNdc();
    vec3 base, dir;
    rayOf(ndc, base, dir);
    vec3 wdir = worldDir(ndc);
    float stepScale = length(wdir);
    vec3 V = -wdir / stepScale;
    vec2 tr = slab(base, dir, rayLo, rayHi);
#if PROXY
    {
        ivec2 pixel = ivec2(gl_FragCoord.xy);
        tr = vec2(max(tr.x, texelFetch(rayEnter, pixel, 0).r),
                  min(tr.y, texelFetch(rayLeave, pixel, 0).r));
    }
#endif
#if !ORTHO
    tr.x = max(tr.x, 0.0);
#endif
    vec4 acc = vec4(0.0);
    float depth = infinity();
#if STROKES
    gatherStrokes();
#endif
#if CAPPING
    cap(acc, depth, base, dir, V);
#endif
    // One plane beyond each end: the ownership test is the arbiter.
    int k0 = int(ceil(tr.x / ds)) - 1, k1 = int(floor(tr.y / ds)) + 1;
#if !ORTHO
    k0 = max(k0, 1);  // t > 0 only
#endif
    if (tr.x > tr.y) k1 = k0 - 1;
    // Ownership: this ray's samples in the owned region are a run of consecutive k (float
    // rounding is monotone, so each coordinate of q is monotone in k), found once at its two
    // ends with the test every brick makes the same way; the march itself takes none.
    while (k0 <= k1 && !owned(samplePoint(base, dir, k0))) ++k0;
    while (k1 >= k0 && !owned(samplePoint(base, dir, k1))) --k1;

#if PROJECTION == 0
#if PREINT
    // Where the ray enters and leaves the volume: segments stop at its faces.
    vec2 through = slab(base, dir, vec3(0.0), volumeHi);
#if !ORTHO
    through.x = max(through.x, 0.0);
#endif
    // Carried between iterations: this sample's value when the last one fetched it (as the
    // next sample of the segment), and the one before it.
    bool haveV = false;
    float carriedV = 0.0;
    float behind = 0.0;  // the previous sample's value, valid with haveV
#if STYLED_0
    // The gradient at sample carriedK, where the last segment ended.
    vec3 carriedG = vec3(0.0);
    int carriedK = k0 - 1;
#endif
#endif
#if FUSED_ISO
    // The previous sample's values, for the isosurfaces crossed since (valid with havePrev).
    bool havePrev = false;
    vec4 prevV = vec4(0.0);
#endif
#if LEAP
    // The macro cell the ray is in: every sample before cellExit lies in it.
    float cellExit = -infinity();
    bool empty = false;
#endif
    for (int k = k0; k <= k1; ++k) {
        float t = float(k) * ds;
        vec3 q = base + t * dir;
#if STROKES
        if (t >= strokeAhead) {
            blendStrokes(acc, t);
            if (acc.a >= ert) break;
        }
#endif
#if LEAP
        if (t >= cellExit) {
            ivec3 cell = cellOf(q);
            vec3 lo = cellOrigin + vec3(cell) * cellSize;
            cellExit = slab(base, dir, lo, lo + cellSize).y;
            empty = texelFetch(occupancy, cell, 0).r == 0.0;
        }
#if !PREINT && !FUSED_ISO
        if (empty) {
            // Nothing in this cell can show: go to its far side unfetched.
            k = max(k, int(ceil(cellExit / ds)) - 1);
            continue;
        }
#elif PREINT && !FUSED_ISO
        if (empty) {
            // A segment with both ends in this cell shows nothing (its values lie in the cell's
            // range): go unfetched to the cell's last sample, whose segment leaves the cell.
            int last = int(ceil(cellExit / ds)) - 1;
            if (last > k) {
                k = last - 1;
                haveV = false;
                continue;
            }
        }
#endif
#endif
        vec3 c = q * texScale + texOffset;
#if PREINT
        vec4 v = vec4(haveV ? carriedV : fetch(q), 0.0, 0.0, 0.0);
        const bool curveKnown = haveV;
        haveV = false;
#else
        vec4 v = fusedValues(c);
#endif
        bool isKept = kept(q);
#if FUSED_ISO
        if (isKept) {
            if (!havePrev) {
                // The previous sample counts when it lies in the volume and is kept.
                vec3 qp = base + float(k - 1) * ds * dir;
                prevV = fusedValues(qp * texScale + texOffset);
                havePrev = insideVolume(qp) && kept(qp);
            }
            if (havePrev) fusedCrossings(acc, depth, base, dir, t - ds, prevV, t, v, V);
        }
        havePrev = isKept;
        prevV = v;
        if (acc.a >= ert) break;
#endif
#if PREINT
        float vb = v.x, vm = v.x, span = 1.0;
        {
            // The segment to the next plane: its value, carried to the next iteration, and
            // the value halfway; the segment that leaves the volume stops at its face, at this
            // sample's value.
            vec3 qn = base + float(k + 1) * ds * dir;
            float vn = fetch(qn);
            carriedV = vn;
            haveV = true;
            if (t + ds > through.y) {
                span = clamp((through.y - t) / ds, 0.0, 1.0);
            } else if (finite(vn)) {
                vb = vn;
                // The second difference v_{k+1} − 2v_k + v_{k−1} points out a curved stretch of
                // the ray without a fetch; only there is the midpoint fetched to test the
                // segment. Where v_{k−1} was not carried (the ray's first sample in this brick,
                // or after a leap) it is fetched, so that the test, and so the segment, is the
                // same whichever brick draws it.
                vm = 0.5 * (v.x + vb);
                if (!curveKnown) behind = fetch(base + float(k - 1) * ds * dir);
                if (!(abs(vb - 2.0 * v.x + behind) <= preCurve)) {
                    float mid = fetch(base + (float(k) + 0.5) * ds * dir);
                    if (finite(mid)) vm = mid;
                }
            }
            behind = v.x;
        }
        if (finite(v.x) && isKept && HAS(0, 1)) {
            vec3 colour;
            float alpha, classified;
            vec3 g0 = vec3(0.0), g1 = vec3(0.0), g2 = vec3(0.0);
            if (t - ds < through.x) {
                // The first sample of the volume: the part from the face to it, at its value.
                float part = clamp((t - through.x) / ds, 0.0, 1.0);
                if (classifySegment(v.x, v.x, v.x, part, stepScale, colour, alpha, classified)) {
#if STYLED_0
                    g0 = gradientAt(q - part * ds * dir);
                    g1 = gradientAt(q - 0.5 * part * ds * dir);
                    g2 = gradientAt(q);
                    carriedG = g2;
                    carriedK = k;
#endif
                    if (styleSegment(t, g0, g1, g2, V, colour, alpha))
                        accumulate(acc, depth, colour, alpha, classified, t);
                }
            }
            if (classifySegment(v.x, vb, vm, span, stepScale, colour, alpha, classified)) {
#if STYLED_0
                // Simpson over the segment: its front (carried from the last segment's back
                // where that ended here), middle and back.
                g0 = carriedK == k ? carriedG : gradientAt(q);
                g1 = gradientAt(q + (0.5 * span * ds) * dir);
                g2 = gradientAt(q + (span * ds) * dir);
                carriedG = g2;
                carriedK = span == 1.0 ? k + 1 : k0 - 1;
#endif
                if (styleSegment(t, g0, g1, g2, V, colour, alpha))
                    accumulate(acc, depth, colour, alpha, classified, t);
            }
            if (acc.a >= ert) break;
        }
#else
        if (isKept) {
            vec3 colour;
            float alpha, classified;
            if (fusedSample(v, c, k, t, stepScale, V, colour, alpha, classified)) {
                accumulate(acc, depth, colour, alpha, classified, t);
                if (acc.a >= ert) break;
            }
        }
#endif
#if LEAP && FUSED_ISO
        if (empty) {
            // Leave the cell after its first sample; with pre-integration its last sample
            // still starts a segment into the next cell.
            int next = int(ceil(cellExit / ds));
#if PREINT
            next -= 1;
#endif
            if (next > k + 1) {
                k = next - 1;
#if PREINT
                haveV = false;
#endif
                havePrev = false;
            }
        }
#endif
    }
#if STROKES
    // The fragments behind the ray's last sample in this brick.
    if (acc.a < ert) blendStrokes(acc, infinity());
#endif
#elif FUSED
    // Fused projections: component i the max (MIP), min (MinIP) or sum (average) of volume i's
    // finite values along the ray, or ∓FLT_MAX where it had none (max, min); a = 1 where any
    // visible volume had a sample (average: the count of such samples). The host classifies
    // (src/projection.h, classifyFusedProjected).
    const float big = 3.402823466e38;
#if PROJECTION == 1
    vec4 best = vec4(-big);
#elif PROJECTION == 2
    vec4 best = vec4(big);
#else
    vec4 best = vec4(0.0);
#endif
    float count = 0.0;
    for (int k = k0; k <= k1; ++k) {
        vec3 q = base + float(k) * ds * dir;
        if (!kept(q)) continue;
        vec4 v = fusedValues(q * texScale + texOffset);
        bvec4 use = projectedLayers(v);
        if (!any(use)) continue;
        count += 1.0;
#if PROJECTION == 1
        best = mix(best, max(best, v), use);
#elif PROJECTION == 2
        best = mix(best, min(best, v), use);
#else
        best += mix(vec4(0.0), v, use);
#endif
#if WITH_DEPTH
        if (depth == infinity() && projectedOpaque(v, use)) depth = float(k) * ds;
#endif
    }
    acc = count > 0.0 ? vec4(best.xyz, PROJECTION == 3 ? count : 1.0) : vec4(0.0);
#else
    // One volume's projections: r = max/min/sum of the values, g = count (average), a = 1 where any counted.
#if PROJECTION == 1
    float best = -infinity();
#elif PROJECTION == 2
    float best = infinity();
#else
    float best = 0.0;
#endif
    float count = 0.0;
    for (int k = k0; k <= k1; ++k) {
        float t = float(k) * ds;
        vec3 q = base + t * dir;
#if LEAP && (PROJECTION == 1 || PROJECTION == 2)
        ivec3 cell = cellOf(q);
        vec2 range = texelFetch(cellRange, cell, 0).rg;
#if PROJECTION == 1
        bool useless = !(range.y > best);
#else
        bool useless = !(range.x < best);
#endif
        if (useless) {
            int next = pastCell(cell, base, dir);
            if (next > k + 1) k = next - 1;
            continue;
        }
#endif
        float v = fetch(q);
        if (!finite(v) || !kept(q)) continue;
        count += 1.0;
#if PROJECTION == 1
        best = max(best, v);
#elif PROJECTION == 2
        best = min(best, v);
#else
        best += v;
#endif
#if WITH_DEPTH
        if (depth == infinity() && classifyLayer(0, v).a >= depthThreshold) depth = t;
#endif
    }
    acc = count > 0.0 ? vec4(best, PROJECTION == 3 ? count : 0.0, 0.0, 1.0) : vec4(0.0);
#endif
    outColor = acc;
#if WITH_DEPTH
    outDepth = depth;
#endif
}
