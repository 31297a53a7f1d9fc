// The environment texture: a sphere map, or two levels of a glossy chain mixed by levelMix
// (the roughness falls between them). Values are linear (the loader decodes sRGB files).
uniform sampler2D tex;
uniform sampler2D texNext;
uniform float levelMix;

vec4 environment(vec2 uv)
{
    vec4 a = texture(tex, uv);
    if (levelMix <= 0.0) return a;
    return mix(a, texture(texNext, uv), levelMix);
}
