// The resampler (the paper's splat processors): assembles the compositors'
// bands into the sample grid and reconstructs the display-resolution image
// with the frame's kernel (reconstruction.h); depth takes the nearest sample.
// The frame's lines are drawn into the display image afterwards (paper Fig. 3).
#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "pipeline/early_mail.h"
#include "pipeline/messages.h"
#include "pipeline/nodes.h"
#include "pipeline/reconstruction.h"
#include "render/line_drawing.h"

namespace vol2 {

namespace {

using Clock = std::chrono::steady_clock;

class Resampler {
 public:
  Resampler(Transport& t, const NodeMap& map) : t_(t), map_(map) {}

  void run() {
    auto handler = [this](int, const msg::BandDone& b) { take(b); };
    for (;;) {
      Envelope e = t_.receive(NodeMap::kResampler);
      switch (msg::typeOf(e)) {
        case msg::Type::FrameBegin:
          begin(msg::open<msg::FrameBegin>(e).spec);
          early_.release(spec_.frame, handler);
          break;
        case msg::Type::BandDone: early_.deliver(spec_.frame, e.from, msg::open<msg::BandDone>(e), handler); break;
        case msg::Type::Shutdown: return;
        default: break;
      }
    }
  }

 private:
  void begin(const FrameSpec& spec) {
    spec_ = spec;
    grid_ = SampleGrid::of(spec);
    const int w = spec.options.width, h = spec.options.height;
    out_.frame = spec.frame, out_.width = w, out_.height = h;
    out_.rgba.resize(std::size_t(w) * h);  // the last frame's went to the front end: a new one
    out_.depth.resize(out_.rgba.size());
    // One sample per pixel and a kernel through its samples: the image is
    // the grid itself, and the bands go straight into it (the compositors'
    // bands cover every row, so nothing of the last frame is left).
    direct_ = !spec.bypassed(Stage::Resampler) && grid_.spacing == 1 && grid_.columns() == w &&
              grid_.rows() == h && isInterpolating(parseFilter(spec.filter));
    if (!direct_) {
      std::size_t n = std::size_t(grid_.columns()) * grid_.rows();
      rgba_.assign(n, glm::vec4(0));
      depth_.assign(n, std::numeric_limits<float>::infinity());
    }
    bandsMissing_ = map_.compositors;
    compositeSeconds_ = 0;
  }

  void take(const msg::BandDone& b) {
    if (b.frame != spec_.frame) return;
    const SampleRect& r = b.rect;
    if (!r.empty() && (!r.inside({0, 0, grid_.columns(), grid_.rows()}) || b.rgba.size() != std::size_t(r.count()) ||
                       b.depth.size() != b.rgba.size()))
      throw std::runtime_error("band outside the sample grid");
    std::vector<glm::vec4>& rgba = direct_ ? out_.rgba : rgba_;
    std::vector<float>& depth = direct_ ? out_.depth : depth_;
    const std::size_t row = r.empty() ? 0 : std::size_t(r.x1 - r.x0);
    for (int y = r.y0; y < r.y1 && row > 0; ++y) {  // row by row
      const std::size_t from = std::size_t(y - r.y0) * row, to = std::size_t(y) * grid_.columns() + r.x0;
      std::copy_n(b.rgba.begin() + from, row, rgba.begin() + to);
      std::copy_n(b.depth.begin() + from, row, depth.begin() + to);
    }
    compositeSeconds_ += b.seconds;
    if (--bandsMissing_ == 0) finish();
  }

  void finish() {
    auto t0 = Clock::now();
    const int w = spec_.options.width, h = spec_.options.height, sp = grid_.spacing;
    if (spec_.bypassed(Stage::Resampler)) {
      std::fill(out_.rgba.begin(), out_.rgba.end(), glm::vec4(0));
      std::fill(out_.depth.begin(), out_.depth.end(), 0.0f);
    } else {
      if (!direct_) reconstructImage(w, h, sp);
      drawLines(out_.rgba, out_.depth, w, h, spec_.camera, spec_.options.geometry.lines);
    }
    out_.compositeSeconds = compositeSeconds_;
    out_.resampleSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    msg::post(t_, NodeMap::kResampler, NodeMap::kFrontEnd, std::move(out_));
  }

  void reconstructImage(int w, int h, int sp) {
    const int cols = grid_.columns(), rows = grid_.rows();
    reconstruct(rgba_, cols, rows, sp, parseFilter(spec_.filter), out_.rgba, w, h);
    // the nearest sample's column of each pixel column, worked out once (a
    // division per pixel cost more than the copy)
    std::vector<int> nearestColumn(std::size_t(w), 0);
    for (int x = 0; x < w; ++x) nearestColumn[std::size_t(x)] = std::min((x + sp / 2) / sp, cols - 1);
    for (int y = 0; y < h; ++y) {
      const float* samples = &depth_[std::size_t(std::min((y + sp / 2) / sp, rows - 1)) * cols];
      float* pixels = &out_.depth[std::size_t(y) * w];
      for (int x = 0; x < w; ++x) pixels[x] = samples[nearestColumn[std::size_t(x)]];
    }
  }

  Transport& t_;
  NodeMap map_;
  FrameSpec spec_;
  SampleGrid grid_;
  std::vector<glm::vec4> rgba_;  // the sample grid (unless direct_)
  std::vector<float> depth_;
  bool direct_ = false;
  msg::FrameDone out_;  // the display image
  int bandsMissing_ = 0;
  double compositeSeconds_ = 0;
  EarlyMail<msg::BandDone> early_;  // bands of a frame not begun here yet
};

}  // namespace

void runResampler(Transport& t, const NodeMap& map) { Resampler(t, map).run(); }

}  // namespace vol2
