#include "renderer.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "gl_api.h"
#include "sphview/embedded_shaders.h"

namespace sphview {

using namespace gl;
using sphmap::Image;
using sphmap::Result;
using sphmap::Status;

Result<std::vector<ShaderFile>> shaderFiles()
{
    std::vector<ShaderFile> files;
    const char* dir = std::getenv("SPHMAP_SHADER_DIR");
    if (dir && *dir) {
        for (const EmbeddedShader& e : kEmbeddedShaders) {
            const std::filesystem::path p = std::filesystem::path(dir) / std::string(e.name);
            std::ifstream in(p);
            if (!in) return Status::error("cannot read shader " + p.string() + " (SPHMAP_SHADER_DIR is set)");
            std::stringstream ss;
            ss << in.rdbuf();
            files.push_back({p.string(), ss.str()});
        }
    } else {
        for (const EmbeddedShader& e : kEmbeddedShaders)
            files.push_back({"shaders/" + std::string(e.name), std::string(e.source)});
    }
    return files;
}

namespace {

// "0:12(5): error: ..." (Mesa) or "0(12) : error ..." (NVIDIA): source-string number, line.
// Each file goes in as its own #line source number, so the number names the file.
std::string annotateLog(const std::string& log, const std::vector<const ShaderFile*>& parts)
{
    std::istringstream in(log);
    std::string line, out;
    while (std::getline(in, line)) {
        size_t i = 0;
        while (i < line.size() && std::isdigit(static_cast<unsigned char>(line[i]))) ++i;
        if (i > 0 && i < line.size() && (line[i] == ':' || line[i] == '(')) {
            const size_t source = std::stoul(line.substr(0, i));
            if (source < parts.size()) {
                size_t j = i + 1;
                while (j < line.size() && std::isdigit(static_cast<unsigned char>(line[j]))) ++j;
                const std::string lineNo = line.substr(i + 1, j - i - 1);
                size_t rest = j;
                if (rest < line.size() && line[rest] == ')') ++rest;  // NVIDIA "0(12)"
                line = parts[source]->name + ":" + lineNo + ":" + line.substr(rest);
            }
        }
        out += "  " + line + "\n";
    }
    return out;
}

Result<unsigned> compileShader(unsigned type, const std::vector<ShaderFile>& files, const std::vector<std::string>& names)
{
    std::vector<const ShaderFile*> parts;
    for (const std::string& n : names) {
        auto it = std::find_if(files.begin(), files.end(), [&](const ShaderFile& f) {
            return std::filesystem::path(f.name).filename() == n;
        });
        if (it == files.end()) return Status::error("shader file " + n + " is missing");
        parts.push_back(&*it);
    }
    std::string source = "#version 330 core\n";
    for (size_t i = 0; i < parts.size(); ++i)
        source += "#line 1 " + std::to_string(i) + "\n" + parts[i]->text + "\n";
    const unsigned shader = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    int ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        int length = 0;
        glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
        std::string log(size_t(std::max(length, 1)), '\0');
        glGetShaderInfoLog(shader, length, nullptr, log.data());
        glDeleteShader(shader);
        return Status::error("shader " + parts.back()->name + " does not compile:\n" + annotateLog(log.c_str(), parts));
    }
    return shader;
}

} // namespace

struct Renderer::Program {
    unsigned id = 0;
    std::map<std::string, int> locations;
    int loc(const std::string& name) const {
        auto it = locations.find(name);
        return it == locations.end() ? -1 : it->second;
    }
    int find(const std::string& name) {
        auto it = locations.find(name);
        if (it != locations.end()) return it->second;
        const int l = glGetUniformLocation(id, name.c_str());
        locations[name] = l;
        return l;
    }
};

