// The environment behind the mesh: the direction through each pixel, looked up in the map
// (not reflected). An orthographic camera has one direction for every pixel, so the background
// is drawn with a perspective ray of the same orientation (backgroundTanHalfFov).
in vec2 ndc;
out vec4 color;

uniform int mapSpace;
uniform float backgroundTanHalfFov;
uniform float aspect;

void main(void)
{
    vec3 eyeRay = vec3(ndc.x * backgroundTanHalfFov * aspect, ndc.y * backgroundTanHalfFov, -1.0);
    vec3 dir = mapSpace == 1 ? eyeRay : mat3(inverseViewMatrix) * eyeRay;
    vec4 c = environment(sphere_map_uv(dir));
    color = vec4(srgb_encode(c.rgb), 1.0);
}
