// sphmap-view: an environment map on a mesh with the lecture's shaders or the corrected ones;
// interactive (GLFW window) or headless (--screenshot, under xvfb-run on a machine without a
// display).
#include <CLI/CLI.hpp>
#include <GLFW/glfw3.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cctype>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "context.h"
#include "environment.h"
#include "mesh.h"
#include "renderer.h"
#include "scene.h"
#include "sphmap/io.h"
#include "sphmap/projection.h"

namespace {

using namespace sphview;

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

struct UsageError : std::runtime_error { using std::runtime_error::runtime_error; };
struct RuntimeError : std::runtime_error { using std::runtime_error::runtime_error; };

const char* kKeys = R"(Keys (interactive window):
  mouse drag     orbit the camera            wheel      zoom
  1 2 3 4 5      blend: blend, modulate, decal, add, replace
  L              shader set: lecture <-> corrected
  E              map space: world <-> eye
  O              camera: perspective <-> orthographic
  B              background (the environment behind the mesh) on/off
  [ ]            glossy roughness down / up (with a chain of maps)
  P              screenshot to sphmap-view-N.png in the current folder
  R              reset the view         Q, Esc     quit)";

const char* kFooter = R"(Examples:
  sphmap-view probe.exr --mesh data/meshes/bunny.obj
  xvfb-run -a sphmap-view probe.exr --mesh sphere --blend replace --camera ortho --screenshot out.png
  sphmap blur probe.exr -o glossy_%d.exr --levels 6
  sphmap-view glossy_%d.exr --roughness 0.3 --mesh data/meshes/teapot.obj

Exit codes: 0 success, 1 runtime failure (unreadable map or mesh, no display or OpenGL 3.3,
shader error), 2 usage error (unknown option, bad value).)";

std::vector<double> parseNumbers(const std::string& text, const std::string& option)
{
    std::vector<double> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        size_t used = 0;
        double v = 0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        while (used < item.size() && item[used] == ' ') ++used;
        if (used == 0 || used != item.size() || !std::isfinite(v))
            throw UsageError(option + " '" + text + "': '" + item + "' is not a number");
        out.push_back(v);
    }
    return out;
}

std::vector<double> parseCount(const std::string& text, const std::string& option, size_t count, const std::string& shape)
{
    std::vector<double> v = parseNumbers(text, option);
    if (v.size() != count) throw UsageError(option + " '" + text + "': expected " + shape);
    return v;
}

template <class T>
T choice(std::optional<T> parsed, const std::string& value, const std::string& option, const std::string& allowed)
{
    if (!parsed) throw UsageError(option + " '" + value + "': not one of " + allowed);
    return *parsed;
}

struct Options {
    std::vector<std::string> maps;
    std::string mesh = "sphere";
    std::string blend = "modulate";
    std::string shader = "corrected";
    std::string space = "world";
    std::string camera = "persp";
    std::string view = "0,0";
    std::string rotate = "0,0,0";
    std::string color = "1,1,1";
    std::vector<std::string> lights;
    double distance = 3.0;
    double fov = 40.0;
    std::string size = "800x600";
    std::string screenshot;
    std::string levelRoughness;
    double roughness = 0.0;
    std::string from;
    int mapSize = 2048;
    std::string filter = "mipmap";
    bool background = false;
    bool quiet = false;
    int benchFrames = 0;
    std::string keys;
};

struct App {
    Options opt;
    Scene scene;
    Scene initialScene;
    int width = 800, height = 600;
    std::unique_ptr<GlossyChain> chain;
    double roughness = 0.0;
    std::unique_ptr<Renderer> renderer;
    bool dragging = false;
    double lastX = 0, lastY = 0;
    int screenshots = 0;
    bool dirty = true;

