// The viewer's pictures against the library: the GLSL sphere map against the C++ projection,
// the mirror-sphere identity, GPU frames against a CPU rendering, the blend formulas, glossy
// levels. Runs on Mesa's llvmpipe under Xvfb (CTest wraps it in tests/headless_run.sh).
#include "viewer_test_util.h"

#include <numeric>

#include "environment.h"
#include "test_data.h"
#include "sphmap/metrics.h"

namespace sphview::test {
namespace {

using sphmap::Image;
using sphmap::Layout;

// A map whose texel holds its own texture coordinate (s, t): a bilinear fetch of it returns
// the (s, t) it was asked for, exactly (bilinear interpolation reproduces a linear function),
// so a frame of it shows where each pixel's direction landed in the map.
Image uvMap(int n)
{
    Image img(n, n, 4, 1.0f);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float* p = img.at(x, y);
            p[0] = (x + 0.5f) / n;
            p[1] = 1.0f - (y + 0.5f) / n;
            p[2] = 0.0f;
        }
    return img;
}

TEST(GlslTwin, SphereMapUvEqualsTheLibraryProjection)
{
    // The background pass maps each pixel's ray direction with the GLSL sphere_map_uv; with the
    // uv map as environment the frame is that (s, t). Six wide views cover the whole sphere,
    // the rim (directions near −z) included.
    SPHVIEW_REQUIRE_GL();
    const int n = 512, size = 256;
    const Image map = uvMap(n);
    ASSERT_TRUE(R.setEnvironment(map, 1001, nullptr, -1, 0.0f, TextureFilter::Linear));
    R.setMesh(Mesh{});
    auto proj = sphmap::makeProjection(Layout::Sphere, n, n);
    double maxErr = 0, sumErr = 0;
    size_t count = 0, nearRim = 0;
    const double views[6][2] = {{0, 0}, {180, 0}, {90, 0}, {-90, 0}, {0, 80}, {0, -80}};
    for (const auto& v : views) {
        Scene scene;
        scene.background = true;
        scene.camera.yawDeg = v[0];
        scene.camera.pitchDeg = v[1];
        scene.camera.fovYDeg = 120.0;
        ASSERT_TRUE(R.render(scene, size, size));
        const Image frame = R.readPixels();
        const glm::dmat3 worldFromEye(glm::inverse(glm::dmat4(scene.camera.viewMatrix())));
        const double tanHalf = std::tan(scene.camera.fovYDeg * M_PI / 360.0);
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                // The background shader's ray: NDC from the pixel centre (GL rows bottom-up).
                const double nx = (x + 0.5) / size * 2 - 1, ny = 1 - (y + 0.5) / size * 2;
                const glm::dvec3 dir = worldFromEye * glm::dvec3(nx * tanHalf, ny * tanHalf, -1.0);
                const sphmap::Vec2 p = *(*proj)->dirToPixel(dir);
                // Texels whose bilinear footprint reaches the clamped border do not return
                // their own (s, t): leave out the outermost texel ring.
                const double cx = p.x / n - 0.5, cy = p.y / n - 0.5;
                if (std::hypot(cx, cy) > 0.5 - 1.0 / n) continue;
                const float* g = frame.at(x, y);
                const double s = decode(g[0]), t = decode(g[1]);
                const double err = std::hypot(s * n - p.x, (1 - t) * n - p.y);  // texels
                maxErr = std::max(maxErr, err);
                sumErr += err;
                ++count;
                if (std::hypot(cx, cy) > 0.45) ++nearRim;
            }
    }
    std::printf("GLSL vs C++ sphere map over %zu directions (%zu near the rim): mean %.2e, max %.2e texels of %d\n",
                count, nearRim, sumErr / count, maxErr, n);
    EXPECT_GT(count, size_t(6 * size * size / 2));
    EXPECT_GT(nearRim, size_t(1000));
    // Float32 through the pipeline: (s, t) carries ~6e-8 relative error, ×512 texels, then the
    // sRGB encode/decode (pow in float, ~1e-6 relative); measured on llvmpipe: max 2.5e-4
    // texel. GPUs with 8-bit bilinear weights add up to 1/512 texel, so the bound is 0.01; a
    // mapping that differs (a flipped t, a half-texel shift, another formula) is off by 0.5
    // texel or more.
    EXPECT_LT(maxErr, 0.01);
}

