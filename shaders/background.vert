// A full-screen triangle; the fragment shader looks the environment up along each pixel's ray.
out vec2 ndc;

void main(void)
{
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    ndc = p;
    gl_Position = vec4(p, 1.0, 1.0);
}
