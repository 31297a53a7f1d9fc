#include "scene.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace sphview {

namespace {

template <class E, size_t N>
std::optional<E> lookup(const std::array<std::pair<std::string_view, E>, N>& table, std::string_view name)
{
    for (const auto& [key, value] : table)
        if (key == name) return value;
    return std::nullopt;
}
template <class E, size_t N>
std::string_view nameOf(const std::array<std::pair<std::string_view, E>, N>& table, E value)
{
    for (const auto& [key, v] : table)
        if (v == value) return key;
    return "?";
}

constexpr std::array<std::pair<std::string_view, ShaderSet>, 2> kShaderSets{{
    {"lecture", ShaderSet::Lecture}, {"corrected", ShaderSet::Corrected}}};
constexpr std::array<std::pair<std::string_view, BlendMode>, 5> kBlendModes{{
    {"blend", BlendMode::Blend}, {"modulate", BlendMode::Modulate}, {"decal", BlendMode::Decal},
    {"add", BlendMode::Add}, {"replace", BlendMode::Replace}}};
constexpr std::array<std::pair<std::string_view, MapSpace>, 2> kMapSpaces{{
    {"world", MapSpace::World}, {"eye", MapSpace::Eye}}};
constexpr std::array<std::pair<std::string_view, Projection>, 3> kProjections{{
    {"persp", Projection::Perspective}, {"ortho", Projection::Orthographic},
    {"perspective", Projection::Perspective}}};
constexpr std::array<std::pair<std::string_view, TextureFilter>, 3> kFilters{{
    {"linear", TextureFilter::Linear}, {"mipmap", TextureFilter::Mipmap}, {"aniso", TextureFilter::Anisotropic}}};
constexpr double kPi = 3.14159265358979323846;

} // namespace

std::optional<ShaderSet> parseShaderSet(std::string_view n) { return lookup(kShaderSets, n); }
std::optional<BlendMode> parseBlendMode(std::string_view n) { return lookup(kBlendModes, n); }
std::optional<MapSpace> parseMapSpace(std::string_view n) { return lookup(kMapSpaces, n); }
std::optional<Projection> parseProjection(std::string_view n) { return lookup(kProjections, n); }
std::optional<TextureFilter> parseTextureFilter(std::string_view n) { return lookup(kFilters, n); }
std::string_view shaderSetName(ShaderSet s) { return nameOf(kShaderSets, s); }
std::string_view blendModeName(BlendMode b) { return nameOf(kBlendModes, b); }
std::string_view mapSpaceName(MapSpace s) { return nameOf(kMapSpaces, s); }
std::string_view projectionName(Projection p) { return nameOf(kProjections, p); }

glm::dvec3 Camera::position() const
{
    const double yaw = yawDeg * kPi / 180.0;
    const double pitch = std::clamp(pitchDeg, -89.0, 89.0) * kPi / 180.0;
    return distance * glm::dvec3(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
}

glm::mat4 Camera::viewMatrix() const
{
    return glm::mat4(glm::lookAt(position(), glm::dvec3(0.0), glm::dvec3(0.0, 1.0, 0.0)));
}

glm::mat4 Camera::projectionMatrix(double aspect) const
{
    // The fitted mesh lies inside the unit sphere about the origin: near and far bracket it.
    const double nearZ = std::max(0.01, distance - 1.5);
    const double farZ = distance + 1.5;
    if (projection == Projection::Orthographic) {
        // The unit sphere touches the shorter side of the viewport.
        const double halfH = (aspect >= 1.0 ? 1.0 : 1.0 / aspect) / orthoZoom;
        const double halfW = halfH * aspect;
        return glm::mat4(glm::ortho(-halfW, halfW, -halfH, halfH, nearZ, farZ));
    }
    return glm::mat4(glm::perspective(fovYDeg * kPi / 180.0, aspect, nearZ, farZ));
}

} // namespace sphview
