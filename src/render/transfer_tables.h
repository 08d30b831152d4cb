#pragma once
// What a frame reads of its transfer function: the function baked into a
// lookup table (opacity corrected for the step) and the macrocells that can
// contribute under it. Neither depends on the view, so a renderer keeps the
// last ones made (RenderField::transferTables): frames that only move the
// camera, as while dragging, reuse them. Marking the cells of a 512^3 volume
// (64^3 of them) costs more than casting a coarse frame.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "render/keep_last.h"
#include "vol2/render_options.h"

namespace vol2 {

// What the tables are made from (besides the renderer's field).
struct TransferKey {
  TransferFunction tf;
  double exponent = 1;  // step / opacity unit distance
  std::string mode;     // which core function judges the cells
  std::vector<IsoSurface> isos;
  bool operator==(const TransferKey&) const = default;
};

struct TransferTables {
  std::vector<glm::vec4> lut;       // premultiplied colour, opacity per step, per bin
  std::vector<glm::vec3> colorLut;  // colour alone (MIP)
  std::vector<int> opaqueBins;      // prefix count of bins with opacity > 0
  int opaqueFirst = 0, opaqueLast = -1;  // the first and last such bins (first > last: none)
  std::vector<std::uint8_t> cellActive;  // per macrocell: can a sample inside it contribute?
  // per macrocell: emptyDistance (0: active); empty unless the core leaps by it and skipCells
  std::vector<std::uint8_t> cellEmpty;
  // the box around the active cells, one voxel wider (index space); clips: it leaves out some cells
  // (or there is no active cell, anyActive false: nothing to sample)
  bool activeBoxClips = false, anyActive = true;
  // whether rays read the cells to pass over inactive ones (else the box
  // alone clips them): not where nearly all of the box is active
  bool skipCells = true;
  glm::vec3 activeLo{0}, activeHi{0};

  // any bin in [lo, hi] with an opacity above zero
  bool anyOpaque(int lo, int hi) const { return opaqueBins[hi + 1] - opaqueBins[lo] > 0; }
};

using TransferTablesCache = KeepLast<TransferKey, TransferTables>;

}  // namespace vol2
