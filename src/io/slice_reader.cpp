// A part of a volume file: its header, or a run of z-slices. A slab along z
// is one contiguous run of the voxel stream, so a rank that renders one slab
// seeks to it (raw voxels) or inflates past what comes before (gzip, zlib) and
// keeps only its own slices: a volume larger than any one rank's memory can
// be rendered by several.
#include <zlib.h>

#include <itkMetaImageIO.h>
#include <itkNrrdImageIO.h>

#include <filesystem>
#include <fstream>

#include "io/checks.h"
#include "io/convert.h"
#include "io/data_location.h"
#include "io/itk_support.h"
#include "vol2/io.h"

namespace vol2 {

namespace {

// Where the voxels are and how they are laid out; `header` has no data.
struct VoxelStream {
  Volume header;
  io::FileType fileType = io::FileType::UInt8;
  bool bigEndian = false;
  io::DataLocation where;
};

std::string formatOf(const std::string& path) {
  std::string name = io::lowercase(std::filesystem::path(path).filename().string());
  if (io::endsWith(name, ".nrrd") || io::endsWith(name, ".nhdr")) return "nrrd";
  if (io::endsWith(name, ".mhd") || io::endsWith(name, ".mha")) return "meta";
  return {};
}

VoxelStream rawStream(const std::string& path, const RawLayout& layout) {
  VoxelStream s;
  io::requireFile(path);
  s.header.dims = layout.dims;
  s.header.type = layout.type;
  s.header.spacing = layout.spacing;
  s.fileType = layout.type == VoxelType::UInt8    ? io::FileType::UInt8
               : layout.type == VoxelType::Int16  ? io::FileType::Int16
               : layout.type == VoxelType::UInt16 ? io::FileType::UInt16
                                                  : io::FileType::Float32;
  s.bigEndian = layout.bigEndian;
  s.where.encoding = io::DataLocation::Encoding::Raw;
  s.where.file = path;
  s.where.offset = layout.headerBytes;
  return s;
}

VoxelStream itkStream(const std::string& path, const std::string& format) {
  io::ItkQuiet quiet;
  io::requireFile(path);
  itk::ImageIOBase::Pointer io;
  if (format == "nrrd") io = itk::NrrdImageIO::New().GetPointer();
  else io = itk::MetaImageIO::New().GetPointer();
  VoxelStream s;
  try {
    s.where = io::locateData(path, format);
    io->SetFileName(path);
    if (!io->CanReadFile(path.c_str())) throw InputError(path, "not a valid " + format + " file");
    io->ReadImageInformation();
    io::ItkImageInfo info = io::checkImageIO(path, io.GetPointer());
    io::checkDataFits(path, s.where, info.fileBytes, info.voxels);
    s.fileType = info.fileType;
    s.header.dims = info.dims;
    s.header.type = io::volumeTypeFor(info.fileType);
    s.bigEndian = io->GetByteOrder() == itk::IOByteOrderEnum::BigEndian;
    for (unsigned c = 0; c < 3; ++c) {
      s.header.spacing[c] = c < io->GetNumberOfDimensions() ? io->GetSpacing(c) : 1.0;
      s.header.origin[c] = c < io->GetNumberOfDimensions() ? io->GetOrigin(c) : 0.0;
      if (c < io->GetNumberOfDimensions()) {
        std::vector<double> axis = io->GetDirection(c);
        for (unsigned r = 0; r < 3 && r < axis.size(); ++r) s.header.direction[c][r] = axis[r];
      }
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, io::itkReason(e));
  }
  using E = io::DataLocation::Encoding;
  if (!(s.where.encoding == E::Raw || s.where.encoding == E::Deflate) || !s.where.exact)
    throw InputError(path, "a slab can be read alone only from raw or compressed voxels at a known offset");
  return s;
}

VoxelStream streamOf(const std::string& path, const ReadOptions& options) {
  if (options.raw) return rawStream(path, *options.raw);
  const std::string format = formatOf(path);
  if (format.empty())
    throw InputError(path, "a slab can be read alone only from raw, NRRD or MetaImage files");
  VoxelStream s = itkStream(path, format);
  s.header.source = path;
  io::checkPlacement(path, s.header);
  return s;
}

// `count` bytes of the voxel stream from byte `skip` on.
std::vector<unsigned char> readStream(const std::string& path, const io::DataLocation& where, std::uint64_t skip,
                                      std::uint64_t count) {
  std::vector<unsigned char> bytes(count);
  if (where.encoding == io::DataLocation::Encoding::Raw) {
    std::ifstream f(where.file, std::ios::binary);
    f.seekg(std::streamoff(where.offset + skip));
    if (!f || !f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(count)))
      throw InputError(path, "read error in the voxels of the slab");
    return bytes;
  }
  // compressed (gzip or zlib framing, told apart by inflate): inflate from the
  // start of the stream, keeping only the slab
  std::ifstream f(where.file, std::ios::binary);
  f.seekg(std::streamoff(where.offset));
  z_stream z{};
  if (!f || inflateInit2(&z, 15 + 32) != Z_OK) throw InputError(path, "cannot open the compressed voxels");
  std::vector<unsigned char> in(1 << 20), discard(1 << 20);
  std::uint64_t at = 0, got = 0;  // decompressed bytes passed, and kept
  int rc = Z_OK;
  while (got < count && rc != Z_STREAM_END) {
    if (z.avail_in == 0) {
      f.read(reinterpret_cast<char*>(in.data()), std::streamsize(in.size()));
      z.next_in = in.data();
      z.avail_in = unsigned(f.gcount());
      if (z.avail_in == 0) break;
    }
    const bool skipping = at < skip;
    unsigned char* out = skipping ? discard.data() : bytes.data() + got;
    const std::uint64_t room = skipping ? std::min<std::uint64_t>(discard.size(), skip - at) : count - got;
    z.next_out = out;
    z.avail_out = unsigned(std::min<std::uint64_t>(room, 1u << 30));
    const unsigned before = z.avail_out;
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) break;
    const std::uint64_t produced = before - z.avail_out;
    (skipping ? at : got) += produced;
  }
  inflateEnd(&z);
  if (got < count) throw InputError(path, "compressed voxels end before the slab does");
  return bytes;
}

}  // namespace

