// The corrected fragment shader. Each fix over the slides is named where it happens.
in vec3 worldPosition;
in vec3 worldNormal;
in vec2 pass_TexCoord;

out vec4 color;

uniform int texture_blend;  // 0 blend, 1 modulate, 2 decal, 3 add, 4 replace
uniform int mapSpace;       // 0: world-space map; 1: eye space (GL_SPHERE_MAP)
uniform int orthographic;   // 1: every view ray is the camera's axis

void main(void)
{
    // Fix 2: the mapping uses the transformed (world-space) normal, not the object-space one.
    // Fix 3: per fragment: the interpolated normal is renormalised and the reflection computed
    // here, instead of interpolating (s, t) across large triangles.
    vec3 n = normalize(worldNormal);
    vec3 cameraPosition = vec3(inverseViewMatrix[3][0], inverseViewMatrix[3][1], inverseViewMatrix[3][2]);
    // With an orthographic camera the view ray is the camera's axis, not surface − camera.
    vec3 cameraForward = -vec3(inverseViewMatrix[2][0], inverseViewMatrix[2][1], inverseViewMatrix[2][2]);
    vec3 eye_to_surface = orthographic == 1 ? cameraForward : worldPosition - cameraPosition;
    if (mapSpace == 1) {
        eye_to_surface = mat3(viewMatrixBox) * eye_to_surface;
        n = mat3(viewMatrixBox) * n;
    }
    // Fix 4: the singular direction r = (0, 0, −1) is guarded inside sphere_map_uv.
    vec2 uv = reflect_to_sphere_map(eye_to_surface, n);
    vec4 tex_color = environment(uv);

    // Lighting per fragment, in linear light.
    vec3 wn = normalize(worldNormal);
    vec4 lit = vec4(0.0);
    for (int i = 0; i < numLights; i++)
        lit += useLight(allLights[i], vec4(worldPosition, 1.0), vec4(wn, 0.0), wn, allMaterials[0]);
    lit.a = allMaterials[0].alpha;

    // Fix 5: blending happens on linear values; the display encoding (sRGB) is applied once,
    // at the end.
    vec3 c;
    if (texture_blend == 0) {
        c = 0.5 * lit.rgb + 0.5 * tex_color.rgb;
    } else if (texture_blend == 1) {
        c = lit.rgb * tex_color.rgb;
    } else if (texture_blend == 2) {
        // Fix 6: decal weighs the texture by its own alpha (GL's decal: Cf·(1 − At) + Ct·At);
        // the slides use the lit colour's alpha and add the texture whole.
        c = mix(lit.rgb, tex_color.rgb, tex_color.a);
    } else if (texture_blend == 3) {
        c = lit.rgb + tex_color.rgb;
    } else {
        c = tex_color.rgb;
    }
    color = vec4(srgb_encode(c), lit.a);
}
