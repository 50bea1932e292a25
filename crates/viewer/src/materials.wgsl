// What the shade trees compiled by `shade_tree.rs` are written with: each distinct
// program shape becomes a `shade_tree` function of its own (straight-line code reading
// its instructions' operands from O), in a shader of its own, with the lights of
// `shader.wgsl`, the parameters the sliders change (P), packed vein patterns and width
// functions (V) and texture layers. Each formula is the path tracer's
// (`sprig-render`, `sprig-pattern`) for one light at a time, lit as OpenGL lights are.

@group(0) @binding(7) var<storage, read> O: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read> P: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> V: array<f32>;
@group(0) @binding(5) var layers: texture_2d_array<f32>;
@group(0) @binding(6) var bilinear: sampler;

struct Surf {
    p: vec3<f32>,
    // The shading normal and the triangle's, both turned towards the viewer.
    n: vec3<f32>,
    g: vec3<f32>,
    // Towards the eye.
    e: vec3<f32>,
    uv: vec2<f32>,
    // The triangle's derivatives of position by u and v (zero without texture space).
    dpdu: vec3<f32>,
    dpdv: vec3<f32>,
    // The front side of the surface is seen.
    front: bool,
    // A hair, whose tangent is `t`.
    hair: bool,
    t: vec3<f32>,
    // The pixel's footprint in u: half its extent.
    fp: f32,
    // The mip level of the texture layers the pixel's footprint covers.
    lod: f32,
}

// One light at a shading point: its direction and the factor of distance attenuation.
struct Incident {
    l: vec3<f32>,
    att: f32,
}

fn incident(k: u32, p: vec3<f32>) -> Incident {
    let light = lights[k];
    var i: Incident;
    i.l = normalize(light.v.xyz);
    i.att = 1.0;
    if light.kind.x > 0.5 {
        let d = light.v.xyz - p;
        let dist = length(d);
        i.l = d / max(dist, 1e-30);
        let a = light.attenuation.xyz;
        i.att = 1.0 / max(a.x + a.y * dist + a.z * dist * dist, 1e-6);
    }
    return i;
}

// Phong as OpenGL lights it (global ambient 0.2): `material_lit` of shader.wgsl with
// colours from a shade tree.
fn lit_phong(s: Surf, ambient: vec3<f32>, diffuse: vec3<f32>, specular: vec3<f32>, power: f32) -> vec3<f32> {
    var c = 0.2 * ambient;
    for (var k = 0u; k < u.counts.y; k++) {
        let i = incident(k, s.p);
        let light = lights[k];
        let ndl = max(dot(s.n, i.l), 0.0);
        c += i.att * (light.ambient.xyz * ambient + light.diffuse.xyz * diffuse * ndl);
        if ndl > 0.0 && power > 0.0 {
            let h = pow(max(dot(s.n, normalize(i.l + s.e)), 0.0), power);
            c += i.att * light.specular.xyz * specular * h;
        }
    }
    return c;
}

// `adjust(saturation, value)` of Algorithm 3 (sprig_material::color::adjust_saturation_value).
fn adjust_sv(c0: vec3<f32>, saturation: f32, value: f32) -> vec3<f32> {
    let c = clamp(c0, vec3<f32>(0.0), vec3<f32>(1.0));
    let hi = max(c.x, max(c.y, c.z));
    if hi <= 0.0 {
        return vec3<f32>(0.0);
    }
    let lo = min(c.x, min(c.y, c.z));
    let sat = (hi - lo) / hi;
    let s2 = clamp(sat * saturation, 0.0, 1.0);
    let v2 = clamp(hi * value, 0.0, 1.0);
    if sat <= 0.0 {
        return vec3<f32>(v2);
    }
    return (1.0 - (1.0 - (c - lo) / (hi - lo)) * s2) * v2;
}

