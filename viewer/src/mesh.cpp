#include "mesh.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>

#ifdef SPHMAP_TINYOBJ_HEADER_ONLY
#define TINYOBJLOADER_IMPLEMENTATION
#endif
#include <tiny_obj_loader.h>

namespace sphview {

using sphmap::Result;
using sphmap::Status;

namespace {
constexpr float kPi = 3.14159265358979323846f;
}

void computeNormals(Mesh& mesh)
{
    mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
        const uint32_t a = mesh.indices[i], b = mesh.indices[i + 1], c = mesh.indices[i + 2];
        // The cross product's length is twice the triangle's area: area weighting for free.
        const glm::vec3 n = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
        mesh.normals[a] += n;
        mesh.normals[b] += n;
        mesh.normals[c] += n;
    }
    for (glm::vec3& n : mesh.normals) {
        const float len = glm::length(n);
        n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    mesh.normalsComputed = true;
}

Result<Mesh> loadObj(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return Status::error("cannot open mesh (" + path + "): no such file");
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    const std::string baseDir = std::filesystem::path(path).parent_path().string();
    const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, path.c_str(),
                                     baseDir.empty() ? nullptr : baseDir.c_str(), true);
    if (!ok) return Status::error("cannot read mesh (" + path + "): " + (err.empty() ? "not an OBJ file" : err));

    Mesh mesh;
    mesh.name = std::filesystem::path(path).filename().string();
    // One output vertex per distinct (position, normal, texcoord) triple.
    std::map<std::tuple<int, int, int>, uint32_t> vertexOf;
    bool anyMissingNormal = false;
    for (const tinyobj::shape_t& shape : shapes) {
        for (const tinyobj::index_t& idx : shape.mesh.indices) {
            if (idx.vertex_index < 0 || size_t(3 * idx.vertex_index + 2) >= attrib.vertices.size())
                return Status::error("cannot read mesh (" + path + "): a face refers to a vertex that does not exist");
            const auto key = std::make_tuple(idx.vertex_index, idx.normal_index, idx.texcoord_index);
            auto [it, inserted] = vertexOf.try_emplace(key, uint32_t(mesh.positions.size()));
            if (inserted) {
                const float* v = &attrib.vertices[3 * size_t(idx.vertex_index)];
                mesh.positions.emplace_back(v[0], v[1], v[2]);
                if (idx.normal_index >= 0 && size_t(3 * idx.normal_index + 2) < attrib.normals.size()) {
                    const float* n = &attrib.normals[3 * size_t(idx.normal_index)];
                    mesh.normals.emplace_back(n[0], n[1], n[2]);
                } else {
                    mesh.normals.emplace_back(0.0f);
                    anyMissingNormal = true;
                }
                if (idx.texcoord_index >= 0 && size_t(2 * idx.texcoord_index + 1) < attrib.texcoords.size()) {
                    const float* t = &attrib.texcoords[2 * size_t(idx.texcoord_index)];
                    mesh.texcoords.emplace_back(t[0], t[1]);
                } else {
                    mesh.texcoords.emplace_back(0.0f);
                }
            }
            mesh.indices.push_back(it->second);
        }
    }
    if (mesh.indices.empty()) return Status::error("cannot read mesh (" + path + "): no triangles in the file");
    for (const glm::vec3& p : mesh.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            return Status::error("cannot read mesh (" + path + "): a vertex position is not a finite number");
    if (anyMissingNormal) {
        // Without normals in the file the (position, -1, texcoord) vertices are distinct only by
        // texcoord; weld by position so the computed normals are smooth across the mesh.
        std::map<std::tuple<float, float, float>, uint32_t> byPosition;
        std::vector<uint32_t> remap(mesh.positions.size());
        Mesh welded;
        welded.name = mesh.name;
        for (size_t i = 0; i < mesh.positions.size(); ++i) {
            const glm::vec3& p = mesh.positions[i];
            auto [it, inserted] = byPosition.try_emplace(std::make_tuple(p.x, p.y, p.z), uint32_t(welded.positions.size()));
            if (inserted) {
                welded.positions.push_back(p);
                welded.texcoords.push_back(mesh.texcoords[i]);
            }
            remap[i] = it->second;
        }
        for (uint32_t i : mesh.indices) welded.indices.push_back(remap[i]);
        mesh = std::move(welded);
        computeNormals(mesh);
    } else {
        for (glm::vec3& n : mesh.normals) {
            const float len = glm::length(n);
            n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
        }
    }
    return mesh;
}

Mesh makeSphere(int slices, int stacks)
{
    Mesh mesh;
    mesh.name = "sphere";
    for (int j = 0; j <= stacks; ++j) {
        const float theta = kPi * float(j) / float(stacks);  // from +y down to −y
        for (int i = 0; i <= slices; ++i) {
            const float phi = 2.0f * kPi * float(i) / float(slices);
            const glm::vec3 n(std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi));
            mesh.positions.push_back(n);
            mesh.normals.push_back(n);
            mesh.texcoords.emplace_back(float(i) / float(slices), 1.0f - float(j) / float(stacks));
        }
    }
    const int row = slices + 1;
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) {
            const uint32_t a = uint32_t(j * row + i), b = a + 1, c = a + uint32_t(row), d = c + 1;
            if (j != 0) mesh.indices.insert(mesh.indices.end(), {a, c, b});
            if (j != stacks - 1) mesh.indices.insert(mesh.indices.end(), {b, c, d});
        }
    return mesh;
}

