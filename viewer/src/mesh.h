#pragma once
// Triangle meshes for the viewer: OBJ files (tinyobjloader) and a few generated shapes.
#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "sphmap/status.h"

namespace sphview {

/// An indexed triangle mesh with one normal (and texture coordinate) per vertex.
struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec2> texcoords;
    std::vector<uint32_t> indices;  ///< three per triangle, counter-clockwise seen from outside
    bool normalsComputed = false;   ///< the file had none; they were computed here
};

/// Reads an OBJ file (all shapes merged). Normals are taken from the file, or computed
/// (area-weighted, smooth) when the file has none.
sphmap::Result<Mesh> loadObj(const std::string& path);

/// A UV sphere of radius 1 at the origin, with exact normals.
Mesh makeSphere(int slices = 128, int stacks = 64);
/// A torus about +y, tube radius `minor`, centre-line radius `major` (outer radius 1 by default).
Mesh makeTorus(float major = 0.7f, float minor = 0.3f, int slices = 128, int rings = 64);
/// A cube [−1, 1]³ with flat faces.
Mesh makeCube();
/// A square [−1, 1]² in the z = 0 plane facing +z.
Mesh makePlane();

/// "sphere", "torus", "cube", "plane", or the path of an OBJ file.
sphmap::Result<Mesh> makeMesh(const std::string& spec);

/// Replaces the normals with area-weighted smooth normals per position.
void computeNormals(Mesh& mesh);

/// The model matrix that centres the mesh (its bounding-box centre) and scales its bounding
/// sphere about that centre to radius 1.
glm::mat4 fitMatrix(const Mesh& mesh);

} // namespace sphview
