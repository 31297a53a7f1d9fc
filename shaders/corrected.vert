// The corrected vertex shader: passes world-space position and normal to the fragment shader,
// which does the lighting and the mapping per fragment.
in vec3 in_Position;
in vec3 in_Normal;
in vec2 in_TexCoord;

out vec3 worldPosition;
out vec3 worldNormal;
out vec2 pass_TexCoord;

void main(void)
{
    vec4 surfacePosition = modelMatrixBox * vec4(in_Position, 1.0);
    // Fix 1: a normal is a direction: transform it with w = 0 by the inverse transpose of the
    // model matrix. The slides use w = 1: the translation then lands in w (the inverse
    // transpose carries it in its bottom row), and normalising that vec4 shortens xyz by a
    // factor that varies over the mesh, which dims and skews their Phong lighting.
    worldNormal = mat3(transpose(inverse(modelMatrixBox))) * in_Normal;
    worldPosition = surfacePosition.xyz;
    gl_Position = projectionMatrixBox * viewMatrixBox * surfacePosition;
    pass_TexCoord = in_TexCoord;
}
