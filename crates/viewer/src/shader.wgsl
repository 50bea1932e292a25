// The preview's pixel shading (crates/preview/src/shade.rs) on the GPU: OpenGL's
// fixed-function material lighting (global ambient 0.2, two-sided), cpfg's colormap index
// lighting and its rule for bicubic surfaces, and the unlit modes' flat colours.

struct Uniforms {
    clip: mat4x4<f32>,
    // xyz: the eye; w: 1 for perspective views.
    eye: vec4<f32>,
    // xyz: the unit viewing direction.
    forward: vec4<f32>,
    // xyz: the first light's direction (colormap lighting).
    light_dir: vec4<f32>,
    // x: diffuse reflection (colormaps); y, z: surface ambient and diffuse.
    params: vec4<f32>,
    // x: colour table entries; y: lights; z: shading (0 unlit, 1 flat, 2 smooth);
    // w: unused.
    counts: vec4<u32>,
    // xyz: the background (linear).
    background: vec4<f32>,
    // x, y: the target's size in pixels; z: the least half width a hair's ribbon is
    // drawn with, in pixels (0: as wide as it is).
    pixels: vec4<f32>,
}

struct Material {
    // w: shininess.
    ambient: vec4<f32>,
    diffuse: vec4<f32>,
    specular: vec4<f32>,
    emission: vec4<f32>,
}

struct Light {
    // x: 0 directional (v: towards the light), 1 point or spot (v: position).
    kind: vec4<f32>,
    v: vec4<f32>,
    ambient: vec4<f32>,
    diffuse: vec4<f32>,
    specular: vec4<f32>,
    attenuation: vec4<f32>,
}

@group(0) @binding(0) var<uniform> u: Uniforms;
@group(0) @binding(1) var<storage, read> materials: array<Material>;
@group(0) @binding(2) var<storage, read> lights: array<Light>;

// Kinds of vertex (flags & 3): colour-table materials, colormap, colormap on a bicubic
// surface, the OpenGL material of a shade tree (entries of `materials` per corner).
const TABLE: u32 = 0u;
const COLORMAP: u32 = 1u;
const COLORMAP_SURFACE: u32 = 2u;
const TREE: u32 = 3u;
// flags & 4: never lit (pixel lines, hairs).
const UNLIT: u32 = 4u;
// flags & 8: a hair, whose normal is its tangent; flags & 16: the back side of a surface;
// flags & 32: a wireframe edge, whose normal is its colour.
const HAIR: u32 = 8u;
const BACK: u32 = 16u;
// flags & 64: a corner of a hair segment's ribbon (`ribbon_corner`): `position` is the
// segment's middle, the corner's end lies uv.y back along the tangent (`normal`) from it,
// pushed sideways to face the viewer by uv.x along normalize(tangent × to-eye), the
// direction to the eye taken at the middle (as the preview's `ribbon` builds it on the
// CPU).
const HAIR_RIBBON: u32 = 64u;
// flags >> 8 & 3: the corner of an unindexed triangle (`geometry::CORNER_SHIFT`).
const CORNER_SHIFT: u32 = 8u;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) front: vec3<u32>,
    @location(3) back: vec3<u32>,
    @location(4) flags: u32,
    @location(5) uv: vec2<f32>,
    // The material's program (start and length in O, `shade_tree`), for TREE vertices.
    @location(6) program: vec2<u32>,
    // HAIR_RIBBON corners: the radius of the segment's thinner end.
    @location(7) thinnest: f32,
}

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) bary: vec3<f32>,
    @location(3) @interpolate(flat) front: vec3<u32>,
    @location(4) @interpolate(flat) back: vec3<u32>,
    @location(5) @interpolate(flat) flags: u32,
    @location(6) uv: vec2<f32>,
    @location(7) @interpolate(flat) program: vec2<u32>,
    // How much of a hair's drawn ribbon the hair covers (1 where it is drawn as wide as
    // it is, and for everything else).
    @location(8) cover: f32,
}

// Which hair segments a pipeline draws (`ribbon_corner`): 0 not hairs, 1 those drawn as
// wide as they are (opaque, depth written), 2 those widened to `u.pixels.z`, blended by
// the share they cover over everything opaque (depth tested, not written).
override HAIR_PASS: u32 = 0u;

