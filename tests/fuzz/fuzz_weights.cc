// libFuzzer target: arbitrary bytes as a weights file image. from_bytes must
// return an error or a valid file, never throw or crash; a valid file is
// described and every tensor's f32 conversion run.
#include <cstdint>
#include <sstream>
#include <vector>

#include "seamgen/weights.h"

using namespace seamgen::weights;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  for (int mode = 0; mode < 2; ++mode) {
    OpenOptions opt;
    opt.metadata_only = mode == 1;
    // The checksum would reject almost every mutation before the tables are
    // parsed; it is checked on the unmodified input by the first pass only.
    opt.verify_checksum = false;
    auto wf = WeightsFile::from_bytes(data, size, opt);
    if (!wf.ok()) {
      (void)wf.status().message();
      continue;
    }
    std::ostringstream out;
    describe(*wf, out);
    for (const auto& t : wf->tensors()) {
      (void)t.shape_string();
      const int64_t n = t.numel();
      if (t.data && n >= 0 && n <= (1 << 20)) {
        std::vector<float> buf(static_cast<size_t>(n));
        (void)to_f32(t, buf);
      }
    }
    for (const auto& e : wf->metadata().entries()) (void)wf->metadata().find(e.key);
  }
  (void)WeightsFile::from_bytes(data, size);  // with the checksum
  return 0;
}
