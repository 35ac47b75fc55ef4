// Ray casting the fused volumes of one brick (node/shaders/fusion.glsl), one fragment a pixel
// of the brick's rectangle: the global samples t_k = k·Δs that the brick owns, front to back,
// each the fused sample of every volume there, with early termination at `ertThreshold` and
// leaps over the macro cells no volume can show (LEAP; node/fused_layers.h occupancy).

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
#if LEAP
    // The macro cell the ray is in: every sample before cellExit lies in it.
    float cellExit = -infinity();
    bool empty = false;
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
        if (empty) {
            // No volume can show anything in this cell: go to its far side unfetched.
            k = max(k, int(ceil(cellExit / ds)) - 1);
            continue;
        }
#endif
        if (!kept(q)) continue;
        vec3 colour;
        float alpha, classified;
        if (fusedSample(q, k, t, stepScale, V, colour, alpha, classified)) {
            accumulate(acc, depth, colour, alpha, classified, t);
            if (acc.a >= ertThreshold) break;
        }
    }
    outColor = acc;
#if WITH_DEPTH
    outDepth = depth;
#endif
}