TEST(MirrorSphere, CorrectedShaderReproducesTheMapLectureDoesNot)
{
    // A unit sphere, orthographic camera on +z framing it, replace, world space: the frame is an
    // orthographic photo of a mirror ball, which is what a sphere map is. So it must equal the
    // map, texel for texel, when the frame has the map's size.
    SPHVIEW_REQUIRE_GL();
    const int n = 256;
    const Image map = analyticSphereMap(sphmap::AnalyticEnvironment::random(11, 12, 10, 400), n);
    ASSERT_TRUE(R.setEnvironment(map, 2001, nullptr, -1, 0.0f, TextureFilter::Linear));
    R.setMesh(makeSphere(512, 256));
    Scene scene;
    scene.blend = BlendMode::Replace;
    scene.camera.projection = Projection::Orthographic;
    scene.filter = TextureFilter::Linear;
    scene.clearColor = glm::vec4(0.0f);

    struct Err { double relRmse, maxAbs; size_t texels; };
    auto measure = [&](ShaderSet set, const char* name) {
        scene.shader = set;
        EXPECT_TRUE(R.render(scene, n, n));
        const Image frame = R.readPixels();
        savePreview(frame, name);
        double num = 0, den = 0, maxAbs = 0;
        size_t texels = 0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const double dx = (x + 0.5) / n * 2 - 1, dy = (y + 0.5) / n * 2 - 1;
                // The thin band left out: ρ > 0.98 (θ > 157° from +z). There the tessellated
                // silhouette lies inside the true circle and the interpolated normals of its
                // flat facets turn the reflection fast (dθ/dρ → ∞ at the rim).
                if (std::hypot(dx, dy) > 0.98) continue;
                for (int c = 0; c < 3; ++c) {
                    const double v = frame.at(x, y)[c];
                    const double a = set == ShaderSet::Lecture ? decodeLecture(v) : decode(v), b = map.at(x, y)[c];
                    num += (a - b) * (a - b);
                    den += b * b;
                    maxAbs = std::max(maxAbs, std::abs(a - b));
                }
                ++texels;
            }
        return Err{std::sqrt(num / den), maxAbs, texels};
    };
    const Err corrected = measure(ShaderSet::Corrected, "mirror_sphere_corrected.png");
    const Err lecture = measure(ShaderSet::Lecture, "mirror_sphere_lecture.png");
    std::printf("mirror sphere (%dx%d, rho <= 0.98, %zu texels): corrected rel. RMSE %.2e max %.2e; "
                "lecture rel. RMSE %.2e max %.2e\n", n, n, corrected.texels, corrected.relRmse, corrected.maxAbs,
                lecture.relRmse, lecture.maxAbs);
    // Equal-area map, so a plain mean over texels is the solid-angle weighted one. The residual
    // is the 512×256 tessellation: the facets' interpolated normals are off by up to ~1e-4 rad
    // in the interior, growing toward the rim (measured: 1.5e-4 relative RMSE on llvmpipe).
    // 2e-3 leaves room for other GPUs and fails for any systematic error (a flip or a
    // half-texel shift moves a map with lobes of sharpness up to 400 by several %).
    EXPECT_LT(corrected.relRmse, 2e-3);
    // The lecture's view ray from the camera position (0, 0, 3) instead of the camera axis turns
    // reflections by up to ~2·atan(1/3) at the rim, and its per-vertex (s, t) is interpolated:
    // its frame is far from the map (measured ≈ 0.5 relative RMSE).
    EXPECT_GT(lecture.relRmse, 0.2);
    EXPECT_GT(lecture.relRmse, 20 * corrected.relRmse);
}