    void applyEnvironment()
    {
        const LevelPick pick = chain->pick(roughness);
        auto lower = chain->level(pick.lower);
        if (!lower) throw RuntimeError(lower.message());
        const sphmap::Image* upper = nullptr;
        if (pick.mix > 0.0f) {
            auto u = chain->level(pick.upper);
            if (!u) throw RuntimeError(u.message());
            upper = *u;
        }
        if (sphmap::Status s = renderer->setEnvironment(**lower, pick.lower, upper, pick.upper, pick.mix, scene.filter); !s)
            throw RuntimeError(s.message());
    }

    std::string describe() const
    {
        std::ostringstream os;
        os << "shader " << shaderSetName(scene.shader) << ", blend " << blendModeName(scene.blend) << ", space "
           << mapSpaceName(scene.space) << ", camera " << projectionName(scene.camera.projection);
        if (chain->levels() > 1) os << ", roughness " << roughness;
        return os.str();
    }
};

void writeScreenshot(const Renderer& renderer, const std::string& path)
{
    const sphmap::Image rgba = renderer.readPixels();
    sphmap::Image rgb(rgba.width, rgba.height, 3);
    for (size_t i = 0; i < rgba.pixelCount(); ++i)
        for (int c = 0; c < 3; ++c) rgb.pixels[i * 3 + size_t(c)] = rgba.pixels[i * 4 + size_t(c)];
    sphmap::WriteOptions wo;
    // The shaders already display-encode (sRGB, the curve 8-bit inputs are decoded with; the
    // lecture shader set's mesh the slides' gamma 2.2): write the values as they are.
    wo.displayColorSpace = "linear";
    if (sphmap::Status s = sphmap::writeImage(path, rgb, wo); !s)
        throw RuntimeError("cannot write the screenshot " + path + ": " + s.message());
}

App* appOf(GLFWwindow* w) { return static_cast<App*>(glfwGetWindowUserPointer(w)); }

void handleKey(GLFWwindow* w, App& app, int key)
{
    Scene& s = app.scene;
    switch (key) {
    case GLFW_KEY_1: s.blend = BlendMode::Blend; break;
    case GLFW_KEY_2: s.blend = BlendMode::Modulate; break;
    case GLFW_KEY_3: s.blend = BlendMode::Decal; break;
    case GLFW_KEY_4: s.blend = BlendMode::Add; break;
    case GLFW_KEY_5: s.blend = BlendMode::Replace; break;
    case GLFW_KEY_L: s.shader = s.shader == ShaderSet::Lecture ? ShaderSet::Corrected : ShaderSet::Lecture; break;
    case GLFW_KEY_E: s.space = s.space == MapSpace::World ? MapSpace::Eye : MapSpace::World; break;
    case GLFW_KEY_O:
        s.camera.projection = s.camera.projection == Projection::Perspective ? Projection::Orthographic : Projection::Perspective;
        break;
    case GLFW_KEY_B: s.background = !s.background; break;
    case GLFW_KEY_LEFT_BRACKET:
    case GLFW_KEY_RIGHT_BRACKET: {
        const int n = app.chain->levels();
        if (n < 2) break;
        // Half a level per press, so the interpolation between levels shows too.
        const double lo = app.chain->roughnessOf(0), hi = app.chain->roughnessOf(n - 1);
        const double step = 0.5 * (hi - lo) / double(n - 1);
        app.roughness = std::clamp(app.roughness + (key == GLFW_KEY_RIGHT_BRACKET ? step : -step), lo, hi);
        app.applyEnvironment();
        break;
    }
    case GLFW_KEY_P: {
        const std::string path = "sphmap-view-" + std::to_string(++app.screenshots) + ".png";
        writeScreenshot(*app.renderer, path);
        std::cout << "wrote " << path << " (" << app.describe() << ")\n";
        break;
    }
    case GLFW_KEY_R: s.camera = app.initialScene.camera; break;
    case GLFW_KEY_Q:
    case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(w, GLFW_TRUE); break;
    default: return;
    }
    app.dirty = true;
    glfwSetWindowTitle(w, ("sphmap-view: " + app.describe()).c_str());
}