namespace {

Result<std::unique_ptr<Renderer::Program>> makeProgram(const std::vector<ShaderFile>& files,
                                                       const std::vector<std::string>& vert,
                                                       const std::vector<std::string>& frag)
{
    auto vs = compileShader(GL_VERTEX_SHADER, files, vert);
    if (!vs) return vs.status();
    auto fs = compileShader(GL_FRAGMENT_SHADER, files, frag);
    if (!fs) {
        glDeleteShader(*vs);
        return fs.status();
    }
    auto program = std::make_unique<Renderer::Program>();
    program->id = glCreateProgram();
    glAttachShader(program->id, *vs);
    glAttachShader(program->id, *fs);
    glBindAttribLocation(program->id, 0, "in_Position");
    glBindAttribLocation(program->id, 1, "in_Normal");
    glBindAttribLocation(program->id, 2, "in_TexCoord");
    glBindFragDataLocation(program->id, 0, "color");
    glLinkProgram(program->id);
    glDeleteShader(*vs);
    glDeleteShader(*fs);
    int ok = 0;
    glGetProgramiv(program->id, GL_LINK_STATUS, &ok);
    if (!ok) {
        int length = 0;
        glGetProgramiv(program->id, GL_INFO_LOG_LENGTH, &length);
        std::string log(size_t(std::max(length, 1)), '\0');
        glGetProgramInfoLog(program->id, length, nullptr, log.data());
        glDeleteProgram(program->id);
        return Status::error("shaders " + vert.back() + " + " + frag.back() + " do not link:\n" + log.c_str());
    }
    return program;
}

} // namespace

Result<std::unique_ptr<Renderer>> Renderer::create()
{
    auto files = shaderFiles();
    if (!files) return files.status();
    std::unique_ptr<Renderer> r(new Renderer());
    const std::vector<std::string> shared = {"common.glsl", "spherical_mapping.glsl", "environment.glsl"};
    auto with = [&](const std::string& main) {
        std::vector<std::string> v = shared;
        v.push_back(main);
        return v;
    };
    auto lecture = makeProgram(*files, with("lecture.vert"), with("lecture.frag"));
    if (!lecture) return lecture.status();
    auto corrected = makeProgram(*files, with("corrected.vert"), with("corrected.frag"));
    if (!corrected) return corrected.status();
    auto background = makeProgram(*files, with("background.vert"), with("background.frag"));
    if (!background) return background.status();
    r->lecture_ = std::move(lecture.value());
    r->corrected_ = std::move(corrected.value());
    r->background_ = std::move(background.value());

    glGenVertexArrays(1, &r->vao_);
    glGenVertexArrays(1, &r->emptyVao_);
    glGenBuffers(1, &r->vbo_);
    glGenBuffers(1, &r->ebo_);
    for (Texture& t : r->slots_) glGenTextures(1, &t.id);
    return r;
}

Renderer::~Renderer()
{
    for (Program* p : {lecture_.get(), corrected_.get(), background_.get()})
        if (p) glDeleteProgram(p->id);
    for (Texture& t : slots_) glDeleteTextures(1, &t.id);
    glDeleteBuffers(1, &vbo_);
    glDeleteBuffers(1, &ebo_);
    glDeleteVertexArrays(1, &vao_);
    glDeleteVertexArrays(1, &emptyVao_);
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
    if (colorTex_) glDeleteTextures(1, &colorTex_);
    if (depthRb_) glDeleteRenderbuffers(1, &depthRb_);
}

void Renderer::setMesh(const Mesh& mesh)
{
    // Interleaved position, normal, texcoord: 8 floats per vertex.
    std::vector<float> data;
    data.reserve(mesh.positions.size() * 8);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const glm::vec3& p = mesh.positions[i];
        const glm::vec3 n = i < mesh.normals.size() ? mesh.normals[i] : glm::vec3(0, 0, 1);
        const glm::vec2 t = i < mesh.texcoords.size() ? mesh.texcoords[i] : glm::vec2(0);
        data.insert(data.end(), {p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y});
    }
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.indices.size() * sizeof(uint32_t)), mesh.indices.data(),
                 GL_STATIC_DRAW);
    const GLsizei stride = 8 * sizeof(float);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
    for (unsigned a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
    glBindVertexArray(0);
    indexCount_ = int(mesh.indices.size());
}

void Renderer::finish() const { glFinish(); }

float Renderer::maxAnisotropy() const
{
    if (maxAnisotropy_ < 0.0f) {
        maxAnisotropy_ = 0.0f;
        int count = 0;
        glGetIntegerv(GL_NUM_EXTENSIONS, &count);
        for (int i = 0; i < count; ++i) {
            const auto* name = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, unsigned(i)));
            const std::string ext = name ? name : "";
            if (ext == "GL_EXT_texture_filter_anisotropic" || ext == "GL_ARB_texture_filter_anisotropic") {
                float v = 0.0f;
                glGetFloatv(GL_MAX_TEXTURE_MAX_ANISOTROPY, &v);
                maxAnisotropy_ = v;
                break;
            }
        }
    }
    return maxAnisotropy_;
}

int Renderer::maxTextureSize() const
{
    int size = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &size);
    return size;
}