// The leaf and petal BDF (thesis §5.5, Algorithm 3; sprig-render's `Bsdf::leaf`): light
// from the side seen is reflected (the adjusted diffuse colour × (1 − transparency), plus
// Phong of the specular colour), light from behind transmitted (the diffuse colour ×
// translucency × (1 − transparency)); the lobes scaled down together where they would
// give back more than 1. The see-through share (transparency × translucency) shows the
// background's colour: an approximation of what lies behind.
fn lit_leaf(s: Surf, diffuse: vec3<f32>, specular: vec3<f32>, power: f32, value: f32,
            saturation: f32, translucency: f32, transparency: f32) -> vec3<f32> {
    let tl = clamp(translucency, 0.0, 1.0);
    let tp = clamp(transparency, 0.0, 1.0);
    let d = clamp(diffuse, vec3<f32>(0.0), vec3<f32>(1.0));
    var reflect = adjust_sv(d, saturation, value) * (1.0 - tp);
    var spec = max(specular, vec3<f32>(0.0));
    var transmit = d * (tl * (1.0 - tp));
    var through = tl * tp;
    let total = reflect + spec + transmit + vec3<f32>(through);
    let k = 1.0 / max(max(total.x, max(total.y, total.z)), 1.0);
    reflect *= k;
    spec *= k;
    transmit *= k;
    through *= k;
    var c = 0.2 * reflect + through * u.background.xyz;
    for (var j = 0u; j < u.counts.y; j++) {
        let i = incident(j, s.p);
        let light = lights[j];
        let ndl = dot(s.n, i.l);
        c += i.att * light.ambient.xyz * reflect;
        if ndl > 0.0 {
            c += i.att * light.diffuse.xyz * reflect * ndl;
            if power > 0.0 {
                let h = pow(max(dot(s.n, normalize(i.l + s.e)), 0.0), power);
                c += i.att * light.specular.xyz * spec * h;
            }
        } else {
            c += i.att * light.diffuse.xyz * transmit * (-ndl);
        }
    }
    return c;
}

// Diffuse transmission: light from behind the surface, of this colour.
// Ambient light, from every side, passes too.
fn lit_transmit(s: Surf, color: vec3<f32>) -> vec3<f32> {
    var c = 0.2 * color;
    for (var j = 0u; j < u.counts.y; j++) {
        let i = incident(j, s.p);
        c += i.att * (lights[j].ambient.xyz + lights[j].diffuse.xyz * max(-dot(s.n, i.l), 0.0)) * color;
    }
    return c;
}

// Hair shading (thesis §7.4; sprig-render's hair_bsdf.rs): Kajiya and Kay's diffuse
// (sin θi) and specular (the cosine to the mirror cone, to the power p) terms about the
// tangent, weighted by Goldman's backscattering 1 + κ on the viewer's side of the hair
// and 1 − κ behind it. The ambient term is OpenGL's global 0.2 alone: a hair's own
// colour lit by the lights' ambient light as well would wash thin hairs out against a
// light background (cpfg's lights are ambient 1 by default).
fn kajiya_kay(s: Surf, diffuse: vec3<f32>, specular: vec3<f32>, power: f32, backscatter: f32) -> vec3<f32> {
    let t = normalize(s.t);
    let te = dot(t, s.e);
    let sin_e = sqrt(max(1.0 - te * te, 0.0));
    let e_normal = s.e - te * t;
    var c = 0.2 * diffuse;
    for (var j = 0u; j < u.counts.y; j++) {
        let i = incident(j, s.p);
        let light = lights[j];
        let tl = dot(t, i.l);
        let sin_l = sqrt(max(1.0 - tl * tl, 0.0));
        let side = dot(i.l - tl * t, e_normal);
        let w = 1.0 + clamp(backscatter, -1.0, 1.0) * sign(side);
        let cone = max(sin_l * sin_e - tl * te, 0.0);
        var spec = vec3<f32>(0.0);
        if power > 0.0 {
            spec = specular * pow(cone, power);
        }
        c += i.att * light.diffuse.xyz * w * (diffuse * sin_l + spec);
    }
    return c;
}

