// The sphere map (docs/design.md, layouts and texel centres), shared by the lecture and the
// corrected shaders. Its C++ twin is sphmap::makeProjection(Layout::Sphere, n, n); a test holds
// the two equal.
//
// View axis +z: for a unit direction r, m = 2·sqrt(rx² + ry² + (rz + 1)²), s = rx/m + 0.5,
// t = ry/m + 0.5, t up. The viewer uploads the image bottom row first, so texture t = 0 is the
// image's last row and this (s, t) is the texture coordinate as it stands.

// Sphere-map texture coordinate of a direction (any length but zero).
vec2 sphere_map_uv(vec3 dir)
{
    vec3 r = normalize(dir);
    // rz + 1 loses every digit near the rim (rz → −1) in float; for rz < 0 use the exact
    // (1 − rz²)/(1 − rz) = (rx² + ry²)/(1 − rz) instead.
    float rho2 = r.x * r.x + r.y * r.y;
    float zp1 = r.z >= 0.0 ? r.z + 1.0 : rho2 / (1.0 - r.z);
    float m = 2.0 * sqrt(rho2 + zp1 * zp1);
    // Guard: the singular direction r = (0, 0, −1) has m = 0 and is the whole rim; pick the
    // rim point at φ = 0 (s = 1, t = 0.5) instead of dividing by zero.
    if (m < 1e-20) return vec2(1.0, 0.5);
    return r.xy / m + 0.5;
}

// Reflects the eye ray off a surface and maps the reflection.
vec2 reflect_to_sphere_map(vec3 eye_to_surface, vec3 normal)
{
    vec3 r = reflect(normalize(eye_to_surface), normalize(normal));
    return sphere_map_uv(r);
}

// The lecture's function, with its signature: eye-to-surface vector from the camera position,
// reflection about the normal, sphere-map coordinate. What differs from the slides is inside
// sphere_map_uv and changes no result where the slides' version is defined: the guard (the
// slides divide by m = 0 for r = (0, 0, −1)), squares as products (the slides' pow(r.x, 2.)
// is undefined in GLSL for r.x < 0) and the cancellation-free rz + 1.
vec2 spherical_mapping(vec3 cameraPosition, vec3 surfacePosition, vec3 normal)
{
    // calculate the eye-to-surface vector
    vec3 eye_to_surface = normalize(surfacePosition - cameraPosition);
    // calculate the reflectance vector
    vec3 r = normalize(reflect(eye_to_surface, normal));
    // calculate the position of the texel
    return sphere_map_uv(r);
}
