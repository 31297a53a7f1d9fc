#pragma once
// What one frame shows: shader set, blend mode, map space, camera, lights, material.
#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sphview {

/// The lecture's shaders as the slides give them, or the corrected set.
enum class ShaderSet { Lecture, Corrected };
/// The fragment shader's texture_blend (0..3 as on the slides; 4 = replace, the slides' picture).
enum class BlendMode { Blend = 0, Modulate = 1, Decal = 2, Add = 3, Replace = 4 };
/// World-space map (view axis +z of the world, the lecture) or eye space (GL_SPHERE_MAP).
enum class MapSpace { World, Eye };
enum class Projection { Perspective, Orthographic };
/// Texture minification: bilinear on level 0, trilinear over mipmaps, or trilinear with
/// anisotropic filtering (sharper toward the sphere map's rim; ~4× slower on llvmpipe).
enum class TextureFilter { Linear, Mipmap, Anisotropic };

std::optional<ShaderSet> parseShaderSet(std::string_view name);
std::optional<BlendMode> parseBlendMode(std::string_view name);
std::optional<MapSpace> parseMapSpace(std::string_view name);
std::optional<Projection> parseProjection(std::string_view name);
std::optional<TextureFilter> parseTextureFilter(std::string_view name);
std::string_view shaderSetName(ShaderSet s);
std::string_view blendModeName(BlendMode b);
std::string_view mapSpaceName(MapSpace s);
std::string_view projectionName(Projection p);

/// An orbit camera looking at the origin (where the fitted mesh sits, radius 1).
struct Camera {
    Projection projection = Projection::Perspective;
    double yawDeg = 0.0;     ///< about +y; 0 = on the +z axis
    double pitchDeg = 0.0;   ///< above the xz plane, clamped to ±89°
    double distance = 3.0;   ///< from the origin
    double fovYDeg = 40.0;   ///< perspective vertical field of view
    double orthoZoom = 1.0;  ///< orthographic: >1 zooms in (1 = the unit sphere fills the shorter side)

    glm::dvec3 position() const;
    /// World → camera (lookAt the origin, +y up).
    glm::mat4 viewMatrix() const;
    /// Camera → clip for a viewport of the given aspect (width / height).
    glm::mat4 projectionMatrix(double aspect) const;
};

/// A light for the Phong loop. position.w = 0: a direction toward the light.
struct Light {
    glm::vec4 position{0.5f, 0.7f, 1.0f, 0.0f};
    glm::vec3 ambient{1.0f};
    glm::vec3 diffuse{1.0f};
    glm::vec3 specular{1.0f};
};

struct Material {
    glm::vec3 ambient{0.25f};
    glm::vec3 diffuse{0.75f};
    glm::vec3 specular{0.25f};
    float shininess = 32.0f;
    float alpha = 1.0f;
};

struct Scene {
    ShaderSet shader = ShaderSet::Corrected;
    BlendMode blend = BlendMode::Modulate;
    MapSpace space = MapSpace::World;
    TextureFilter filter = TextureFilter::Mipmap;
    Camera camera;
    std::vector<Light> lights{Light{}};
    Material material;
    glm::mat4 model{1.0f};           ///< object → world (fit and rotation)
    bool background = false;         ///< draw the environment behind the mesh
    glm::vec4 clearColor{0.18f, 0.18f, 0.2f, 1.0f};  ///< display-encoded, where no background
};

} // namespace sphview