void onKey(GLFWwindow* w, int key, int, int action, int)
{
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    // No exception may cross GLFW's C code: a failure (an unreadable glossy level, a screenshot
    // that cannot be written) is reported and the viewer goes on.
    try {
        handleKey(w, *appOf(w), key);
    } catch (const std::exception& e) {
        std::cerr << "sphmap-view: error: " << e.what() << std::endl;
    }
}

/// The GLFW key of a character of --keys (0 if none).
int keyOfChar(char c)
{
    if (c >= '1' && c <= '5') return GLFW_KEY_1 + (c - '1');
    switch (std::toupper(static_cast<unsigned char>(c))) {
    case 'L': return GLFW_KEY_L;
    case 'E': return GLFW_KEY_E;
    case 'O': return GLFW_KEY_O;
    case 'B': return GLFW_KEY_B;
    case 'P': return GLFW_KEY_P;
    case 'R': return GLFW_KEY_R;
    case 'Q': return GLFW_KEY_Q;
    case '[': return GLFW_KEY_LEFT_BRACKET;
    case ']': return GLFW_KEY_RIGHT_BRACKET;
    default: return 0;
    }
}

void onMouseButton(GLFWwindow* w, int button, int action, int)
{
    App& app = *appOf(w);
    if (button == GLFW_MOUSE_BUTTON_LEFT) {
        app.dragging = action == GLFW_PRESS;
        glfwGetCursorPos(w, &app.lastX, &app.lastY);
    }
}

void onCursor(GLFWwindow* w, double x, double y)
{
    App& app = *appOf(w);
    if (!app.dragging) return;
    app.scene.camera.yawDeg -= 0.3 * (x - app.lastX);
    app.scene.camera.pitchDeg = std::clamp(app.scene.camera.pitchDeg + 0.3 * (y - app.lastY), -89.0, 89.0);
    app.lastX = x;
    app.lastY = y;
    app.dirty = true;
}

void onScroll(GLFWwindow* w, double, double dy)
{
    App& app = *appOf(w);
    Camera& c = app.scene.camera;
    if (c.projection == Projection::Orthographic) {
        c.orthoZoom = std::clamp(c.orthoZoom * std::pow(1.1, dy), 0.1, 20.0);
    } else {
        c.distance = std::clamp(c.distance * std::pow(0.9, dy), 1.05, 50.0);
    }
    app.dirty = true;
}