// A texture layer at uv, wrapping or clamped (every image fills a layer): trilinear at
// mip level `lod` (0: the image itself, bilinear).
fn layer(index: u32, uv: vec2<f32>, wrap: bool, lod: f32) -> vec4<f32> {
    var t = uv;
    if wrap {
        t = fract(t);
    } else {
        t = clamp(t, vec2<f32>(0.0), vec2<f32>(1.0));
    }
    // Row 0 of an image is v = 1.
    return textureSampleLevel(layers, bilinear, vec2<f32>(t.x, 1.0 - t.y), index, lod);
}

// A width function sampled at `n` points over v in [0, 1] at V[o..], linearly
// interpolated (sprig-render's `WidthFunction`).
fn width_function(o: u32, n: u32, v: f32) -> f32 {
    let x = clamp(v, 0.0, 1.0) * f32(n - 1u);
    let i = min(u32(x), n - 2u);
    let f = x - f32(i);
    return mix(V[o + i], V[o + i + 1u], f);
}

// Samples of a width function (`WIDTH_SAMPLES` of shade_tree.rs).
const WIDTH_SAMPLES: u32 = 257u;

// The blade's width at the point: from the width function at V[f − 1] (f = 0: none) or
// from the triangle's geometry (its extent across u).
fn blade_width(s: Surf, f: u32) -> f32 {
    if f > 0u {
        return width_function(f - 1u, WIDTH_SAMPLES, s.uv.y);
    }
    return length(s.dpdu);
}

// dW/dl at the point, the rate at which the blade widens along its length: the width
// function at V[f − 1]'s slope over v (of its samples, as sprig-render's `WidthTable`)
// over the blade's length per v; 0 without a width function or a length.
fn blade_slope(s: Surf, f: u32) -> f32 {
    let len = length(s.dpdv);
    if f == 0u || !(len > 0.0) {
        return 0.0;
    }
    let x = clamp(s.uv.y, 0.0, 1.0) * f32(WIDTH_SAMPLES - 1u);
    let i = f - 1u + min(u32(x), WIDTH_SAMPLES - 2u);
    return (V[i + 1u] - V[i]) * f32(WIDTH_SAMPLES - 1u) / len;
}

// How much more of u a rim measured perpendicular to the edge covers than one measured
// across u, where the blade widens by `slope` (dW/dl): each edge leans by slope / 2
// (sprig_pattern::Outline::weight with a slope).
fn outline_lean(slope: f32) -> f32 {
    return sqrt(1.0 + 0.25 * slope * slope);
}

// The translucent rim of a blade (thesis §6.2.1; sprig_pattern::Outline::weight): 1 on
// the rim, 0 inside, a smooth step of `softness` times the rim between, widened to the
// pixel's footprint in u (`fp`, half-width) so that a far rim does not alias.
fn outline_weight(u0: f32, blade: f32, width: f32, softness: f32, fp: f32) -> f32 {
    if !(blade > 0.0) || !(width > 0.0) {
        return 0.0;
    }
    let rim = width / blade;
    let d = min(u0, 1.0 - u0);
    let half = max(max(0.5 * softness * rim, abs(fp)), 1e-7);
    return 1.0 - smoothstep(0.0, 1.0, (d - (rim - half)) / (2.0 * half));
}

// What the vein centres of one band at one v share (sprig-pattern's `At` and `Band`).
struct VeinBand {
    table: u32,
    cps: u32,
    seg: u32,
    basis: vec4<f32>,
    first_region: u32,
    region_width: f32,
    amplitude: f32,
    jitter: f32,
    blend: f32,
    // Where the parents' ends start in V (the band before's first region).
    parents: u32,
}

