#include "render/cores/dvr.h"

namespace vol2 {

VOL2_REGISTER_CORE(DvrCore, "dvr");

}  // namespace vol2