int run(int argc, char** argv)
{
    App app;
    Options& o = app.opt;
    CLI::App cli{"sphmap-view: an environment map on a mesh, with the lecture's shaders or the corrected ones.\n"
                 "Latlong, cube and angular maps are converted to a sphere map on load.",
                 "sphmap-view"};
    cli.footer(std::string(kKeys) + "\n\n" + kFooter);
    cli.add_option("MAP", o.maps, "Environment map (sphere map, latlong, cube...; EXR, HDR, PNG, JPEG...). Several maps, "
                   "or a pattern glossy_%d.exr from `sphmap blur --levels`, make a glossy chain, sharp to rough")
        ->required();
    cli.add_option("--mesh", o.mesh, "OBJ file, or sphere | torus | cube | plane")->capture_default_str();
    cli.add_option("--blend", o.blend, "blend | modulate | decal | add | replace")->capture_default_str();
    cli.add_option("--shader", o.shader, "corrected | lecture (the slides' shaders as given)")->capture_default_str();
    cli.add_option("--space", o.space, "world (map axis +z of the world) | eye (GL_SPHERE_MAP: follows the camera)")
        ->capture_default_str();
    cli.add_option("--light", o.lights, "Directional light toward x,y,z or x,y,z,r,g,b (repeat); 'none' for no light");
    cli.add_option("--color", o.color, "Material colour r,g,b (linear)")->capture_default_str();
    cli.add_option("--camera", o.camera, "persp | ortho (ortho frames the unit bounding sphere)")->capture_default_str();
    cli.add_option("--view", o.view, "Camera yaw,pitch in degrees (0,0 = on +z looking at -z)")->capture_default_str();
    cli.add_option("--distance", o.distance, "Camera distance from the mesh centre (mesh radius 1)")->capture_default_str();
    cli.add_option("--fov", o.fov, "Perspective vertical field of view, degrees")->capture_default_str();
    cli.add_option("--rotate", o.rotate, "Mesh rotation yaw,pitch,roll in degrees")->capture_default_str();
    cli.add_option("--size", o.size, "Window / screenshot size WxH")->capture_default_str();
    cli.add_option("--screenshot", o.screenshot, "Render one frame without a visible window, write it (PNG...) and exit");
    cli.add_option("--level-roughness", o.levelRoughness, "Roughness of each level of a chain, r0,r1,... "
                   "(default: sphmap blur's schedule (l/(n-1))^2)");
    cli.add_option("--roughness", o.roughness, "Material roughness: picks or interpolates the chain's levels")
        ->capture_default_str();
    cli.add_option("--from", o.from, "Layout of MAP when its file does not say (" + sphmap::layoutNameList() + ")");
    cli.add_option("--map-size", o.mapSize, "Largest sphere-map side kept after loading (0 = no limit)")->capture_default_str();
    cli.add_option("--filter", o.filter, "Texture filter: mipmap (trilinear) | aniso (+ anisotropic) | linear (bilinear)")
        ->capture_default_str();
    cli.add_flag("--background", o.background, "Draw the environment behind the mesh");
    cli.add_flag("-q,--quiet", o.quiet, "No notes (errors and warnings still print)");
    cli.add_option("--keys", o.keys, "Interactive window: press these keys, one per frame (e.g. 2L5P), then quit "
                   "(demos, tests)");
    cli.add_option("--bench-frames", o.benchFrames, "With --screenshot: also time N more frames and print ms per frame")
        ->check(CLI::Range(0, 100000));
    try {
        cli.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return cli.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "sphmap-view: error: " << e.what() << "\nRun 'sphmap-view --help' for the options and keys.\n";
        return kExitUsage;
    }

    // ---- options → scene (usage errors first, before any file is read)
    Scene& s = app.scene;
    s.shader = choice(parseShaderSet(o.shader), o.shader, "--shader", "lecture, corrected");
    s.blend = choice(parseBlendMode(o.blend), o.blend, "--blend", "blend, modulate, decal, add, replace");
    s.space = choice(parseMapSpace(o.space), o.space, "--space", "world, eye");
    s.camera.projection = choice(parseProjection(o.camera), o.camera, "--camera", "persp, ortho");
    s.filter = choice(parseTextureFilter(o.filter), o.filter, "--filter", "mipmap, aniso, linear");
    const std::vector<double> view = parseCount(o.view, "--view", 2, "yaw,pitch in degrees");
    s.camera.yawDeg = view[0];
    s.camera.pitchDeg = view[1];
    if (std::abs(view[1]) > 89.0) throw UsageError("--view: pitch must lie within ±89 degrees");
    if (!(o.distance > 1.0) || o.distance > 1000.0)
        throw UsageError("--distance " + std::to_string(o.distance) + ": must be over 1 (the mesh radius) and at most 1000");
    s.camera.distance = o.distance;
    if (!(o.fov > 1.0 && o.fov < 170.0)) throw UsageError("--fov: must lie between 1 and 170 degrees");
    s.camera.fovYDeg = o.fov;
    s.background = o.background;
    {
        const auto x = o.size.find('x');
        std::vector<double> wh;
        if (x != std::string::npos) wh = {parseNumbers(o.size.substr(0, x), "--size").at(0),
                                          parseNumbers(o.size.substr(x + 1), "--size").at(0)};
        if (wh.size() != 2 || wh[0] < 1 || wh[1] < 1 || wh[0] > 8192 || wh[1] > 8192 || wh[0] != std::floor(wh[0]) ||
            wh[1] != std::floor(wh[1]))
            throw UsageError("--size '" + o.size + "': expected WxH, 1 to 8192 pixels each (e.g. 800x600)");
        app.width = int(wh[0]);
        app.height = int(wh[1]);
    }
    const std::vector<double> color = parseCount(o.color, "--color", 3, "r,g,b");
    const glm::vec3 c(color[0], color[1], color[2]);
    if (glm::any(glm::lessThan(c, glm::vec3(0.0f)))) throw UsageError("--color: values must not be negative");
    s.material.ambient = 0.25f * c;
    s.material.diffuse = 0.75f * c;
    if (!o.lights.empty()) {
        s.lights.clear();
        for (const std::string& text : o.lights) {
            if (text == "none") continue;
            std::vector<double> v = parseNumbers(text, "--light");
            if (v.size() != 3 && v.size() != 6) throw UsageError("--light '" + text + "': expected x,y,z or x,y,z,r,g,b");
            const glm::vec3 dir(v[0], v[1], v[2]);
            if (glm::length(dir) == 0.0f) throw UsageError("--light '" + text + "': the direction is zero");
            Light l;
            l.position = glm::vec4(glm::normalize(dir), 0.0f);
            const glm::vec3 rgb = v.size() == 6 ? glm::vec3(v[3], v[4], v[5]) : glm::vec3(1.0f);
            l.diffuse = l.specular = rgb;
            s.lights.push_back(l);
        }
        // The ambient term is shared out so that more lights do not brighten the shadows.
        for (Light& l : s.lights) l.ambient = l.diffuse / float(s.lights.size());
    }
    const std::vector<double> rot = parseCount(o.rotate, "--rotate", 3, "yaw,pitch,roll in degrees");
    sphview::LoadOptions lo;
    if (!o.from.empty()) {
        lo.layout = sphmap::parseLayout(o.from);
        if (!lo.layout) throw UsageError("--from '" + o.from + "': not one of " + sphmap::layoutNameList());
    }
    if (o.mapSize < 0 || (o.mapSize > 0 && o.mapSize < 16)) throw UsageError("--map-size: 0 (no limit) or at least 16");
    lo.maxSize = o.mapSize;
    lo.reporter.warn = [](const std::string& t) { std::cerr << "sphmap-view: warning: " << t << "\n"; };
    std::vector<std::string> levels;
    for (const std::string& m : o.maps) {
        std::vector<std::string> expanded = expandLevelPattern(m);
        if (expanded.empty()) throw RuntimeError("cannot open map (" + m + "): no file matches the pattern");
        levels.insert(levels.end(), expanded.begin(), expanded.end());
    }
    std::vector<double> levelRoughness;
    if (!o.levelRoughness.empty()) levelRoughness = parseNumbers(o.levelRoughness, "--level-roughness");
    if (!std::isfinite(o.roughness) || o.roughness < 0) throw UsageError("--roughness: must be 0 or more");

    // ---- files
    if (!o.screenshot.empty()) {
        const std::filesystem::path folder = std::filesystem::absolute(o.screenshot).parent_path();
        std::error_code ec;
        if (!std::filesystem::is_directory(folder, ec))
            throw RuntimeError("cannot write the screenshot " + o.screenshot + ": the folder " + folder.string() +
                               " does not exist");
    }
    auto chain = GlossyChain::create(levels, levelRoughness, lo);
    if (!chain) {
        if (chain.message().rfind("--level", 0) == 0) throw UsageError(chain.message());
        throw RuntimeError(chain.message());
    }
    app.chain = std::make_unique<GlossyChain>(std::move(chain.value()));
    app.roughness = o.roughness;
    // Read the levels the roughness needs before opening a window, so a bad file fails fast.
    {
        const LevelPick pick = app.chain->pick(app.roughness);
        for (int l : {pick.lower, pick.upper})
            if (auto r = app.chain->level(l); !r) throw RuntimeError(r.message());
    }
    auto mesh = makeMesh(o.mesh);
    if (!mesh) throw RuntimeError(mesh.message());
    if (mesh->normalsComputed && !o.quiet)
        std::cerr << "sphmap-view: note: " << o.mesh << " has no normals; computed smooth ones\n";
    const sphmap::Mat3 r = sphmap::rotationFromYawPitchRoll(rot[0], rot[1], rot[2]);
    s.model = glm::mat4(glm::mat3(r)) * fitMatrix(*mesh);
    app.initialScene = s;

    // ---- GL
    for (char ch : o.keys)
        if (!keyOfChar(ch)) throw UsageError(std::string("--keys: '") + ch + "' is not a key (1-5 L E O B [ ] P R Q)");
    const bool headless = !o.screenshot.empty();
    auto ctx = GlContext::create(!headless, app.width, app.height, "sphmap-view");
    if (!ctx) throw RuntimeError(ctx.message());
    auto renderer = Renderer::create();
    if (!renderer) throw RuntimeError(renderer.message());
    app.renderer = std::move(renderer.value());
    app.renderer->setMesh(*mesh);
    app.applyEnvironment();

    if (headless) {
        if (sphmap::Status st = app.renderer->render(s, app.width, app.height); !st) throw RuntimeError(st.message());
        writeScreenshot(*app.renderer, o.screenshot);
        if (o.benchFrames > 0) {
            app.renderer->finish();
            const auto t0 = std::chrono::steady_clock::now();
            for (int i = 0; i < o.benchFrames; ++i)
                if (sphmap::Status st = app.renderer->render(s, app.width, app.height); !st) throw RuntimeError(st.message());
            app.renderer->finish();
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            std::printf("sphmap-view: %d frames %dx%d, %zu triangles: %.2f ms per frame (%s)\n", o.benchFrames, app.width,
                        app.height, mesh->indices.size() / 3, ms / o.benchFrames, (*ctx)->rendererString().c_str());
        }
        if (!o.quiet)
            std::cout << "sphmap-view: wrote " << o.screenshot << " (" << app.width << "x" << app.height << ", "
                      << mesh->name << ", " << app.describe() << ")\n";
        return 0;
    }

    if (!o.quiet) std::cout << kKeys << std::endl;
    GLFWwindow* w = (*ctx)->window();
    glfwSetWindowUserPointer(w, &app);
    glfwSetKeyCallback(w, onKey);
    glfwSetMouseButtonCallback(w, onMouseButton);
    glfwSetCursorPosCallback(w, onCursor);
    glfwSetScrollCallback(w, onScroll);
    glfwSetWindowTitle(w, ("sphmap-view: " + app.describe()).c_str());
    size_t nextKey = 0;
    const bool scripted = !o.keys.empty();
    while (!glfwWindowShouldClose(w)) {
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(w, &fw, &fh);
        if (fw > 0 && fh > 0) {
            if (sphmap::Status st = app.renderer->render(app.scene, fw, fh); !st) throw RuntimeError(st.message());
            app.renderer->present(fw, fh);
            glfwSwapBuffers(w);
        }
        app.dirty = false;
        if (scripted) {
            glfwPollEvents();
            if (nextKey < o.keys.size()) {
                handleKey(w, app, keyOfChar(o.keys[nextKey++]));
            } else {
                glfwSetWindowShouldClose(w, GLFW_TRUE);
            }
        } else {
            glfwWaitEvents();
        }
    }
    return 0;
}

} // namespace

int main(int argc, char** argv)
{
    try {
        return run(argc, argv);
    } catch (const UsageError& e) {
        std::cerr << "sphmap-view: error: " << e.what() << "\n";
        return kExitUsage;
    } catch (const RuntimeError& e) {
        std::cerr << "sphmap-view: error: " << e.what() << "\n";
        return kExitFailure;
    } catch (const std::exception& e) {
        std::cerr << "sphmap-view: error: " << e.what() << "\n";
        return kExitFailure;
    }
}
