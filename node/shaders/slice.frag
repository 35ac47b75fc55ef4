// 3D-texture slicing of one brick: one fragment per sample plane t_k = k·Δs and pixel, drawn
// back to front and blended with over (projections: max, or sum). The fragment recomputes its
// sample point from per-plane coefficients that do not depend on the brick, so neighbouring
// bricks test the same float q against the same shared face and every sample is drawn once.
// Styles as in ray casting; isosurfaces crossed since the previous plane go in front of the
// plane's sample in one premultiplied output. Caps come in a pass of their own (CAP_PASS),
// drawn last: nothing kept lies in front of a cap. Fused volumes (FUSED) take the fused sample
// of node/shaders/fusion.glsl instead, with no caps.

#if !CAP_PASS
flat in float vDepth;
flat in vec3 vBase;
flat in vec3 vDx;
flat in vec3 vDy;
#endif

uniform sampler3D occupancy;
uniform vec3 cellOrigin;
uniform vec3 cellSize;
uniform ivec3 cellCount;

void main() {
    vec2 ndc = fragmentNdc();
    vec3 wdir = worldDir(ndc);
    float stepScale = length(wdir);
    vec3 V = -wdir / stepScale;
    vec3 base, dir;
    rayOf(ndc, base, dir);
    vec4 acc = vec4(0.0);
    float depth = infinity();
#if CAP_PASS
    cap(acc, depth, base, dir, V);
    if (!(acc.a > 0.0)) discard;
#else
    vec3 q = vBase + ndc.x * vDx + ndc.y * vDy;
    if (!owned(q)) discard;
    float t = vDepth;
#if FUSED && PROJECTION != 0
    // Fused projections, blended with max (mip: +v, minip: −v, a volume without a value
    // −FLT_MAX) or add (average: v or 0, a the count), as fused.frag encodes them.
    {
        if (!kept(q)) discard;
        vec4 v = fusedValues(q * texScale + texOffset);
        bvec4 use = projectedLayers(v);
        if (!any(use)) discard;
#if PROJECTION == 1
        acc = vec4(mix(vec4(-3.402823466e38), v, use).xyz, 1.0);
#elif PROJECTION == 2
        acc = vec4(mix(vec4(-3.402823466e38), -v, use).xyz, 1.0);
#else
        acc = vec4(mix(vec4(0.0), v, use).xyz, 1.0);
#endif
#if WITH_DEPTH
        if (projectedOpaque(v, use)) depth = t;
#endif
    }
#elif FUSED
    // The fused sample of every volume (node/shaders/fusion.glsl), after the isosurfaces crossed
    // since the previous plane; k from the plane's depth.
    {
        if (!kept(q)) discard;
        vec3 c = q * texScale + texOffset;
        vec4 v = fusedValues(c);
#if FUSED_ISO
        vec3 qp = q - ds * dir;
        if (insideVolume(qp) && kept(qp))
            fusedCrossings(acc, depth, base, dir, t - ds, fusedValues(qp * texScale + texOffset),
                           t, v, V);
#endif
        vec3 colour;
        float alpha, classified;
        if (fusedSample(v, c, int(round(t / ds)), t, stepScale, V, colour, alpha, classified))
            accumulate(acc, depth, colour, alpha, classified, t);
        if (!(acc.a > 0.0)) discard;
    }
#else
#if LEAP && !PREINT && ISO_COUNT == 0
    ivec3 cell = clamp(ivec3(floor((q - cellOrigin) / cellSize)), ivec3(0), cellCount - 1);
    if (texelFetch(occupancy, cell, 0).r == 0.0) discard;
#endif
    float v = fetch(q);
    if (!finite(v) || !kept(q)) discard;
#if PROJECTION == 0
#if ISO_COUNT > 0
    {
        vec3 qp = q - ds * dir;
        float vp = fetch(qp);
        if (insideVolume(qp) && kept(qp) && finite(vp))
            isoCrossings(acc, depth, base, dir, t - ds, vp, t, v, V);
    }
#endif
    float vb = v, vm = v, span = 1.0;
    vec3 colour;
    float alpha, classified;
#if PREINT
    // As in ray casting: segments stop at the volume's faces.
    vec2 through = slab(base, dir, vec3(0.0), volumeHi);
#if !ORTHO
    through.x = max(through.x, 0.0);
#endif
    {
        vec3 qn = q + ds * dir;
        float vn = fetch(qn);
        if (t + ds > through.y) {
            span = clamp((through.y - t) / ds, 0.0, 1.0);
        } else if (finite(vn)) {
            vb = vn;
            // As in ray casting: the midpoint only where the second difference allows a curve.
            vm = 0.5 * (v + vb);
            float vp = fetch(q - ds * dir);
            if (!(abs(vb - 2.0 * v + vp) <= preCurve)) {
                float mid = fetch(q + 0.5 * ds * dir);
                if (finite(mid)) vm = mid;
            }
        }
    }
    vec3 g0 = vec3(0.0), g1 = vec3(0.0), g2 = vec3(0.0);
    if (t - ds < through.x) {
        float part = clamp((t - through.x) / ds, 0.0, 1.0);
        if (classifySegment(v, v, v, part, stepScale, colour, alpha, classified)) {
#if NEEDS_GRADIENT
            g0 = gradientAt(q - part * ds * dir);
            g1 = gradientAt(q - 0.5 * part * ds * dir);
            g2 = gradientAt(q);
#endif
            if (styleSample(t, g0, g1, g2, V, colour, alpha))
                accumulate(acc, depth, colour, alpha, classified, t);
        }
    }
    if (classifySegment(v, vb, vm, span, stepScale, colour, alpha, classified)) {
#if NEEDS_GRADIENT
        g0 = gradientAt(q);
        g1 = gradientAt(q + (0.5 * span * ds) * dir);
        g2 = gradientAt(q + (span * ds) * dir);
#endif
        if (styleSample(t, g0, g1, g2, V, colour, alpha))
            accumulate(acc, depth, colour, alpha, classified, t);
    }
#else
    vec3 g0 = vec3(0.0);
    if (classifySegment(v, vb, vm, span, stepScale, colour, alpha, classified)) {
#if NEEDS_GRADIENT
        g0 = gradientAt(q);
#endif
        if (styleSample(t, g0, g0, g0, V, colour, alpha))
            accumulate(acc, depth, colour, alpha, classified, t);
    }
#endif
    if (!(acc.a > 0.0)) discard;
#else
    // Blended with max (mip: +v, minip: −v) or add (average: v, count 1); a = coverage.
#if PROJECTION == 2
    acc = vec4(-v, 0.0, 0.0, 1.0);
#else
    acc = vec4(v, PROJECTION == 3 ? 1.0 : 0.0, 0.0, 1.0);
#endif
#if WITH_DEPTH
    if (textureLod(transfer, v * tfMap.x + tfMap.y, 0.0).a >= depthThreshold) depth = t;
#endif
#endif
#endif  // FUSED
#endif
    outColor = acc;
#if WITH_DEPTH
    outDepth = depth;
#endif
}