struct GpuCpuCase {
    const char* name;
    std::string mesh;
    Projection projection;
    double yaw, pitch;
    glm::dvec3 rotate;
    MapSpace space;
};

TEST(GpuVsCpu, FramesEqualTheLibraryProjection)
{
    SPHVIEW_REQUIRE_GL();
    const int n = 512, width = 320, height = 240;
    const Image map = analyticSphereMap(smoothEnvironment(), n);
    ASSERT_TRUE(R.setEnvironment(map, 3001, nullptr, -1, 0.0f, TextureFilter::Linear));
    const std::string bunny = dataFile("meshes/bunny.obj");
    const std::string teapot = dataFile("meshes/teapot.obj");
    const GpuCpuCase cases[] = {
        {"sphere_persp", "sphere", Projection::Perspective, 0, 0, {0, 0, 0}, MapSpace::World},
        {"torus_view", "torus", Projection::Perspective, 35, 25, {0, 0, 0}, MapSpace::World},
        {"bunny_rotated", bunny, Projection::Perspective, -40, 10, {30, 0, 10}, MapSpace::World},
        {"teapot_ortho", teapot, Projection::Orthographic, 120, -20, {0, 0, 0}, MapSpace::World},
        {"bunny_eye_space", bunny, Projection::Perspective, 60, 30, {0, 0, 0}, MapSpace::Eye},
    };
    for (const GpuCpuCase& c : cases) {
        auto mesh = makeMesh(c.mesh);
        ASSERT_TRUE(mesh) << mesh.message();
        R.setMesh(*mesh);
        Scene scene;
        scene.blend = BlendMode::Replace;
        scene.filter = TextureFilter::Linear;
        scene.space = c.space;
        scene.camera.projection = c.projection;
        scene.camera.yawDeg = c.yaw;
        scene.camera.pitchDeg = c.pitch;
        scene.clearColor = glm::vec4(0.0f);
        scene.model = glm::mat4(glm::mat3(sphmap::rotationFromYawPitchRoll(c.rotate.x, c.rotate.y, c.rotate.z))) *
                      fitMatrix(*mesh);
        ASSERT_TRUE(R.render(scene, width, height));
        const Image gpu = R.readPixels();
        std::vector<Fragment> frags;
        const Image cpu = cpuReplace(*mesh, scene, map, width, height, &frags);
        // Neighbours on one surface lie about a pixel's footprint apart (≈ 0.01 at distance 3,
        // fov 40°, 240 rows); an occlusion edge jumps by far more than 0.05.
        const std::vector<bool> mask = interiorMask(frags, width, height, 0.05);
        double num = 0, den = 0;
        std::vector<double> errs;
        size_t covered = 0;
        for (size_t i = 0; i < mask.size(); ++i) {
            covered += frags[i].covered;
            if (!mask[i]) continue;
            double e = 0;
            for (int ch = 0; ch < 3; ++ch) {
                const double a = decode(gpu.pixels[i * 4 + size_t(ch)]), b = cpu.pixels[i * 4 + size_t(ch)];
                num += (a - b) * (a - b);
                den += b * b;
                e = std::max(e, std::abs(a - b));
            }
            errs.push_back(e);
        }
        ASSERT_GT(errs.size(), covered / 2) << c.name << ": too few interior pixels to compare";
        std::sort(errs.begin(), errs.end());
        const double rel = std::sqrt(num / den), p99 = errs[size_t(0.99 * double(errs.size() - 1))];
        std::printf("GPU vs CPU %-16s %6zu px: rel. RMSE %.2e, p99 %.2e, max %.2e\n", c.name, errs.size(), rel, p99,
                    errs.back());
        savePreview(gpu, std::string("gpu_vs_cpu_") + c.name + ".png");
        // Float32 normals and positions on the GPU vs double here: the reflection differs by
        // ~1e-6 rad, i.e. ~1e-3 texel; the map's broad lobes (sharpness ≤ 40) change by < 1e-3
        // per texel (measured on llvmpipe: rel. RMSE ≤ 9e-6, p99 ≤ 1.3e-5). Bounds 2e-4 and
        // 1e-3 allow GPUs with coarser filtering; a wrong normal transform, view ray or
        // mapping moves whole reflections (errors of 1e-2 and more). The rare larger outliers
        // (max) are pixels whose reflection is near −z, where the map's rim is one direction.
        EXPECT_LT(rel, 2e-4) << c.name;
        EXPECT_LT(p99, 1e-3) << c.name;
    }
}