// The centre of vein k at v: its B-spline path, blended toward its parent's end in a
// transition (ParallelVeins::centre_at).
fn pv_centre(b: VeinBand, k: u32) -> f32 {
    var c = (f32(k) + 0.5) * b.region_width;
    if b.jitter != 0.0 {
        let i = b.table + (b.first_region + k) * b.cps + b.seg;
        c += b.amplitude * dot(b.basis, vec4<f32>(V[i], V[i + 1u], V[i + 2u], V[i + 3u]));
    }
    if b.blend > 0.0 {
        c += b.blend * (V[b.parents + k / 2u] - c);
    }
    return c;
}

// ∫₀ˢ of a vein's profile (sprig-pattern's `integral`): odd, ½ beyond the bounds.
fn pv_integral(x: f32) -> f32 {
    let a = min(abs(x), 1.0);
    return sign(x) * a * (1.0 + a * a * (0.5 * a - 1.0));
}

// Parallel veins (thesis §6.2.3, Algorithm 4): sprig_pattern::ParallelVeins::weight's
// formulas on the pattern packed at V[o..] (`ParallelVeins::packed`), point sampled, or
// averaged exactly over [u − fp, u + fp] (the pixel's footprint in u) as the path tracer
// averages over its ray's.
fn pv_weight(o: u32, u0: f32, v0: f32, blade: f32, fp0: f32) -> f32 {
    if !(blade > 0.0) {
        return 0.0;
    }
    let bands = u32(V[o]);
    let width = V[o + 2u];
    let ln_decay = V[o + 3u];
    let fade_k = V[o + 4u];
    let bounds = o + u32(V[o + 6u]);
    let band_at = o + u32(V[o + 7u]);
    let v = clamp(v0, 0.0, 1.0);
    var fp = abs(fp0);
    // Algorithm 4's band search: the inner bounds at or below v.
    var index = 0u;
    for (var i = 1u; i < bands; i++) {
        if V[bounds + i] <= v {
            index = i;
        }
    }
    let bo = band_at + 8u * index;
    let start = V[bo];
    let transition_end = V[bo + 1u];
    let regions = u32(V[bo + 3u]);
    var b: VeinBand;
    b.cps = u32(V[o + 1u]);
    b.jitter = V[o + 5u];
    b.table = o + u32(V[o + 9u]);
    b.region_width = V[bo + 4u];
    b.amplitude = V[bo + 5u];
    b.first_region = u32(V[bo + 6u]);
    b.blend = 0.0;
    if v < transition_end {
        let x = max((v - start) * V[bo + 2u], 0.0);
        b.blend = (2.0 * x - 3.0) * x * x + 1.0;
    }
    if index > 0u {
        b.parents = o + u32(V[o + 8u]) + u32(V[band_at + 8u * (index - 1u) + 6u]);
    }
    let inv_blade = 1.0 / blade;
    let widest = V[bo + 7u] * inv_blade;
    let reach = b.amplitude + b.blend * (0.5 * b.region_width + b.amplitude);
    let extent = reach + widest + fp;
    let n = f32(regions);
    let x = u0 * n;
    let lo = x - extent * n - 0.5;
    let hi = x + extent * n - 0.5;
    if !(hi >= 0.0) {
        return 0.0;
    }
    var first = 0u;
    if lo > 0.0 {
        first = u32(ceil(lo));
    }
    // Footprints wider than 256 veins average over the first 256.
    let last = min(min(u32(hi), regions - 1u), first + 255u);
    if first > last {
        return 0.0;
    }
    // The uniform cubic B-spline's segment and basis at v, shared by every vein.
    let segments = b.cps - 3u;
    let sv = v * f32(segments);
    b.seg = min(u32(sv), segments - 1u);
    let t = sv - f32(b.seg);
    let t2 = t * t;
    let t3 = t2 * t;
    let w = 1.0 - t;
    b.basis = vec4<f32>(w * w * w, 3.0 * t3 - 6.0 * t2 + 4.0,
                        -3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0, t3) / 6.0;
    let fade = 1.0 - fade_k * v * v;
    let half = 0.5 * width * inv_blade * exp(-ln_decay * v);
    if fp > 1e-3 * half && half > 0.0 && fade > 0.0 {
        // Each vein integrated over the part of the footprint nearer to it than to its
        // neighbours (ParallelVeins::filtered).
        let a = u0 - fp;
        let z = u0 + fp;
        var sum = 0.0;
        var below = -1e30;
        var c = pv_centre(b, first);
        for (var k = first; k <= last; k++) {
            var above = 1e30;
            var next = c;
            if k < last {
                next = pv_centre(b, k + 1u);
                above = 0.5 * (c + next);
            }
            let l = max(a, below);
            let h = min(z, above);
            if h > l {
                sum += half * (pv_integral((h - c) / half) - pv_integral((l - c) / half));
            }
            below = above;
            c = next;
        }
        return clamp(sum / (z - a), 0.0, 1.0) * fade;
    }
    // A point sample: the nearest vein.
    var nearest = 1e30;
    for (var k = first; k <= last; k++) {
        if b.blend > 0.0 {
            let mid = (f32(k) + 0.5) * b.region_width;
            let blended = mid + b.blend * (V[b.parents + k / 2u] - mid);
            if abs(u0 - blended) > (1.0 - b.blend) * b.amplitude + widest {
                continue;
            }
        }
        nearest = min(nearest, abs(u0 - pv_centre(b, k)));
    }
    if !(nearest < widest && fade > 0.0) || half <= 0.0 {
        return 0.0;
    }
    let r = nearest / half;
    if r >= 1.0 {
        return 0.0;
    }
    return (1.0 - r * r * (3.0 - 2.0 * r)) * fade;
}

