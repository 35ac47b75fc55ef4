// 3D-texture slicing of one brick: one fragment per sample plane t_k = k·Δs and pixel, drawn
// back to front and blended with over (projections: max, or sum). The fragment recomputes its
// sample point from per-plane coefficients that do not depend on the brick, so neighbouring
// bricks test the same float q against the same shared face and every sample is drawn once.
// Samples as in ray casting, for one volume and for several: the fused sample of every volume
// (node/shaders/fusion.glsl; the one volume's pre-integrated segment with PREINT), the
// isosurfaces crossed since the previous plane in front of it in one premultiplied output.
// Caps (one scalar volume) come in a pass of their own (CAP_PASS), drawn last: nothing kept
// lies in front of a cap.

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
#if PROJECTION != 0 && FUSED
    // Fused projections, blended with max (mip: +v, minip: −v, a volume without a value
    // −FLT_MAX) or add (average: v or 0, a the count), as raycast.frag encodes them.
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
#elif PROJECTION != 0
    // One volume's projection, blended with max (mip: +v, minip: −v) or add (average: v,
    // count 1); a = coverage.
    {
        float v = fetch(q);
        if (!finite(v) || !kept(q)) discard;
#if PROJECTION == 2
        acc = vec4(-v, 0.0, 0.0, 1.0);
#else
        acc = vec4(v, PROJECTION == 3 ? 1.0 : 0.0, 0.0, 1.0);
#endif
#if WITH_DEPTH
        if (classifyLayer(0, v).a >= depthThreshold) depth = t;
#endif
    }
#else
#if LEAP && !PREINT && !FUSED_ISO
    ivec3 cell = clamp(ivec3(floor((q - cellOrigin) / cellSize)), ivec3(0), cellCount - 1);
    if (texelFetch(occupancy, cell, 0).r == 0.0) discard;
#endif
    if (!kept(q)) discard;
    vec3 c = q * texScale + texOffset;
#if PREINT
    vec4 v = vec4(fetch(q), 0.0, 0.0, 0.0);
    if (!finite(v.x)) discard;
#else
    vec4 v = fusedValues(c);
#endif
#if FUSED_ISO
    {
        // The isosurfaces crossed since the previous plane, in front of this plane's sample.
        vec3 qp = q - ds * dir;
        if (insideVolume(qp) && kept(qp))
            fusedCrossings(acc, depth, base, dir, t - ds, fusedValues(qp * texScale + texOffset),
                           t, v, V);
    }
#endif
    vec3 colour;
    float alpha, classified;
#if PREINT
    // As in ray casting: segments stop at the volume's faces.
    float vb = v.x, vm = v.x, span = 1.0;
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
            vm = 0.5 * (v.x + vb);
            float vp = fetch(q - ds * dir);
            if (!(abs(vb - 2.0 * v.x + vp) <= preCurve)) {
                float mid = fetch(q + 0.5 * ds * dir);
                if (finite(mid)) vm = mid;
            }
        }
    }
    vec3 g0 = vec3(0.0), g1 = vec3(0.0), g2 = vec3(0.0);
    if (t - ds < through.x) {
        float part = clamp((t - through.x) / ds, 0.0, 1.0);
        if (classifySegment(v.x, v.x, v.x, part, stepScale, colour, alpha, classified)) {
#if STYLED_0
            g0 = gradientAt(q - part * ds * dir);
            g1 = gradientAt(q - 0.5 * part * ds * dir);
            g2 = gradientAt(q);
#endif
            if (styleSegment(t, g0, g1, g2, V, colour, alpha))
                accumulate(acc, depth, colour, alpha, classified, t);
        }
    }
    if (classifySegment(v.x, vb, vm, span, stepScale, colour, alpha, classified)) {
#if STYLED_0
        g0 = gradientAt(q);
        g1 = gradientAt(q + (0.5 * span * ds) * dir);
        g2 = gradientAt(q + (span * ds) * dir);
#endif
        if (styleSegment(t, g0, g1, g2, V, colour, alpha))
            accumulate(acc, depth, colour, alpha, classified, t);
    }
#else
    // k from the plane's depth.
    if (fusedSample(v, c, int(round(t / ds)), t, stepScale, V, colour, alpha, classified))
        accumulate(acc, depth, colour, alpha, classified, t);
#endif
    if (!(acc.a > 0.0)) discard;
#endif
#endif
    outColor = acc;
#if WITH_DEPTH
    outDepth = depth;
#endif
}