TEST(BlendModes, EachModeGivesItsFormula)
{
    // A plane facing an orthographic camera; one light with ambient only, so the lit colour is
    // the material's ambient K (alpha A) everywhere; a constant texture T (alpha Ta).
    SPHVIEW_REQUIRE_GL();
    const glm::dvec3 K(0.6, 0.3, 0.1), T(0.2, 0.5, 0.8);
    const double A = 0.7, Ta = 0.6;
    Image tex(16, 16, 4);
    for (size_t i = 0; i < tex.pixelCount(); ++i) {
        tex.pixels[i * 4 + 0] = float(T.x), tex.pixels[i * 4 + 1] = float(T.y);
        tex.pixels[i * 4 + 2] = float(T.z), tex.pixels[i * 4 + 3] = float(Ta);
    }
    ASSERT_TRUE(R.setEnvironment(tex, 4001, nullptr, -1, 0.0f, TextureFilter::Linear));
    R.setMesh(makePlane());
    Scene scene;
    scene.camera.projection = Projection::Orthographic;
    scene.filter = TextureFilter::Linear;
    Light light;
    light.ambient = glm::vec3(1.0f);
    light.diffuse = light.specular = glm::vec3(0.0f);
    scene.lights = {light};
    scene.material.ambient = glm::vec3(K);
    scene.material.alpha = float(A);

    // The corrected set encodes with the sRGB curve; the lecture set with the slides' 1/2.2.
    auto srgb = [](glm::dvec3 v) { return glm::dvec3(encode(v.x), encode(v.y), encode(v.z)); };
    const double g = 1.0 / 2.2;
    auto enc = [g](glm::dvec3 v) { return glm::dvec3(std::pow(v.x, g), std::pow(v.y, g), std::pow(v.z, g)); };
    const char* names[5] = {"blend", "modulate", "decal", "add", "replace"};
    for (int mode = 0; mode < 5; ++mode) {
        for (ShaderSet set : {ShaderSet::Corrected, ShaderSet::Lecture}) {
            scene.shader = set;
            scene.blend = BlendMode(mode);
            ASSERT_TRUE(R.render(scene, 32, 32));
            const Image frame = R.readPixels();
            glm::dvec4 want;
            if (set == ShaderSet::Corrected) {
                // Linear-light blending, one sRGB encoding at the end; decal by the texture's alpha.
                const glm::dvec3 c = mode == 0 ? 0.5 * K + 0.5 * T
                                   : mode == 1 ? K * T
                                   : mode == 2 ? glm::mix(K, T, Ta)
                                   : mode == 3 ? K + T
                                               : T;
                want = glm::dvec4(srgb(c), A);
            } else {
                // The slides: the lit colour is gamma-encoded per vertex, alpha included; the
                // texture holds encoded values; decal is (1 − colour.a)·colour + tex.
                const glm::dvec4 P(enc(K), std::pow(A, g)), X(enc(T), Ta);
                want = mode == 0 ? 0.5 * P + 0.5 * X
                     : mode == 1 ? P * X
                     : mode == 2 ? (1.0 - P.w) * P + X
                     : mode == 3 ? P + X
                                 : X;
            }
            for (int y : {3, 16, 28})
                for (int x : {3, 16, 28}) {
                    const float* p = frame.at(x, y);
                    for (int ch = 0; ch < 4; ++ch)
                        // Float32 arithmetic and the GPU's pow (exp2·log2, ~1e-6 relative):
                        // 1e-4 is 100× that and far below any formula's difference (> 0.02).
                        EXPECT_NEAR(p[ch], want[ch], 1e-4)
                            << shaderSetName(set) << " " << names[mode] << " channel " << ch << " at " << x << "," << y;
                }
        }
    }
}

