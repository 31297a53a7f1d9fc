// The lecture's fragment shader: fetch the sphere map at vN and mix it with the lit colour by
// texture_blend (0 blend, 1 modulate, 2 decal, 3 add), plus 4 = replace, which the slides show
// as a picture but their code lacks. As on the slides the texture is the file's display-encoded
// values (an 8-bit image uploaded as it is): the viewer holds linear values, so they are
// encoded with the slides' gamma 2.2 here (lecture_gamma_encode, this shader set only), and
// every mix happens on encoded values.
in vec2 vN;
in vec4 pass_Color;
in vec2 pass_TexCoord;

out vec4 color;

uniform int texture_blend;

// The slides' display gamma: a pure 2.2 power (the lecture shader set only; the corrected set
// and the background encode with srgb_encode).
vec3 lecture_gamma_encode(vec3 linear)
{
    return pow(max(linear, vec3(0.0)), vec3(1.0 / 2.2));
}

void main(void)
{
    // This function finds the color component for each texture coordinate.
    vec4 tex_linear = environment(vN);
    vec4 tex_color = vec4(lecture_gamma_encode(tex_linear.rgb), tex_linear.a);

    // This mixes the background color with the texture color.
    if (texture_blend == 0) {
        color = 0.5 * pass_Color + 0.5 * tex_color;
    } else if (texture_blend == 1) {
        color = pass_Color * tex_color;
    } else if (texture_blend == 2) {
        color = (1.0 - pass_Color.w) * pass_Color + tex_color;
    } else if (texture_blend == 4) {
        color = tex_color;
    } else {
        color = pass_Color + tex_color;
    }
}