// The colour with the share of the pixel it covers (the blended pass).
fn covered(in: VsOut, c: vec4<f32>) -> vec4<f32> {
    if HAIR_PASS == 2u {
        return vec4<f32>(c.xyz, in.cover);
    }
    return c;
}

@vertex
fn vs(v: VsIn) -> VsOut {
    var o: VsOut;
    var p = v.position;
    var uv = v.uv;
    var cover = 1.0;
    if (v.flags & HAIR_RIBBON) != 0u {
        let r = ribbon_corner(v);
        if r.w < 0.0 {
            // Not drawn in this pass: all six corners of the segment meet outside the
            // view (a triangle of no area, dropped before it is rasterized).
            o.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
            o.cover = 0.0;
            return o;
        }
        p = r.xyz;
        cover = r.w;
        uv = vec2<f32>(0.0);
    }
    o.clip = u.clip * vec4<f32>(p, 1.0);
    o.world = p;
    o.normal = v.normal;
    // The corner of the triangle (`geometry::CORNER_SHIFT`; zero in shared vertices,
    // whose fragments read no barycentrics).
    let k = (v.flags >> CORNER_SHIFT) & 3u;
    o.bary = vec3<f32>(f32(k == 0u), f32(k == 1u), f32(k == 2u));
    o.front = v.front;
    o.back = v.back;
    o.flags = v.flags;
    o.uv = uv;
    o.program = v.program;
    o.cover = cover;
    return o;
}

// The pixels a world length `w` at `p` spans along unit `d` on screen (-1 where either
// end is behind the eye: unknown).
fn pixels_along(p: vec3<f32>, d: vec3<f32>, w: f32) -> f32 {
    let a = u.clip * vec4<f32>(p, 1.0);
    let b = u.clip * vec4<f32>(p + d * w, 1.0);
    if a.w <= 0.0 || b.w <= 0.0 {
        return -1.0;
    }
    return length((b.xy / b.w - a.xy / a.w) * 0.5 * u.pixels.xy);
}

// A hair ribbon's corner (`HAIR_RIBBON`) and the share of the pixels drawn there that
// the hair covers, or w < 0 where this pass does not draw the segment. Segments whose
// thinner end is at least `u.pixels.z` pixels wide on each side are drawn as wide as they
// are, opaque (HAIR_PASS 0 or 1); the others (HAIR_PASS 2) with each end at least that
// wide and that much transparent: a hair thinner than a pixel covers its pixels by the
// share a box filter gives it, instead of breaking up into the few pixels whose centres
// it crosses. The choice is made of what all six corners hold alike (the middle, the
// tangent, the thinner radius), so that a segment is drawn whole in exactly one pass.
fn ribbon_corner(v: VsIn) -> vec4<f32> {
    let side = cross(v.normal, to_eye(v.position));
    let n = length(side);
    let end = v.position - v.uv.y * v.normal;
    if n <= 1e-30 {
        // Seen end on: nothing to widen (the preview draws no ribbon either).
        return vec4<f32>(end, select(-1.0, 1.0, HAIR_PASS != 2u));
    }
    let d = side / n;
    // A segment whose middle is behind the eye is drawn as wide as it is (clipped).
    let mid = pixels_along(v.position, d, v.thinnest);
    let thin = u.pixels.z > 0.0 && mid >= 0.0 && mid < u.pixels.z;
    if thin != (HAIR_PASS == 2u) {
        return vec4<f32>(end, -1.0);
    }
    var w = v.uv.x;
    var cover = 1.0;
    let px = pixels_along(end, d, abs(w));
    // An end behind the eye keeps its width (widening it by an unknown scale could
    // throw it across the screen).
    if thin && px >= 0.0 && px < u.pixels.z {
        cover = px / u.pixels.z;
        w = w * u.pixels.z / max(px, 1e-30);
    }
    return vec4<f32>(end + d * w, cover);
}

fn table(i: u32) -> Material {
    return materials[i % u.counts.x];
}

fn to_eye(p: vec3<f32>) -> vec3<f32> {
    if u.eye.w > 0.5 {
        return normalize(u.eye.xyz - p);
    }
    return -u.forward.xyz;
}