TEST(Glossy, BunnyFrameChangesWithTheLevelAndOnlyUsedLevelsLoad)
{
    SPHVIEW_REQUIRE_GL();
    // A chain of three levels of one analytic environment: sharp, and vMF-blurred with
    // κ = 60 and κ = 8 (closed form), written as EXR like `sphmap blur --levels` writes them.
    const sphmap::AnalyticEnvironment env = sphmap::AnalyticEnvironment::random(5, 12, 20, 800);
    const std::string dir = tmpDir();
    std::vector<std::string> paths;
    const double kappas[3] = {0.0, 60.0, 8.0};
    for (int i = 0; i < 3; ++i) {
        paths.push_back(dir + "/glossy_" + std::to_string(i) + ".exr");
        sphmap::WriteOptions wo;
        wo.layout = Layout::Sphere;
        ASSERT_TRUE(sphmap::writeImage(paths.back(), analyticSphereMap(env, 256, kappas[i]), wo));
    }
    // The default schedule is sphmap blur's: α = (l/(n−1))², so 0, 0.25, 1 for three levels.
    auto byDefault = GlossyChain::create(paths, {}, {});
    ASSERT_TRUE(byDefault) << byDefault.message();
    EXPECT_DOUBLE_EQ(byDefault->roughnessOf(1), 0.25);
    EXPECT_EQ(byDefault->pick(0.25).lower, 1);
    EXPECT_FLOAT_EQ(byDefault->pick(0.625).mix, 0.5f);
    EXPECT_TRUE(byDefault->loadedLevels().empty()) << "nothing is read before it is needed";
    auto chain = GlossyChain::create(paths, {0.0, 0.5, 1.0}, {});
    ASSERT_TRUE(chain) << chain.message();
    auto mesh = loadObj(dataFile("meshes/bunny.obj"));
    ASSERT_TRUE(mesh) << mesh.message();
    R.setMesh(*mesh);
    Scene scene;
    scene.blend = BlendMode::Replace;
    scene.model = fitMatrix(*mesh);
    scene.clearColor = glm::vec4(0.0f);
    const int w = 200, h = 160;

    auto frameAt = [&](double roughness) {
        const LevelPick pick = chain->pick(roughness);
        auto lower = chain->level(pick.lower);
        EXPECT_TRUE(lower);
        const Image* upper = nullptr;
        if (pick.mix > 0) upper = *chain->level(pick.upper);
        EXPECT_TRUE(R.setEnvironment(**lower, 5000 + pick.lower, upper, 5000 + pick.upper, pick.mix, scene.filter));
        EXPECT_TRUE(R.render(scene, w, h));
        return R.readPixels();
    };
    // Statistics of the bunny's pixels (alpha 1 where drawn; the clear colour has alpha 0).
    struct Stats { size_t covered; double mean, stddev; };
    auto stats = [&](const Image& f) {
        double sum = 0, sum2 = 0;
        size_t covered = 0;
        for (size_t i = 0; i < f.pixelCount(); ++i) {
            if (f.pixels[i * 4 + 3] < 0.5f) continue;
            const double v = decode(f.pixels[i * 4 + 1]);
            sum += v, sum2 += v * v, ++covered;
        }
        const double mean = sum / std::max<size_t>(covered, 1);
        return Stats{covered, mean, std::sqrt(std::max(0.0, sum2 / std::max<size_t>(covered, 1) - mean * mean))};
    };

    const Image sharp = frameAt(0.25);  // between levels 0 and 1
    EXPECT_EQ(chain->loadedLevels(), (std::vector<int>{0, 1})) << "level 2 is not needed at roughness 0.25";
    const int uploadsBefore = R.uploads();
    const Image same = frameAt(0.25);
    EXPECT_EQ(R.uploads(), uploadsBefore) << "an unchanged pick must not upload again";
    const Image rough = frameAt(1.0);
    EXPECT_EQ(chain->loadedLevels(), (std::vector<int>{0, 1, 2}));
    const Image l0 = frameAt(0.0), l1 = frameAt(0.5);
    savePreview(l0, "glossy_bunny_level0.png");
    savePreview(rough, "glossy_bunny_level2.png");

    const Stats s0 = stats(l0), s2 = stats(rough);
    std::printf("bunny: %zu px; level 0 mean %.3f std %.3f; level 2 mean %.3f std %.3f\n", s0.covered, s0.mean,
                s0.stddev, s2.mean, s2.stddev);
    // Not blank: the bunny covers a good part of the frame and shows structure.
    EXPECT_GT(s0.covered, size_t(w * h / 10));
    EXPECT_GT(s0.stddev, 0.05);
    // The rough level is the sharp one convolved with a wide lobe: the same mean light (a
    // convolution keeps the flux, the bunny samples it unevenly: within 30 %) but less contrast.
    EXPECT_LT(s2.stddev, 0.7 * s0.stddev);
    EXPECT_NEAR(s2.mean, s0.mean, 0.3 * s0.mean);
    // Changes with the level: the mean absolute difference over the bunny.
    double diff = 0;
    for (size_t i = 0; i < l0.pixelCount(); ++i)
        if (l0.pixels[i * 4 + 3] > 0.5f) diff += std::abs(decode(l0.pixels[i * 4 + 1]) - decode(rough.pixels[i * 4 + 1]));
    diff /= double(s0.covered);
    EXPECT_GT(diff, 0.1 * s0.mean);
    // Roughness 0.25 is halfway between levels 0 and 1: the shader mixes the two textures in
    // linear light, so the frame is the mean of theirs (float32 and sRGB round trip: 1e-4).
    double maxMixErr = 0;
    for (size_t i = 0; i < sharp.pixelCount(); ++i) {
        if (sharp.pixels[i * 4 + 3] < 0.5f) continue;
        for (int c = 0; c < 3; ++c) {
            const double want = 0.5 * decode(l0.pixels[i * 4 + size_t(c)]) + 0.5 * decode(l1.pixels[i * 4 + size_t(c)]);
            maxMixErr = std::max(maxMixErr, std::abs(decode(sharp.pixels[i * 4 + size_t(c)]) - want) / std::max(want, 0.05));
        }
    }
    EXPECT_LT(maxMixErr, 1e-3);
    EXPECT_EQ(same.pixels, sharp.pixels);
}

