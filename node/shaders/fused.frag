// Ray casting the fused volumes of one brick (node/shaders/fusion.glsl), one fragment a pixel
// of the brick's rectangle: the global samples t_k = k·Δs that the brick owns, front to back,
// each the fused sample of every volume there (after the isosurfaces crossed since the sample
// before), with early termination at `ertThreshold` and
// leaps over the macro cells no volume can show (LEAP; node/fused_layers.h occupancy); or,
// for a projection (PROJECTION > 0), every volume's value projected along the ray.

uniform float ertThreshold;
uniform vec3 rayLo;  // the samples worth taking lie in the index box [rayLo, rayHi]
uniform vec3 rayHi;
#if LEAP
uniform sampler3D occupancy;  // per macro cell: > 0 where some volume can show something
uniform vec3 cellOrigin;      // cell c spans cellOrigin + [c, c + 1)·cellSize (index space)
uniform vec3 cellSize;
uniform ivec3 cellCount;
#endif

void main() {
    vec2 ndc = fragmentNdc();
    vec3 base, dir;
    rayOf(ndc, base, dir);
    vec3 wdir = worldDir(ndc);
    float stepScale = length(wdir);
    vec3 V = -wdir / stepScale;
    vec2 tr = slab(base, dir, rayLo, rayHi);
#if !ORTHO
    tr.x = max(tr.x, 0.0);
#endif
    vec4 acc = vec4(0.0);
    float depth = infinity();
    // As in raycast.frag: one plane beyond each end, the ownership test at the run's ends.
    int k0 = int(ceil(tr.x / ds)) - 1, k1 = int(floor(tr.y / ds)) + 1;
#if !ORTHO
    k0 = max(k0, 1);
#endif
    if (tr.x > tr.y) k1 = k0 - 1;
    while (k0 <= k1 && !owned(samplePoint(base, dir, k0))) ++k0;
    while (k1 >= k0 && !owned(samplePoint(base, dir, k1))) --k1;
#if PROJECTION != 0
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
#if LEAP
    // The macro cell the ray is in: every sample before cellExit lies in it.
    float cellExit = -infinity();
    bool empty = false;
#endif
#if FUSED_ISO
    // The previous sample's values, for the isosurfaces crossed since (valid with havePrev).
    bool havePrev = false;
    vec4 prevV = vec4(0.0);
#endif
    for (int k = k0; k <= k1; ++k) {
        float t = float(k) * ds;
        vec3 q = base + t * dir;
#if LEAP
        if (t >= cellExit) {
            ivec3 cell = clamp(ivec3(floor((q - cellOrigin) / cellSize)), ivec3(0), cellCount - 1);
            vec3 lo = cellOrigin + vec3(cell) * cellSize;
            cellExit = slab(base, dir, lo, lo + cellSize).y;
            empty = texelFetch(occupancy, cell, 0).r == 0.0;
        }
#if !FUSED_ISO
        if (empty) {
            // No volume can show anything in this cell: go to its far side unfetched.
            k = max(k, int(ceil(cellExit / ds)) - 1);
            continue;
        }
#endif
#endif
        if (!kept(q)) {
#if FUSED_ISO
            havePrev = false;
#endif
            continue;
        }
        vec3 c = q * texScale + texOffset;
        vec4 v = fusedValues(c);
#if FUSED_ISO
        if (!havePrev) {
            // The previous sample counts when it lies in the brick's texels and is kept.
            vec3 qp = base + float(k - 1) * ds * dir;
            prevV = fusedValues(qp * texScale + texOffset);
            havePrev = insideVolume(qp) && kept(qp);
        }
        if (havePrev) fusedCrossings(acc, depth, base, dir, t - ds, prevV, t, v, V);
        prevV = v;
        havePrev = true;
        if (acc.a >= ertThreshold) break;
#endif
        vec3 colour;
        float alpha, classified;
        if (fusedSample(v, c, k, t, stepScale, V, colour, alpha, classified)) {
            accumulate(acc, depth, colour, alpha, classified, t);
            if (acc.a >= ertThreshold) break;
        }
#if LEAP && FUSED_ISO
        if (empty) {
            // A cell that shows nothing and holds no isovalue: leave it after its first sample
            // (the crossings from the sample before it are taken), as raycast.frag does.
            int next = int(ceil(cellExit / ds));
            if (next > k + 1) {
                k = next - 1;
                havePrev = false;
            }
        }
#endif
    }
#endif
    outColor = acc;
#if WITH_DEPTH
    outDepth = depth;
#endif
}
