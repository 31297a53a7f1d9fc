// The lecture's vertex shader, as the slides give it (Radkowski, ME/CprE/ComS 557, 2015):
// world-space normal and position, the Phong light loop, gamma 1/2.2 per vertex, and the
// sphere-map coordinate per vertex. Its mistakes are kept on purpose (see corrected.vert):
//   - the normal is transformed with w = 1, which adds the translation (into w, and the
//     normalised vec4 then has an xyz shorter than 1: the lighting dims where the mesh is
//     off-centre);
//   - spherical_mapping gets the object-space normal, not the transformed one;
//   - the reflection is computed per vertex and its (s, t) interpolated across the triangle;
//   - with an orthographic camera it still uses surface − camera position as the view ray.
in vec3 in_Position;
in vec3 in_Normal;
in vec2 in_TexCoord;

out vec2 vN;
out vec4 pass_Color;
out vec2 pass_TexCoord;

uniform int mapSpace;  // 0: world-space map (the lecture); 1: eye space (GL_SPHERE_MAP)

// The slides' display gamma: a pure 2.2 power, alpha included (the lecture shader set only).
vec4 lecture_gamma_encode(vec4 linear)
{
    return pow(linear, vec4(1.0 / 2.2));
}

void main(void)
{
    // Calculate the normal vector and surface position in world coordinates
    vec3 normal = normalize(in_Normal);
    vec4 transformedNormal = normalize(transpose(inverse(modelMatrixBox)) * vec4(normal, 1.0));
    vec4 surfacePosition = modelMatrixBox * vec4(in_Position, 1.0);

    // Calculate the color
    vec4 linearColor = vec4(0.0, 0.0, 0.0, 0.0);
    for (int i = 0; i < numLights; i++) {
        vec4 new_light = useLight(allLights[i], surfacePosition, transformedNormal, normal, allMaterials[0]);
        linearColor = linearColor + new_light;
    }

    //-----
    // Environment mapping
    vec3 cameraPosition = vec3(inverseViewMatrix[3][0], inverseViewMatrix[3][1], inverseViewMatrix[3][2]);
    if (mapSpace == 0) {
        vN = spherical_mapping(cameraPosition, surfacePosition.xyz, normal.xyz);
    } else {
        // Eye space: the same computation with every vector in camera coordinates.
        vec3 eyeSurface = (viewMatrixBox * surfacePosition).xyz;
        vec3 eyeNormal = mat3(viewMatrixBox) * normal.xyz;
        vN = spherical_mapping(vec3(0.0), eyeSurface, eyeNormal);
    }

    // Gamma correction
    vec4 finalColor = lecture_gamma_encode(linearColor);

    // Pass the color
    pass_Color = vec4(finalColor);

    // Passes the projected position to the fragment shader / rasterization process.
    gl_Position = projectionMatrixBox * viewMatrixBox * modelMatrixBox * vec4(in_Position, 1.0);

    // Passes the texture coordinates to the next pipeline processes.
    pass_TexCoord = in_TexCoord;
}