// The shading normal perturbed by a height layer (sprig-render's `ShadeTree::bump_normal`,
// Blinn 1978): the surface displaced along n by `scale` × height × 1 % of its
// texture-space extent. `channel` picks the height from the texel (an image's mean of
// RGB, a venation pattern's alpha); `texel`: the image's texel size in uv.
fn bump_normal(s: Surf, index: u32, channel: vec4<f32>, texel: vec2<f32>, scale: f32, wrap: bool) -> vec3<f32> {
    if length(s.dpdu) == 0.0 || length(s.dpdv) == 0.0 {
        return s.n;
    }
    let du = vec2<f32>(texel.x, 0.0);
    let dv = vec2<f32>(0.0, texel.y);
    // Heights of the image itself, as the path tracer reads them.
    let hu = dot(layer(index, s.uv + du, wrap, 0.0), channel) - dot(layer(index, s.uv - du, wrap, 0.0), channel);
    let hv = dot(layer(index, s.uv + dv, wrap, 0.0), channel) - dot(layer(index, s.uv - dv, wrap, 0.0), channel);
    let k = scale * 0.01 * (length(s.dpdu) + length(s.dpdv)) / 2.0;
    let pu = s.dpdu + s.n * (hu / (2.0 * texel.x) * k);
    let pv = s.dpdv + s.n * (hv / (2.0 * texel.y) * k);
    var b = cross(pu, pv);
    let len = length(b);
    if len == 0.0 {
        return s.n;
    }
    b = b / len;
    if dot(b, s.n) < 0.0 {
        b = -b;
    }
    return b;
}

// A `hair` node: Kajiya–Kay on a hair, Phong of its colours on a surface (as the path
// tracer shades it there).
fn hair_shade(s: Surf, diffuse: vec3<f32>, specular: vec3<f32>, power: f32, backscatter: f32) -> vec3<f32> {
    if s.hair {
        return kajiya_kay(s, diffuse, specular, power, backscatter);
    }
    return lit_phong(s, diffuse, diffuse, specular, power);
}

// A bump map's height channel: an image's mean of RGB, or (flag 1) a venation
// pattern's alpha.
fn bump_channel(flags: u32) -> vec4<f32> {
    if (flags & 1u) != 0u {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    return vec4<f32>(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0);
}
