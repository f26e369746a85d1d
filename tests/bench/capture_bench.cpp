// The capture writer's disk side on 640 x 512 frames like an LWIR core's (a
// smooth 14-bit scene plus sensor noise) and like an 8-bit NIR camera's:
//  - PNG encoding at zlib level 6 (libpng's and OIIO's usual default) against
//    level 1 (WriterOptions::png_compression), both lossless;
//  - one frame pair written the plain way (io::write_image at the default level,
//    io::write_sidecar, no journal) against SequenceWriter::write (level 1, two
//    sidecars, a journal line, the manifest at its 1 s interval).
// Output goes under $TMPDIR: the figures are for the machine's temp file system.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "bench_support.hpp"
#include "bench_table.hpp"
#include "capture/sequence_writer.hpp"
#include "io/image_io.hpp"
#include "io/sidecar.hpp"

namespace {

namespace fs = std::filesystem;
const noctua::bench::TableColumns kColumns{"level6_ms", "level1_ms", "level6_over_level1"};

// A smooth scene (upsampled coarse random field) and per-pixel noise, fixed seed.
cv::Mat camera_frame(int cols, int rows, int bits, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat coarse(rows / 64 + 2, cols / 64 + 2, CV_32F);
  rng.fill(coarse, cv::RNG::UNIFORM, 0.3, 0.7);
  cv::Mat scene;
  cv::resize(coarse, scene, cv::Size(cols, rows), 0, 0, cv::INTER_CUBIC);
  const double full = double((1 << bits) - 1);
  cv::Mat noise(rows, cols, CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0, bits > 8 ? 12.0 : 2.0);  // DN: NETD-like noise at 14 bits
  cv::Mat out;
  cv::Mat(scene * full + noise).convertTo(out, bits > 8 ? CV_16U : CV_8U);
  return out;
}

void BM_EncodePng(benchmark::State& state) {
  const int bits = state.range(0);
  const cv::Mat img = camera_frame(640, 512, bits, 1);
  std::vector<unsigned char> buf6, buf1;
  noctua::bench::paired_medians(
      state, kColumns, [&] { noctua::io::encode_png(img, 6, buf6, "frame.png"); },
      [&] { noctua::io::encode_png(img, 1, buf1, "frame.png"); });
  state.counters["level6_kB"] = buf6.size() / 1024.0;
  state.counters["level1_kB"] = buf1.size() / 1024.0;
}

void BM_WriteFramePair(benchmark::State& state) {
  const int bits = state.range(0);
  const fs::path base = fs::temp_directory_path() / ("noctua-bench-capture-" + std::to_string(::getpid()));
  fs::remove_all(base);
  noctua::capture::FramePair pair;
  for (auto* f : {&pair.left, &pair.right}) {
    f->image = camera_frame(640, 512, bits, f == &pair.left ? 2 : 3);
    f->bit_depth = bits;
    f->pixel_format = bits > 8 ? "Mono14" : "Mono8";
  }
  {
    noctua::capture::SequenceWriter writer((base / "seq").string(), "main", nullptr, nullptr, {},
                                           noctua::capture::WriterMode::kNew);
    int plain = 0;
    noctua::bench::paired_medians(
        state, kColumns,
        [&] {
          const std::string id = std::to_string(plain++);
          for (const char* role : {"left", "right"}) {
            const std::string png = (base / "plain" / role / (id + ".png")).string();
            const auto& f = role[0] == 'l' ? pair.left : pair.right;
            noctua::io::write_image(png, f.image);
            noctua::io::write_sidecar(png, noctua::capture::frame_sidecar(f, role, "main"));
          }
        },
        [&] { writer.write(writer.next_id(), pair); });
    writer.close({});
  }
  fs::remove_all(base);
}

BENCHMARK(BM_EncodePng)->Arg(14)->Arg(8)->ArgNames({"bits"})->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteFramePair)->Arg(14)->Arg(8)->ArgNames({"bits"})->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return noctua::bench::run_with_table(argc, argv, kColumns, {}); }