fn material_lit(m: Material, p: vec3<f32>, n: vec3<f32>, e: vec3<f32>) -> vec3<f32> {
    var c = m.emission.xyz + 0.2 * m.ambient.xyz;
    for (var k = 0u; k < u.counts.y; k++) {
        let l = lights[k];
        var to_light = normalize(l.v.xyz);
        var att = 1.0;
        if l.kind.x > 0.5 {
            let d = l.v.xyz - p;
            let dist = length(d);
            to_light = d / dist;
            let a = l.attenuation.xyz;
            att = 1.0 / max(a.x + a.y * dist + a.z * dist * dist, 1e-6);
        }
        let ndl = max(dot(n, to_light), 0.0);
        c += att * (l.ambient.xyz * m.ambient.xyz + l.diffuse.xyz * m.diffuse.xyz * ndl);
        if ndl > 0.0 && m.ambient.w > 0.0 {
            let s = pow(max(dot(n, normalize(to_light + e)), 0.0), m.ambient.w);
            c += att * l.specular.xyz * m.specular.xyz * s;
        }
    }
    return clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
}

// cpfg's colormap lighting: an offset within the colour's map of 256.
fn colormap_lit(index: u32, n: vec3<f32>) -> vec3<f32> {
    let offset = i32(trunc(u.params.x * dot(n, u.light_dir.xyz)));
    let base = i32(index) / 256 * 256;
    let i = clamp(i32(index) + offset, base, base + 255);
    return table(u32(i) & 0xffffu).diffuse.xyz;
}

// cpfg's colormap lighting of bicubic surfaces: four ramps of 64 entries.
fn colormap_surface(index: u32, n: vec3<f32>) -> vec3<f32> {
    let c = ((i32(index) - 256) % 256 + 256) % 256;
    let hue = c / 64;
    let t = c % 64;
    let s = u.params.y + u.params.z * abs(dot(n, u.light_dir.xyz));
    let k = clamp(i32(trunc(f32(t) * s)), 0, 63);
    return table(u32(256 + 64 * hue + k)).diffuse.xyz;
}

fn corner_mix(a: vec4<f32>, b: vec4<f32>, c: vec4<f32>, w: vec3<f32>) -> vec4<f32> {
    return a * w.x + b * w.y + c * w.z;
}

// The triangle's normal turned towards the viewer.
fn facing(e: vec3<f32>, px: vec3<f32>, py: vec3<f32>) -> vec3<f32> {
    var g = cross(px, py);
    g = g / max(length(g), 1e-30);
    if dot(g, e) < 0.0 {
        g = -g;
    }
    return g;
}

// The preview's look (`Look::Preview`): nothing of the shade trees' machine is compiled
// into it, so that plants without materials draw as fast as before it existed.
@fragment
fn fs(in: VsOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    // Derivatives before any branch.
    let e = to_eye(in.world);
    let g = facing(e, dpdx(in.world), dpdy(in.world));
    return covered(in, preview_shade(in, front_facing, g, e));
}

// Wireframe edges (`geometry::WIRE`): their colour, unlit, carried in the normal.
@fragment
fn fs_wire(in: VsOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.normal, 1.0);
}

// Hairs in the materials look without a material or with a `hair` node of constants
// (the usual `@Hm`): Kajiya–Kay of their colour, or of the node's parameters read
// straight from its program. Apart from `fs_materials`, whose machine makes every
// fragment several times slower on a software GPU (lavapipe runs every case of its
// switch for every instruction).
@fragment
fn fs_hairs(in: VsOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    let e = to_eye(in.world);
    let g = facing(e, dpdx(in.world), dpdy(in.world));
    if u.counts.z == 0u {
        return covered(in, preview_shade(in, front_facing, g, e));
    }
    var s: Surf;
    s.p = in.world;
    s.g = g;
    s.n = g;
    s.e = e;
    s.hair = true;
    s.t = in.normal;
    var c: vec3<f32>;
    if in.program.y == 5u {
        // A `hair` node of constants (`Programs::is_plain_hair`): four Consts, then Hair.
        let o = in.program.x;
        c = kajiya_kay(s, P[O[o].y].xyz, P[O[o + 1u].y].xyz, P[O[o + 2u].y].x, P[O[o + 3u].y].x);
    } else {
        let m = table(select(in.back.x, in.front.x, front_facing));
        c = kajiya_kay(s, m.diffuse.xyz, vec3<f32>(0.0), 0.0, 0.0);
    }
    return covered(in, vec4<f32>(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0));
}