Status Renderer::upload(Texture& slot, const Image& image, int id, TextureFilter filter)
{
    if (slot.level == id && slot.filter == filter) return {};
    if (image.empty() || image.channels < 1 || image.channels > 4)
        return Status::error("the environment map is empty or has an unusable channel count");
    const int maxSize = maxTextureSize();
    if (image.width > maxSize || image.height > maxSize)
        return Status::error("the environment map (" + std::to_string(image.width) + "x" + std::to_string(image.height) +
                             ") exceeds the GL texture limit " + std::to_string(maxSize) + "; reduce it with --map-size");
    // RGBA, bottom row first: GL's texture row 0 is t = 0, the image's last row
    // (docs/design.md, layouts and texel centres: image row 0 is t = 1).
    std::vector<float> rgba(size_t(image.width) * size_t(image.height) * 4);
    for (int y = 0; y < image.height; ++y) {
        const int srcRow = image.height - 1 - y;
        for (int x = 0; x < image.width; ++x) {
            const float* s = image.at(x, srcRow);
            float* d = &rgba[(size_t(y) * size_t(image.width) + size_t(x)) * 4];
            if (image.channels >= 3) {
                d[0] = s[0], d[1] = s[1], d[2] = s[2];
            } else {
                d[0] = d[1] = d[2] = s[0];
            }
            d[3] = image.channels == 4 ? s[3] : image.channels == 2 ? s[1] : 1.0f;
        }
    }
    glBindTexture(GL_TEXTURE_2D, slot.id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, image.width, image.height, 0, GL_RGBA, GL_FLOAT, rgba.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    if (filter != TextureFilter::Linear) {
        glGenerateMipmap(GL_TEXTURE_2D);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        // A sphere map's footprint is anisotropic toward the rim (1/cos²(θ/2): 15:1 at 150°);
        // isotropic mip selection blurs it to streaks there. Anisotropic filtering where the
        // driver has it (core in 4.6, an extension everywhere else).
        if (filter == TextureFilter::Anisotropic && maxAnisotropy() > 1.0f)
            glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_ANISOTROPY, std::min(16.0f, maxAnisotropy()));
    } else {
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    }
    if (const unsigned err = glGetError(); err != GL_NO_ERROR)
        return Status::error("uploading the environment map failed (GL error " + std::to_string(err) + ")");
    slot.level = id;
    slot.filter = filter;
    ++uploads_;
    return {};
}

Status Renderer::setEnvironment(const Image& lower, int lowerId, const Image* upper, int upperId, float mix,
                                TextureFilter filter)
{
    // Keep a level where it already is when the pick moves by one (lower ↔ upper swap roles).
    if (Status s = upload(slots_[0], lower, lowerId, filter); !s) return s;
    levelMix_ = 0.0f;
    if (upper && mix > 0.0f) {
        if (Status s = upload(slots_[1], *upper, upperId, filter); !s) return s;
        levelMix_ = mix;
    }
    return {};
}

