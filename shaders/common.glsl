// Uniforms and helpers both shader sets share: the lights, the material, the environment
// texture (one glossy level, or two interpolated), the display encoding.

struct Light {
    vec4 position;   // w = 0: a direction toward the light; w = 1: a point
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
};

struct Material {
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
    float shininess;
    float alpha;
};

const int MAX_LIGHTS = 8;
uniform Light allLights[MAX_LIGHTS];
uniform int numLights;
uniform Material allMaterials[1];

uniform mat4 projectionMatrixBox;
uniform mat4 viewMatrixBox;
uniform mat4 modelMatrixBox;
uniform mat4 inverseViewMatrix;

// Phong: ambient + diffuse·max(n·l, 0) + specular·max(r·v, 0)^shininess, in linear light.
// The slides call useLight(light, surfacePosition, transformedNormal, normal, material) and do
// not show its body; this one lights with transformedNormal.xyz as given (the lecture's is not
// unit length: its w = 1 takes part in the normalisation).
vec4 useLight(Light light, vec4 surfacePosition, vec4 transformedNormal, vec3 normal, Material material)
{
    vec3 n = transformedNormal.xyz;
    vec3 cameraPosition = vec3(inverseViewMatrix[3][0], inverseViewMatrix[3][1], inverseViewMatrix[3][2]);
    vec3 toLight = light.position.w == 0.0 ? normalize(light.position.xyz)
                                           : normalize(light.position.xyz - surfacePosition.xyz);
    vec3 toEye = normalize(cameraPosition - surfacePosition.xyz);
    float diffuse = max(dot(n, toLight), 0.0);
    float specular = 0.0;
    if (diffuse > 0.0 && material.shininess > 0.0)
        specular = pow(max(dot(reflect(-toLight, n), toEye), 0.0), material.shininess);
    vec3 c = material.ambient * light.ambient + material.diffuse * light.diffuse * diffuse
           + material.specular * light.specular * specular;
    return vec4(c, material.alpha);
}

// The display encoding of the viewer's output: the sRGB transfer function (IEC 61966-2-1), the
// inverse of the curve the loader decodes 8-bit files with, so that a texel shown unchanged
// comes back as the value it was read as. (The lecture shader set keeps the slides' gamma 2.2,
// lecture_gamma_encode in lecture.vert / lecture.frag.)
vec3 srgb_encode(vec3 linear)
{
    vec3 c = max(linear, vec3(0.0));
    vec3 curve = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(12.92 * c, curve, step(vec3(0.0031308), c));
}
