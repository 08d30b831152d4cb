#pragma once
// PLY meshes (see ply_reader.cpp): vertices and triangles as in the file,
// before the checks every mesh reader shares (non-finite vertices,
// degenerate triangles).
#include <string>

#include "vol2/io.h"

namespace vol2::io {

TriangleMesh readPly(const std::string& bytes, const std::string& name);

}  // namespace vol2::io
