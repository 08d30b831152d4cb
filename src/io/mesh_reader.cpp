// Triangle meshes for reference geometry (R4): OBJ and STL read with Assimp
// (node transforms applied, polygons split into triangles), PLY with our own
// reader (Assimp's trusts a PLY file's counts: a truncated one crashes it).
// All of a file's meshes become one TriangleMesh (one colour, one opacity).
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "io/checks.h"
#include "io/ply_reader.h"
#include "vol2/io.h"

namespace vol2 {

namespace {

constexpr unsigned kSteps = aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_SortByPType;

std::string extensionOf(const std::string& name) {
  std::string ext = io::lowercase(std::filesystem::path(name).extension().string());
  return ext.empty() ? ext : ext.substr(1);
}

void requireKnownFormat(const std::string& name) {
  const std::string ext = extensionOf(name);
  if (ext != "obj" && ext != "ply" && ext != "stl")
    throw InputError(name, "not a mesh file this reads (known: .obj, .ply, .stl)");
}

// A triangle of (numerically) zero area draws nothing and only costs ray
// setup: dropped.
bool degenerate(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  glm::vec3 e1 = b - a, e2 = c - a;
  float scale = std::max(glm::dot(e1, e1), glm::dot(e2, e2));
  float area2 = glm::length(glm::cross(e1, e2));
  return !(area2 > 1e-6f * scale);
}

// What every reader's mesh goes through: finite vertices, no degenerate triangles.
TriangleMesh checked(TriangleMesh in, std::size_t* dropped) {
  for (std::size_t v = 0; v < in.vertices.size(); ++v) {
    const glm::vec3& p = in.vertices[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError(in.name, "vertex " + std::to_string(v) + " is not a finite number");
  }
  std::size_t kept = 0;
  for (const glm::uvec3& t : in.triangles)
    if (!degenerate(in.vertices[t.x], in.vertices[t.y], in.vertices[t.z])) in.triangles[kept++] = t;
  const std::size_t skipped = in.triangles.size() - kept;
  in.triangles.resize(kept);
  if (dropped) *dropped = skipped;
  if (in.triangles.empty())
    throw InputError(in.name, skipped ? "all " + std::to_string(skipped) + " triangles are degenerate"
                                      : "holds no triangles");
  return in;
}

TriangleMesh fromScene(const aiScene* scene, const std::string& name) {
  TriangleMesh out;
  out.name = name;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const auto base = std::uint32_t(out.vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      out.vertices.push_back({p.x, p.y, p.z});
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      glm::uvec3 t(face.mIndices[0], face.mIndices[1], face.mIndices[2]);
      if (t.x >= mesh->mNumVertices || t.y >= mesh->mNumVertices || t.z >= mesh->mNumVertices)
        throw InputError(name, "face " + std::to_string(f) + " names a vertex it does not have");
      out.triangles.push_back(t + base);
    }
  }
  return out;
}

std::string failure(const Assimp::Importer& importer) {
  std::string why = importer.GetErrorString();
  if (why.empty()) return "cannot be read as a mesh";
  why.erase(std::remove(why.begin(), why.end(), '\n'), why.end());
  // Assimp names a file read from memory by a placeholder: the caller names it
  for (std::size_t at; (at = why.find(" for $$$___magic___$$$")) != std::string::npos;)
    why.erase(at, why.find_first_of(" ,", at + 5) == std::string::npos ? std::string::npos
                                                                        : why.find_first_of(" ,", at + 5) - at);
  while (!why.empty() && (why.back() == '.' || why.back() == ' ')) why.pop_back();
  return "cannot be read as a mesh: " + why;
}

}  // namespace

TriangleMesh readMeshFromMemory(const std::string& bytes, const std::string& name, std::size_t* dropped) {
  requireKnownFormat(name);
  if (bytes.size() > (std::size_t(4) << 30)) throw InputError(name, "mesh larger than 4 GiB");
  if (bytes.empty()) throw InputError(name, "is empty");
  if (extensionOf(name) == "ply") return checked(io::readPly(bytes, name), dropped);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), kSteps,
                                                     extensionOf(name).c_str());
  if (!scene) throw InputError(name, failure(importer));
  return checked(fromScene(scene, name), dropped);
}

TriangleMesh readMesh(const std::string& path, std::size_t* dropped) {
  requireKnownFormat(path);
  io::requireFile(path);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw InputError(path, "cannot be read");
  return readMeshFromMemory(bytes, path, dropped);
}

}  // namespace vol2
