// dynasim's scene shader: lit, tiled and contoured surfaces, unlit lines, the water surface,
// and the sky. World frame NED (z down): the water surface is z = 0.

struct Frame {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    eye: vec4<f32>,          // xyz eye (m, NED)
    sun: vec4<f32>,          // xyz unit direction towards the sun
    water: vec4<f32>,        // rgb deep-water colour, a = attenuation (1/m)
    params: vec4<f32>,       // x contour spacing (m), y line width scale, z time (s), w spare
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) material: vec2<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) material: f32,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var o: VertexOut;
    o.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    o.world = v.position;
    o.normal = v.normal;
    o.color = v.color;
    o.material = v.material.x;
    return o;
}

// Length of the part of the sight line from the eye to `p` that runs under water.
fn underwater_length(p: vec3<f32>) -> f32 {
    let e = frame.eye.xyz;
    let total = distance(e, p);
    if (e.z >= 0.0 && p.z >= 0.0) {
        return total;
    }
    if (e.z < 0.0 && p.z < 0.0) {
        return 0.0;
    }
    // One end above the surface: the fraction below it.
    let below = max(p.z, e.z);
    return total * below / abs(p.z - e.z);
}

fn attenuate(c: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let k = frame.water.a;
    let t = exp(-k * underwater_length(p));
    // Light fades with depth too: deeper water is darker.
    let depth_dim = exp(-0.3 * k * max(p.z, 0.0));
    return mix(frame.water.rgb, c * depth_dim, t);
}

// 1 on a line every `spacing`, anti-aliased; fading out where the lines crowd closer than a
// few pixels (no moiré in the distance).
fn grid_line(x: f32, spacing: f32, width: f32) -> f32 {
    let f = abs(fract(x / spacing + 0.5) - 0.5) * spacing;
    let w = fwidth(x) * width;
    let line = 1.0 - smoothstep(w * 0.5, w * 1.5, f);
    return line * (1.0 - smoothstep(0.08, 0.25, fwidth(x) / spacing));
}

@fragment
fn fs_main(i: VertexOut) -> @location(0) vec4<f32> {
    var base = i.color.rgb;
    let m = u32(i.material + 0.5);
    let n = normalize(i.normal);
    // Tiles: 0.3 m tiles with grout lines; dark lane stripes along the pool floor.
    if (m == 1u) {
        let p = i.world;
        var a = 0.0;
        if (abs(n.z) > 0.7) {
            a = max(grid_line(p.x, 0.3, 1.2), grid_line(p.y, 0.3, 1.2));
            // Lanes every 2.3 m across the width, 0.25 m wide, on the floor.
            let lane = abs(fract((p.x - 1.05) / 2.3 + 0.5) - 0.5) * 2.3;
            if (lane < 0.125 && p.y > 1.5 && p.y < 34.3) {
                base = vec3<f32>(0.02, 0.05, 0.25);
            }
        } else if (abs(n.x) > 0.7) {
            a = max(grid_line(p.y, 0.3, 1.2), grid_line(p.z, 0.3, 1.2));
        } else {
            a = max(grid_line(p.x, 0.3, 1.2), grid_line(p.z, 0.3, 1.2));
        }
        base = mix(base, vec3<f32>(0.25, 0.35, 0.4), a * 0.6);
    }
    // Terrain: contour lines every `params.x` metres of depth.
    if (m == 2u && frame.params.x > 0.0) {
        let c = grid_line(i.world.z, frame.params.x, 1.0);
        base = mix(base, base * 0.35, c * 0.8);
    }
    var lit = base;
    if (m != 3u) {
        let facing = select(n, -n, dot(n, frame.eye.xyz - i.world) < 0.0);
        let diffuse = max(dot(facing, frame.sun.xyz), 0.0);
        lit = base * (0.35 + 0.75 * diffuse);
    }
    // Opaque meshes are drawn without blending; the ghost's alpha makes it see-through.
    return vec4<f32>(attenuate(lit, i.world), i.color.a);
}

// The water surface: translucent, lighter seen from below (the bright ceiling of the pool).
@fragment
fn fs_water(i: VertexOut) -> @location(0) vec4<f32> {
    let e = frame.eye.xyz;
    if (e.z > 0.0) {
        let c = attenuate(vec3<f32>(0.55, 0.8, 0.85), i.world);
        return vec4<f32>(c, 0.55);
    }
    // From above: the sky's reflection over the water's colour, by the angle of view.
    let v = normalize(e - i.world);
    let fresnel = 0.15 + 0.6 * pow(1.0 - abs(v.z), 4.0);
    let c = mix(vec3<f32>(0.02, 0.25, 0.35), vec3<f32>(0.65, 0.8, 0.95), fresnel);
    return vec4<f32>(c, 0.35 + 0.5 * fresnel);
}

// The sky (or, under water, the water itself): a full-screen triangle behind everything.
struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

@vertex
fn vs_sky(@builtin(vertex_index) k: u32) -> SkyOut {
    let xy = vec2<f32>(f32((k << 1u) & 2u) * 2.0 - 1.0, f32(k & 2u) * 2.0 - 1.0);
    var o: SkyOut;
    o.clip = vec4<f32>(xy, 1.0, 1.0);
    o.ndc = xy;
    return o;
}

@fragment
fn fs_sky(i: SkyOut) -> @location(0) vec4<f32> {
    let far = frame.inv_view_proj * vec4<f32>(i.ndc, 1.0, 1.0);
    let near = frame.inv_view_proj * vec4<f32>(i.ndc, 0.0, 1.0);
    let dir = normalize(far.xyz / far.w - near.xyz / near.w);
    let up = -dir.z;
    if (frame.eye.z > 0.0) {
        // Under water: brighter looking up towards the surface.
        let c = frame.water.rgb * (0.6 + 0.8 * max(up, 0.0));
        return vec4<f32>(c, 1.0);
    }
    let horizon = vec3<f32>(0.75, 0.85, 0.95);
    let zenith = vec3<f32>(0.25, 0.45, 0.8);
    let c = mix(horizon, zenith, clamp(up * 1.5, 0.0, 1.0));
    // Below the horizon, beyond the terrain: a grey haze.
    let haze = vec3<f32>(0.55, 0.6, 0.62);
    return vec4<f32>(select(c, haze, up < 0.0), 1.0);
}

// What an opaque console panel will cover: depth 0, nearer than anything, so the scene is
// not shaded there (the colour is not written).
@vertex
fn vs_cover(@location(0) ndc: vec2<f32>) -> @builtin(position) vec4<f32> {
    return vec4<f32>(ndc, 0.0, 1.0);
}

@fragment
fn fs_cover() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}
