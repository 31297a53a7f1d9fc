#pragma once
// Draws a mesh with the lecture's or the corrected shaders into an offscreen float framebuffer,
// reads it back, or shows it in the window. Needs a current GL 3.3 context (GlContext).
#include <memory>
#include <string>
#include <vector>

#include "mesh.h"
#include "scene.h"
#include "sphmap/image.h"
#include "sphmap/status.h"

namespace sphview {

/// One GLSL source file: a name (for error messages) and its text.
struct ShaderFile {
    std::string name;
    std::string text;
};

/// The shader files: the ones compiled into the binary, or, when $SPHMAP_SHADER_DIR is set, the
/// files of that folder (for editing shaders without rebuilding).
sphmap::Result<std::vector<ShaderFile>> shaderFiles();

class Renderer {
public:
    /// Compiles and links every program. A compile error names the file and line.
    static sphmap::Result<std::unique_ptr<Renderer>> create();
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Uploads a mesh (replacing the previous one).
    void setMesh(const Mesh& mesh);
    /// Sets the environment: `lower` and, when mix > 0, `upper` (both sphere maps, row 0 at the
    /// top). A level is uploaded only when its id differs from the one held in that slot.
    sphmap::Status setEnvironment(const sphmap::Image& lower, int lowerId, const sphmap::Image* upper, int upperId,
                                  float mix, TextureFilter filter);
    /// Draws one frame of `width` × `height` pixels into the offscreen framebuffer.
    sphmap::Status render(const Scene& scene, int width, int height);
    /// The last frame as float RGBA, row 0 at the top: display-encoded colour (the shaders apply
    /// the sRGB curve; the lecture set's mesh gamma 2.2), alpha as the shader wrote it, the clear colour where nothing was drawn.
    sphmap::Image readPixels() const;
    /// Copies the last frame to the window's framebuffer.
    void present(int framebufferWidth, int framebufferHeight) const;
    /// Waits until the GL has finished every command (for timing).
    void finish() const;
    /// The driver's largest anisotropy (0 when it has no anisotropic filtering).
    float maxAnisotropy() const;
    /// GL_MAX_TEXTURE_SIZE.
    int maxTextureSize() const;
    /// How many texture uploads happened so far (tests check that unused levels are not sent).
    int uploads() const { return uploads_; }

    struct Program;  ///< a linked GLSL program and its uniform locations

private:
    Renderer() = default;
    struct Texture {
        unsigned id = 0;
        int level = -1;
        TextureFilter filter = TextureFilter::Linear;
    };
    sphmap::Status ensureFramebuffer(int width, int height);
    void setCommonUniforms(const Program& p, const Scene& scene, double aspect) const;
    sphmap::Status upload(Texture& slot, const sphmap::Image& image, int id, TextureFilter filter);

    std::unique_ptr<Program> lecture_, corrected_, background_;
    unsigned vao_ = 0, vbo_ = 0, ebo_ = 0, emptyVao_ = 0;
    int indexCount_ = 0;
    unsigned fbo_ = 0, colorTex_ = 0, depthRb_ = 0;
    int fbWidth_ = 0, fbHeight_ = 0;
    Texture slots_[2];
    float levelMix_ = 0.0f;
    int uploads_ = 0;
    mutable float maxAnisotropy_ = -1.0f;
};

} // namespace sphview
