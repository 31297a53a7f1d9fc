#include "context.h"

#include <GLFW/glfw3.h>

#include <cstdlib>

#include "gl_api.h"

namespace sphview {

using sphmap::Result;
using sphmap::Status;

namespace {
std::string gLastGlfwError;
void onGlfwError(int code, const char* text)
{
    gLastGlfwError = std::string(text ? text : "unknown") + " (GLFW error " + std::to_string(code) + ")";
}
} // namespace

Result<std::unique_ptr<GlContext>> GlContext::create(bool visible, int width, int height, const std::string& title)
{
    glfwSetErrorCallback(onGlfwError);
    gLastGlfwError.clear();
    if (!glfwInit()) {
        const char* display = std::getenv("DISPLAY");
        std::string why = gLastGlfwError.empty() ? "GLFW could not start" : gLastGlfwError;
        if (!display || !*display) why = "no display: $DISPLAY is not set";
        return Status::error("cannot open a window: " + why +
                             "; for headless screenshots run under xvfb-run -a (Debian: apt-get install xvfb)");
    }
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES, 0);
    GLFWwindow* window = glfwCreateWindow(visible ? width : 16, visible ? height : 16, title.c_str(), nullptr, nullptr);
    if (!window) {
        const std::string why = gLastGlfwError.empty() ? "unknown reason" : gLastGlfwError;
        glfwTerminate();
        return Status::error("cannot create an OpenGL 3.3 core context: " + why +
                             "; the driver must offer OpenGL 3.3 (Mesa's llvmpipe does, e.g. under xvfb-run -a)");
    }
    glfwMakeContextCurrent(window);
    const std::string missing = gl::loadGl();
    if (!missing.empty()) {
        glfwDestroyWindow(window);
        glfwTerminate();
        return Status::error("the OpenGL driver lacks functions OpenGL 3.3 requires: " + missing);
    }
    std::unique_ptr<GlContext> ctx(new GlContext());
    ctx->window_ = window;
    glfwSwapInterval(visible ? 1 : 0);
    return ctx;
}

GlContext::~GlContext()
{
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

std::string GlContext::rendererString() const
{
    const auto* renderer = reinterpret_cast<const char*>(gl::glGetString(GL_RENDERER));
    const auto* version = reinterpret_cast<const char*>(gl::glGetString(GL_VERSION));
    return std::string(renderer ? renderer : "?") + " | " + (version ? version : "?");
}

} // namespace sphview