TEST(Loading, LatlongIsConvertedToASphereMapOnLoad)
{
    // No GL: the loader's conversion against the sphere map rendered directly.
    const sphmap::AnalyticEnvironment env = smoothEnvironment(3);
    auto ll = sphmap::makeProjection(Layout::LatLong, 1024, 512);
    const std::string path = tmpDir() + "/analytic_latlong.exr";
    ASSERT_TRUE(sphmap::writeImage(path, sphmap::renderAnalytic(env, **ll, 3)));
    LoadOptions lo;
    lo.maxSize = 256;
    auto loaded = loadSphereMap(path, lo);
    ASSERT_TRUE(loaded) << loaded.message();
    ASSERT_EQ(loaded->width, 256);
    ASSERT_EQ(loaded->height, 256);
    const Image truth = analyticSphereMap(env, 256);
    auto sp = sphmap::makeProjection(Layout::Sphere, 256, 256);
    const sphmap::CompareResult r = sphmap::compareSameLayout(*loaded, truth, **sp);
    std::printf("latlong 1024x512 -> sphere 256 on load: rel. RMSE %.2e (front %.2e, rim %.2e)\n", r.all.relRmse,
                r.front.relRmse, r.rim.relRmse);
    // docs/design.md, error budgets: latlong → sphere map with the area filter ≈ 2.6e-3 for a
    // sharper environment; these broad lobes give less. 1 % fails for a wrong layout, flip or
    // rotation.
    EXPECT_LT(r.all.relRmse, 0.01);
}

} // namespace
} // namespace sphview::test
