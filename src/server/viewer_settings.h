#pragma once
// Everything a viewer client can change: the view, what is rendered, how the
// frames of a view are scheduled, and the pipeline's shape.
#include <cstddef>
#include <memory>
#include <string>

#include "sampling/refinement.h"
#include "vol2/camera.h"
#include "vol2/pipeline.h"
#include "vol2/render_options.h"
#include "vol2/volume.h"

namespace vol2::server {

struct ViewerSettings {
  Camera camera;
  Camera home;  // the view a reset returns to
  RenderOptions options;
  InteractionSettings interaction;
  PipelineShape shape;
  bool overlay = false;    // the work-unit layout and load bars drawn into the frame (paper Plate 4)
  std::string tfPreset;    // the preset the transfer function came from; empty: edited or loaded
  // Geometry the page toggles and moves (the rest is in options.geometry):
  LineSet outline;           // the volume's box (volumeOutline), among options.geometry.lines when shown
  std::string cutColormap;   // the preset the cut plane's colour map came from
  // The volume whose isocontours the cut plane shows (--contours); none:
  // the rendered volume's own. They are a grid over the plane, sampled again
  // when the plane moves or the levels change (refreshContours).
  std::shared_ptr<const Volume> contourField;
};

// What a change touches, so that the render loop redoes only that.
enum Change : unsigned {
  ViewChange = 1,         // the camera: start the schedule over
  RenderChange = 2,       // mode, colours, lights, size, overlay: start over
  ScheduleChange = 4,     // refinement range, partial updating, adaptive sampling, kernel
  ShapeChange = 8,        // casters, compositors, balance: a new pipeline
};

// Limits on what a client may ask for.
struct ServerLimits {
  int minSize = 16, maxSize = 4096;
  int maxCasters = 64, maxCompositors = 16;
  int maxIsos = 8;
  bool reshape = true;  // clients may change casters and compositors
  // Uploaded meshes: bytes of one file, meshes held, triangles in all.
  std::size_t maxMeshBytes = std::size_t(64) << 20;
  int maxMeshes = 16;
  std::size_t maxTriangles = 2'000'000;

  // The largest client message read: an upload of maxMeshBytes in base64
  // and its JSON around it, and never less than 1 MiB for the settings.
  std::size_t maxMessageBytes() const { return (maxMeshBytes + 2) / 3 * 4 + (std::size_t(1) << 20); }
};

}  // namespace vol2::server
