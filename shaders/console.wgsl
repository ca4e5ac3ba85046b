// The console's painter (app/dynasim/src/painter.rs): egui's triangles over the 3-D view.
//
// The same colour arithmetic as egui-wgpu's shader (vertex colours times the texture, in gamma
// space, premultiplied; dithered to eight bits when asked; converted to linear for an sRGB
// target), without its uniform branch to a manual bilinear filter, which a software rasterizer
// evaluates beside the hardware sample.

struct VertexOutput {
    @location(0) uv: vec2<f32>,
    @location(1) colour: vec4<f32>,
    @builtin(position) position: vec4<f32>,
};

struct Locals {
    screen_size_points: vec2<f32>,
    dithering: u32,
    _unused: u32,
};
@group(0) @binding(0) var<uniform> locals: Locals;

@group(1) @binding(0) var picture: texture_2d<f32>;
@group(1) @binding(1) var picture_sampler: sampler;

fn unpack(c: u32) -> vec4<f32> {
    return vec4<f32>(
        f32(c & 255u),
        f32((c >> 8u) & 255u),
        f32((c >> 16u) & 255u),
        f32((c >> 24u) & 255u),
    ) / 255.0;
}

@vertex
fn vs_main(
    @location(0) pos_points: vec2<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) colour: u32,
) -> VertexOutput {
    var out: VertexOutput;
    out.uv = uv;
    out.colour = unpack(colour);
    out.position = vec4<f32>(
        2.0 * pos_points.x / locals.screen_size_points.x - 1.0,
        1.0 - 2.0 * pos_points.y / locals.screen_size_points.y,
        0.0,
        1.0,
    );
    return out;
}

// Interleaved gradient noise (Jimenez 2014), scaled so that flat colours stay flat.
fn dither(rgb: vec3<f32>, frag: vec4<f32>) -> vec3<f32> {
    let f = 0.06711056 * frag.x + 0.00583715 * frag.y;
    let noise = (fract(52.9829189 * fract(f)) - 0.5) * 0.95;
    return rgb + noise / 255.0;
}

fn linear_from_gamma(srgb: vec3<f32>) -> vec3<f32> {
    let lower = srgb / vec3<f32>(12.92);
    let higher = pow((srgb + vec3<f32>(0.055)) / vec3<f32>(1.055), vec3<f32>(2.4));
    return select(higher, lower, srgb < vec3<f32>(0.04045));
}

fn dithered(gamma: vec4<f32>, frag: vec4<f32>) -> vec4<f32> {
    if locals.dithering == 1u {
        return vec4<f32>(dither(gamma.rgb, frag), gamma.a);
    }
    return gamma;
}

fn to_linear(gamma: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(linear_from_gamma(gamma.rgb), gamma.a);
}

@fragment
fn fs_textured_linear(in: VertexOutput) -> @location(0) vec4<f32> {
    let texel = textureSample(picture, picture_sampler, in.uv);
    return to_linear(dithered(in.colour * texel, in.position));
}

@fragment
fn fs_textured_gamma(in: VertexOutput) -> @location(0) vec4<f32> {
    let texel = textureSample(picture, picture_sampler, in.uv);
    return dithered(in.colour * texel, in.position);
}