Volume readVolumeHeader(const std::string& path, const ReadOptions& options) {
  VoxelStream s = streamOf(path, options);
  s.header.whole = Volume::Whole{s.header.dims, 0, {0, 0}};
  return std::move(s.header);
}

Volume readVolumeSlices(const std::string& path, int zFirst, int zLast, const ReadOptions& options) {
  VoxelStream s = streamOf(path, options);
  const glm::ivec3 whole = s.header.dims;
  if (zFirst < 0 || zLast >= whole.z || zLast < zFirst)
    throw InputError(path, "slices " + std::to_string(zFirst) + ".." + std::to_string(zLast) + " outside 0.." +
                               std::to_string(whole.z - 1));
  const glm::ivec3 dims{whole.x, whole.y, zLast - zFirst + 1};
  const std::uint64_t slice = std::uint64_t(whole.x) * whole.y * io::fileTypeSize(s.fileType);
  const std::uint64_t count = io::checkDims(path, dims.x, dims.y, dims.z, io::fileTypeSize(s.fileType));
  std::vector<unsigned char> bytes = readStream(path, s.where, slice * std::uint64_t(zFirst), count);
  Volume v;
  v.source = path;
  io::fillVolume(v, dims, s.fileType, bytes.data(), s.bigEndian != io::hostIsBigEndian());
  v.spacing = s.header.spacing, v.direction = s.header.direction;
  v.origin = s.header.origin + s.header.direction[2] * (double(zFirst) * s.header.spacing.z);
  v.whole = Volume::Whole{whole, zFirst, v.storedRange()};
  return v;
}

}  // namespace vol2