// The materials look (`Look::Materials`) of shade trees: their programs.
@fragment
fn fs_materials(in: VsOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    let e = to_eye(in.world);
    // The triangle's derivatives of position by u and v (linear over it), from the
    // screen derivatives: [dp/du dp/dv] = [dp/dx dp/dy] J⁻¹, J = ∂(u, v)/∂(x, y).
    let px = dpdx(in.world);
    let py = dpdy(in.world);
    let g = facing(e, px, py);
    let tx = dpdx(in.uv);
    let ty = dpdy(in.uv);
    let det = tx.x * ty.y - tx.y * ty.x;
    var dpdu = vec3<f32>(0.0);
    var dpdv = vec3<f32>(0.0);
    if abs(det) > 1e-30 {
        dpdu = (ty.y * px - tx.y * py) / det;
        dpdv = (tx.x * py - ty.x * px) / det;
    }
    let kind = in.flags & 3u;
    let lit = (in.flags & UNLIT) == 0u && u.counts.z != 0u;
    let hair = (in.flags & HAIR) != 0u;
    if (kind == TREE || hair) && u.counts.z != 0u {
        var s: Surf;
        s.p = in.world;
        s.g = g;
        s.n = g;
        if u.counts.z == 2u && !hair {
            s.n = normalize(in.normal);
            if dot(s.n, g) < 0.0 {
                s.n = -s.n;
            }
        }
        s.e = e;
        s.uv = in.uv;
        s.dpdu = dpdu;
        s.dpdv = dpdv;
        s.front = front_facing == ((in.flags & BACK) == 0u);
        s.hair = hair;
        s.t = in.normal;
        s.fp = 0.5 * max(abs(tx.x), abs(ty.x));
        // Texels of a layer across the pixel, along its longer side.
        let texels = max(length(tx), length(ty)) * f32(textureDimensions(layers).x);
        s.lod = log2(max(texels, 1.0));
        var c: vec3<f32>;
        if kind == TREE {
            c = shade_tree(in.program.x, s);
        } else {
            let m = table(select(in.back.x, in.front.x, front_facing));
            c = kajiya_kay(s, m.diffuse.xyz, vec3<f32>(0.0), 0.0, 0.0);
        }
        return covered(in, vec4<f32>(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0));
    }
    return covered(in, preview_shade(in, front_facing, g, e));
}

// The preview's shading of a fragment: corner materials of trees, colour tables,
// colormaps, unlit colours.
fn preview_shade(in: VsOut, front_facing: bool, g: vec3<f32>, e: vec3<f32>) -> vec4<f32> {
    let kind = in.flags & 3u;
    let lit = (in.flags & UNLIT) == 0u && u.counts.z != 0u;
    var m: Material;
    if kind == TREE {
        // The corners' materials of the side seen (a front face with a twin holds the
        // back's in `back`).
        let corners = select(in.back, in.front, front_facing);
        let a = materials[corners.x];
        let b = materials[corners.y];
        let c = materials[corners.z];
        m.ambient = corner_mix(a.ambient, b.ambient, c.ambient, in.bary);
        m.diffuse = corner_mix(a.diffuse, b.diffuse, c.diffuse, in.bary);
        m.specular = corner_mix(a.specular, b.specular, c.specular, in.bary);
        m.emission = corner_mix(a.emission, b.emission, c.emission, in.bary);
    }
    let index = select(in.back.x, in.front.x, front_facing);
    if kind != TREE {
        m = table(index);
    }
    if !lit {
        return vec4<f32>(m.diffuse.xyz, 1.0);
    }
    var n = g;
    if u.counts.z == 2u {
        n = normalize(in.normal);
        if dot(n, g) < 0.0 {
            n = -n;
        }
    }
    if kind == COLORMAP_SURFACE {
        return vec4<f32>(colormap_surface(index, n), 1.0);
    }
    if kind == COLORMAP {
        return vec4<f32>(colormap_lit(index, n), 1.0);
    }
    return vec4<f32>(material_lit(m, in.world, n, e), 1.0);
}