Mesh makeTorus(float major, float minor, int slices, int rings)
{
    Mesh mesh;
    mesh.name = "torus";
    for (int j = 0; j <= rings; ++j) {
        const float v = 2.0f * kPi * float(j) / float(rings);
        for (int i = 0; i <= slices; ++i) {
            const float u = 2.0f * kPi * float(i) / float(slices);
            const glm::vec3 centre(major * std::sin(u), 0.0f, major * std::cos(u));
            const glm::vec3 n(std::cos(v) * std::sin(u), std::sin(v), std::cos(v) * std::cos(u));
            mesh.positions.push_back(centre + minor * n);
            mesh.normals.push_back(n);
            mesh.texcoords.emplace_back(float(i) / float(slices), float(j) / float(rings));
        }
    }
    const int row = slices + 1;
    for (int j = 0; j < rings; ++j)
        for (int i = 0; i < slices; ++i) {
            const uint32_t a = uint32_t(j * row + i), b = a + 1, c = a + uint32_t(row), d = c + 1;
            mesh.indices.insert(mesh.indices.end(), {a, b, c, b, d, c});
        }
    return mesh;
}

Mesh makeCube()
{
    Mesh mesh;
    mesh.name = "cube";
    const glm::vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::vec3& n : normals) {
        // Two axes spanning the face, with u × v = n so the face winds counter-clockwise.
        const glm::vec3 u = std::abs(n.y) > 0.5f ? glm::vec3(1, 0, 0) * n.y : glm::vec3(-n.z, 0, n.x);
        const glm::vec3 v = glm::cross(n, u);
        const uint32_t base = uint32_t(mesh.positions.size());
        const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (const auto& c : corners) {
            mesh.positions.push_back(n + c[0] * u + c[1] * v);
            mesh.normals.push_back(n);
            mesh.texcoords.emplace_back(0.5f * (c[0] + 1.0f), 0.5f * (c[1] + 1.0f));
        }
        mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
    return mesh;
}

Mesh makePlane()
{
    Mesh mesh;
    mesh.name = "plane";
    mesh.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    mesh.normals.assign(4, glm::vec3(0, 0, 1));
    mesh.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    mesh.indices = {0, 1, 2, 0, 2, 3};
    return mesh;
}

Result<Mesh> makeMesh(const std::string& spec)
{
    if (spec == "sphere") return makeSphere();
    if (spec == "torus") return makeTorus();
    if (spec == "cube") return makeCube();
    if (spec == "plane") return makePlane();
    return loadObj(spec);
}

glm::mat4 fitMatrix(const Mesh& mesh)
{
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : mesh.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const glm::vec3 centre = 0.5f * (lo + hi);
    float radius = 0.0f;
    for (const glm::vec3& p : mesh.positions) radius = std::max(radius, glm::length(p - centre));
    if (!(radius > 0.0f) || !std::isfinite(radius)) radius = 1.0f;
    return glm::scale(glm::mat4(1.0f), glm::vec3(1.0f / radius)) * glm::translate(glm::mat4(1.0f), -centre);
}

} // namespace sphview
