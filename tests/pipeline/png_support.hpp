// PNG decoding for the report tests (libpng's simplified API): the plots
// embedded in the page and Chromium's screenshot are decoded and checked for
// their size and for not being blank.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace talus::pipeline::testing {

struct DecodedImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // 3 bytes per pixel, row-major
};

// The image, or nullopt when `bytes` is not a PNG libpng decodes.
std::optional<DecodedImage> decode_png(std::string_view bytes);

struct PixelStatistics {
  double luminance_standard_deviation = 0.0;  // of 0.299 R + 0.587 G + 0.114 B, 0..255
  double non_white_fraction = 0.0;            // pixels with any channel below 245
};
PixelStatistics pixel_statistics(const DecodedImage& image);

// The payloads of every src="data:image/png;base64,..." in `html`, decoded from base64.
std::vector<std::string> embedded_pngs(const std::string& html);

}  // namespace talus::pipeline::testing
