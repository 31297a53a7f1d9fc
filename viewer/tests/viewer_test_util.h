#pragma once
// Shared by the viewer tests: one GL context per test program, decoding of the shaders' display
// encoding,
// analytic maps, and a CPU rasteriser that renders the corrected shader's replace mode with the
// library's projection (the reference the GPU frames are held to).
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "context.h"
#include "mesh.h"
#include "renderer.h"
#include "scene.h"
#include "sphmap/analytic.h"
#include "sphmap/image.h"
#include "sphmap/io.h"
#include "sphmap/projection.h"

namespace sphview::test {

/// The GL context and renderer, made once per test program (each needs a display: CTest runs
/// these programs under tests/headless_run.sh, a private Xvfb).
struct Gl {
    std::unique_ptr<GlContext> context;
    std::unique_ptr<Renderer> renderer;
    std::string error;
};
inline Gl& gl()
{
    static Gl g = [] {
        Gl out;
        auto ctx = GlContext::create(false, 16, 16, "sphmap-view test");
        if (!ctx) {
            out.error = ctx.message();
            return out;
        }
        out.context = std::move(ctx.value());
        auto r = Renderer::create();
        if (!r) {
            out.error = r.message();
            return out;
        }
        out.renderer = std::move(r.value());
        return out;
    }();
    return g;
}
/// The renderer, or a failed test saying why there is none (never a silent skip).
#define SPHVIEW_REQUIRE_GL()                                                      \
    ASSERT_TRUE(::sphview::test::gl().renderer) << ::sphview::test::gl().error;   \
    ::sphview::Renderer& R = *::sphview::test::gl().renderer

/// The corrected shaders and the background encode with the sRGB curve; this undoes it.
inline double decode(double v)
{
    v = std::max(v, 0.0);
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
/// The sRGB curve itself (what srgb_encode in shaders/common.glsl computes).
inline double encode(double v)
{
    v = std::max(v, 0.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}
/// The lecture shader set's mesh encodes with the slides' pow(c, 1/2.2); this undoes it.
inline double decodeLecture(double v) { return std::pow(std::max(v, 0.0), 2.2); }

/// A sphere map of an analytic environment, texel-averaged.
inline sphmap::Image analyticSphereMap(const sphmap::AnalyticEnvironment& env, int n, double kappa = 0.0)
{
    auto proj = sphmap::makeProjection(sphmap::Layout::Sphere, n, n);
    return sphmap::renderAnalytic(env, **proj, 3, kappa);
}

/// A smooth environment: a constant and a few broad lobes (sharpness 4 to 40), so a small
/// difference in where a reflection lands makes a small difference in colour.
inline sphmap::AnalyticEnvironment smoothEnvironment(uint32_t seed = 7) { return sphmap::AnalyticEnvironment::random(seed, 10, 4, 40); }

/// GL's bilinear fetch with clamp-to-edge at texture coordinate (s, t), t up, on an image whose
/// row 0 is the top (t = 1), as the renderer uploads it.
inline glm::dvec4 bilinearGl(const sphmap::Image& img, double s, double t)
{
    const double x = s * img.width - 0.5, yUp = t * img.height - 0.5;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(yUp));
    const double fx = x - x0, fy = yUp - y0;
    auto fetch = [&](int xi, int yi) {
        xi = std::clamp(xi, 0, img.width - 1);
        yi = std::clamp(yi, 0, img.height - 1);
        const float* p = img.at(xi, img.height - 1 - yi);
        glm::dvec4 v(p[0], img.channels > 1 ? p[1] : p[0], img.channels > 2 ? p[2] : p[0], img.channels == 4 ? p[3] : 1.0);
        return v;
    };
    return (1 - fy) * ((1 - fx) * fetch(x0, y0) + fx * fetch(x0 + 1, y0)) +
           fy * ((1 - fx) * fetch(x0, y0 + 1) + fx * fetch(x0 + 1, y0 + 1));
}

/// What the CPU rasteriser knows about one pixel.
struct Fragment {
    bool covered = false;
    double depth = 1e30;
    glm::dvec3 position{0.0};  ///< world
    glm::dvec3 normal{0.0};    ///< world, interpolated (not normalised)
};

/// Rasterises the mesh with the camera of `scene` (pixel centres at +0.5, perspective-correct
/// interpolation, as GL does); row 0 of the result is the top.
inline std::vector<Fragment> rasterize(const Mesh& mesh, const Scene& scene, int width, int height)
{
    std::vector<Fragment> frags(size_t(width) * size_t(height));
    const glm::dmat4 model(scene.model);
    const glm::dmat4 viewProj = glm::dmat4(scene.camera.projectionMatrix(double(width) / height)) *
                                glm::dmat4(scene.camera.viewMatrix());
    const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(glm::dmat3(model)));
    struct V { glm::dvec3 win; double invW; glm::dvec3 pos, nrm; };
    std::vector<V> verts(mesh.positions.size());
    for (size_t i = 0; i < verts.size(); ++i) {
        const glm::dvec4 world = model * glm::dvec4(glm::dvec3(mesh.positions[i]), 1.0);
        const glm::dvec4 clip = viewProj * world;
        const double invW = 1.0 / clip.w;
        verts[i] = {glm::dvec3((clip.x * invW + 1) * 0.5 * width, (clip.y * invW + 1) * 0.5 * height, clip.z * invW),
                    invW, glm::dvec3(world), normalMatrix * glm::dvec3(mesh.normals[i])};
    }
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const V& a = verts[mesh.indices[t]];
        const V& b = verts[mesh.indices[t + 1]];
        const V& c = verts[mesh.indices[t + 2]];
        if (a.invW <= 0 || b.invW <= 0 || c.invW <= 0) continue;
        const double area = (b.win.x - a.win.x) * (c.win.y - a.win.y) - (c.win.x - a.win.x) * (b.win.y - a.win.y);
        if (area == 0) continue;
        const int x0 = std::max(0, int(std::floor(std::min({a.win.x, b.win.x, c.win.x}))));
        const int x1 = std::min(width - 1, int(std::ceil(std::max({a.win.x, b.win.x, c.win.x}))));
        const int y0 = std::max(0, int(std::floor(std::min({a.win.y, b.win.y, c.win.y}))));
        const int y1 = std::min(height - 1, int(std::ceil(std::max({a.win.y, b.win.y, c.win.y}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const double px = x + 0.5, py = y + 0.5;
                double w0 = ((b.win.x - px) * (c.win.y - py) - (c.win.x - px) * (b.win.y - py)) / area;
                double w1 = ((c.win.x - px) * (a.win.y - py) - (a.win.x - px) * (c.win.y - py)) / area;
                double w2 = 1.0 - w0 - w1;
                if (w0 < 0 || w1 < 0 || w2 < 0) continue;
                const double z = w0 * a.win.z + w1 * b.win.z + w2 * c.win.z;
                Fragment& f = frags[size_t(height - 1 - y) * size_t(width) + size_t(x)];
                if (z >= f.depth || z < -1 || z > 1) continue;
                // Perspective-correct: weights over w, renormalised.
                const double p0 = w0 * a.invW, p1 = w1 * b.invW, p2 = w2 * c.invW, sum = p0 + p1 + p2;
                f.covered = true;
                f.depth = z;
                f.position = (p0 * a.pos + p1 * b.pos + p2 * c.pos) / sum;
                f.normal = (p0 * a.nrm + p1 * b.nrm + p2 * c.nrm) / sum;
            }
    }
    return frags;
}

/// Pixels whose 8 neighbours are covered and lie on the same surface (world positions closer
/// than `maxStep`): away from silhouettes and occlusion edges, where GPU and CPU may pick
/// different triangles.
inline std::vector<bool> interiorMask(const std::vector<Fragment>& f, int width, int height, double maxStep)
{
    std::vector<bool> mask(f.size(), false);
    for (int y = 1; y + 1 < height; ++y)
        for (int x = 1; x + 1 < width; ++x) {
            const Fragment& c = f[size_t(y) * width + x];
            if (!c.covered) continue;
            bool ok = true;
            for (int dy = -1; dy <= 1 && ok; ++dy)
                for (int dx = -1; dx <= 1 && ok; ++dx) {
                    const Fragment& n = f[size_t(y + dy) * width + (x + dx)];
                    ok = n.covered && glm::length(n.position - c.position) < maxStep;
                }
            mask[size_t(y) * width + x] = ok;
        }
    return mask;
}

/// The corrected shader's reflection direction for one fragment (world or eye space).
inline glm::dvec3 reflection(const Fragment& f, const Scene& scene)
{
    const glm::dmat4 view(scene.camera.viewMatrix());
    const glm::dmat4 inverseView = glm::inverse(view);
    glm::dvec3 n = glm::normalize(f.normal);
    glm::dvec3 e = scene.camera.projection == Projection::Orthographic ? -glm::dvec3(inverseView[2])
                                                                       : f.position - glm::dvec3(inverseView[3]);
    if (scene.space == MapSpace::Eye) {
        e = glm::dmat3(view) * e;
        n = glm::dmat3(view) * n;
    }
    e = glm::normalize(e);
    return e - 2.0 * glm::dot(e, n) * n;
}

/// The corrected shader in replace mode on the CPU: the library's sphere projection maps the
/// reflection, GL's bilinear fetch reads the map, the sRGB curve encodes. Returns linear values
/// (the encoding undone) with alpha 1 where covered, 0 elsewhere.
inline sphmap::Image cpuReplace(const Mesh& mesh, const Scene& scene, const sphmap::Image& map, int width, int height,
                                std::vector<Fragment>* fragsOut = nullptr)
{
    auto proj = sphmap::makeProjection(sphmap::Layout::Sphere, map.width, map.height);
    std::vector<Fragment> frags = rasterize(mesh, scene, width, height);
    sphmap::Image out(width, height, 4, 0.0f);
    for (size_t i = 0; i < frags.size(); ++i) {
        if (!frags[i].covered) continue;
        const auto pixel = (*proj)->dirToPixel(reflection(frags[i], scene));
        const double s = pixel->x / map.width, t = 1.0 - pixel->y / map.height;
        const glm::dvec4 v = bilinearGl(map, s, t);
        for (int c = 0; c < 3; ++c) out.pixels[i * 4 + size_t(c)] = float(v[c]);
        out.pixels[i * 4 + 3] = 1.0f;
    }
    if (fragsOut) *fragsOut = std::move(frags);
    return out;
}

/// A scratch folder for this test program's files.
inline std::string tmpDir()
{
    const std::string dir = std::string(SPHMAP_TEST_TMP);
    std::filesystem::create_directories(dir);
    return dir;
}

/// Writes a display-encoded frame as PNG into the scratch folder, for people to look at.
inline void savePreview(const sphmap::Image& img, const std::string& name)
{
    sphmap::Image rgb(img.width, img.height, 3);
    for (size_t i = 0; i < img.pixelCount(); ++i)
        for (int c = 0; c < 3; ++c) rgb.pixels[i * 3 + size_t(c)] = img.pixels[i * size_t(img.channels) + size_t(c)];
    sphmap::WriteOptions wo;
    wo.displayColorSpace = "linear";
    (void)sphmap::writeImage(tmpDir() + "/" + name, rgb, wo);
}

} // namespace sphview::test