Status Renderer::ensureFramebuffer(int width, int height)
{
    if (fbo_ && width == fbWidth_ && height == fbHeight_) return {};
    if (!fbo_) {
        glGenFramebuffers(1, &fbo_);
        glGenTextures(1, &colorTex_);
        glGenRenderbuffers(1, &depthRb_);
    }
    glBindTexture(GL_TEXTURE_2D, colorTex_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, width, height, 0, GL_RGBA, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindRenderbuffer(GL_RENDERBUFFER, depthRb_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colorTex_, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depthRb_);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return Status::error("cannot make a " + std::to_string(width) + "x" + std::to_string(height) +
                             " float framebuffer (is the size within the GL limits?)");
    fbWidth_ = width;
    fbHeight_ = height;
    return {};
}

void Renderer::setCommonUniforms(const Program& pc, const Scene& scene, double aspect) const
{
    Program& p = const_cast<Program&>(pc);
    const glm::mat4 view = scene.camera.viewMatrix();
    const glm::mat4 proj = scene.camera.projectionMatrix(aspect);
    const glm::mat4 inverseView = glm::inverse(view);
    glUniformMatrix4fv(p.find("projectionMatrixBox"), 1, GL_FALSE, glm::value_ptr(proj));
    glUniformMatrix4fv(p.find("viewMatrixBox"), 1, GL_FALSE, glm::value_ptr(view));
    glUniformMatrix4fv(p.find("modelMatrixBox"), 1, GL_FALSE, glm::value_ptr(scene.model));
    glUniformMatrix4fv(p.find("inverseViewMatrix"), 1, GL_FALSE, glm::value_ptr(inverseView));
    const int numLights = std::min<int>(int(scene.lights.size()), 8);
    glUniform1i(p.find("numLights"), numLights);
    for (int i = 0; i < numLights; ++i) {
        const Light& l = scene.lights[size_t(i)];
        const std::string base = "allLights[" + std::to_string(i) + "].";
        glUniform4f(p.find(base + "position"), l.position.x, l.position.y, l.position.z, l.position.w);
        glUniform3f(p.find(base + "ambient"), l.ambient.x, l.ambient.y, l.ambient.z);
        glUniform3f(p.find(base + "diffuse"), l.diffuse.x, l.diffuse.y, l.diffuse.z);
        glUniform3f(p.find(base + "specular"), l.specular.x, l.specular.y, l.specular.z);
    }
    const Material& m = scene.material;
    glUniform3f(p.find("allMaterials[0].ambient"), m.ambient.x, m.ambient.y, m.ambient.z);
    glUniform3f(p.find("allMaterials[0].diffuse"), m.diffuse.x, m.diffuse.y, m.diffuse.z);
    glUniform3f(p.find("allMaterials[0].specular"), m.specular.x, m.specular.y, m.specular.z);
    glUniform1f(p.find("allMaterials[0].shininess"), m.shininess);
    glUniform1f(p.find("allMaterials[0].alpha"), m.alpha);
    glUniform1i(p.find("tex"), 0);
    glUniform1i(p.find("texNext"), 1);
    glUniform1f(p.find("levelMix"), levelMix_);
    glUniform1i(p.find("mapSpace"), scene.space == MapSpace::Eye ? 1 : 0);
    glUniform1i(p.find("texture_blend"), int(scene.blend));
    glUniform1i(p.find("orthographic"), scene.camera.projection == Projection::Orthographic ? 1 : 0);
    glUniform1f(p.find("aspect"), float(aspect));
    glUniform1f(p.find("backgroundTanHalfFov"), float(std::tan(scene.camera.fovYDeg * 3.14159265358979323846 / 360.0)));
}

Status Renderer::render(const Scene& scene, int width, int height)
{
    if (width < 1 || height < 1) return Status::error("the frame size must be at least 1x1");
    if (slots_[0].level < 0) return Status::error("no environment map was uploaded");
    if (Status s = ensureFramebuffer(width, height); !s) return s;
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width, height);
    glClearColor(scene.clearColor.x, scene.clearColor.y, scene.clearColor.z, scene.clearColor.w);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, slots_[0].id);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, levelMix_ > 0.0f ? slots_[1].id : slots_[0].id);
    const double aspect = double(width) / double(height);

    if (scene.background) {
        glDisable(GL_DEPTH_TEST);
        glUseProgram(background_->id);
        setCommonUniforms(*background_, scene, aspect);
        glBindVertexArray(emptyVao_);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    if (indexCount_ > 0) {
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        const Program& p = scene.shader == ShaderSet::Lecture ? *lecture_ : *corrected_;
        glUseProgram(p.id);
        setCommonUniforms(p, scene, aspect);
        glBindVertexArray(vao_);
        glDrawElements(GL_TRIANGLES, indexCount_, GL_UNSIGNED_INT, nullptr);
    }
    glBindVertexArray(0);
    glUseProgram(0);
    if (const unsigned err = glGetError(); err != GL_NO_ERROR)
        return Status::error("drawing failed (GL error " + std::to_string(err) + ")");
    return {};
}

Image Renderer::readPixels() const
{
    Image out(fbWidth_, fbHeight_, 4);
    if (!fbo_) return out;
    std::vector<float> raw(out.pixels.size());
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, fbWidth_, fbHeight_, GL_RGBA, GL_FLOAT, raw.data());
    // GL's row 0 is the bottom; the image's row 0 is the top.
    const size_t row = size_t(fbWidth_) * 4;
    for (int y = 0; y < fbHeight_; ++y)
        std::copy_n(&raw[size_t(fbHeight_ - 1 - y) * row], row, &out.pixels[size_t(y) * row]);
    // No NaN/Inf leaves the viewer (a driver could write them for degenerate input).
    for (float& v : out.pixels)
        if (!std::isfinite(v)) v = 0.0f;
    return out;
}

void Renderer::present(int framebufferWidth, int framebufferHeight) const
{
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, fbWidth_, fbHeight_, 0, 0, framebufferWidth, framebufferHeight, GL_COLOR_BUFFER_BIT,
                      GL_LINEAR);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

} // namespace sphview
