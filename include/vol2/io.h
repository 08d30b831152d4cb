#pragma once
// Reading volumes from files and writing images. Every failure throws
// InputError naming the file and the reason.
#include <optional>
#include <string>

#include "vol2/error.h"
#include "vol2/geometry.h"
#include "vol2/image.h"
#include "vol2/volume.h"

namespace vol2 {

// A raw file has no header: its layout is stated by the caller.
struct RawLayout {
  glm::ivec3 dims{0, 0, 0};
  VoxelType type = VoxelType::UInt8;
  glm::dvec3 spacing{1, 1, 1};
  bool bigEndian = false;
  std::size_t headerBytes = 0;
};

struct ReadOptions {
  std::optional<RawLayout> raw;  // set: read the file as raw with this layout
};

// By extension: .nrrd .nhdr .nii .nii.gz .mhd .mha .vtk .vti .slc .raw, or a
// folder holding a DICOM series.
Volume readVolume(const std::string& path, const ReadOptions& options = {});

// Reading a part of a volume, for an MPI rank that renders one slab: the
// header alone (dims, type, placement; no voxels), and the z-slices
// [zFirst, zLast] placed where they are in the whole (Volume::whole set).
// For raw files, NRRD and MetaImage with raw or gzip-compressed voxels;
// other formats throw InputError saying so.
Volume readVolumeHeader(const std::string& path, const ReadOptions& options = {});
Volume readVolumeSlices(const std::string& path, int zFirst, int zLast, const ReadOptions& options = {});

// The file formats readVolume understands, for help text.
const char* supportedFormats();

// Reference geometry (see geometry.h). Meshes: OBJ, PLY or STL (by
// extension, read with Assimp), all of a file's meshes in one; triangles with
// a non-finite vertex are refused (InputError), degenerate ones (zero area)
// dropped, their count left in `dropped`. From memory, `name`'s extension
// picks the format (the viewer's uploads).
TriangleMesh readMesh(const std::string& path, std::size_t* dropped = nullptr);
TriangleMesh readMeshFromMemory(const std::string& bytes, const std::string& name,
                                std::size_t* dropped = nullptr);
// Lines: a text file of polylines, one point "x y z" per line, a blank line
// (or a line starting with #) between polylines.
LineSet readLines(const std::string& path);

void writePng(const Image& image, const std::string& path);
// The same PNG in memory (throws std::invalid_argument for an empty or
// inconsistent image).
std::string encodePng(const Image& image);

}  // namespace vol2
