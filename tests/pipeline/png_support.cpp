// See png_support.hpp.
#include "png_support.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>

namespace talus::pipeline::testing {

std::optional<DecodedImage> decode_png(std::string_view bytes) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) return std::nullopt;
  image.format = PNG_FORMAT_RGB;
  DecodedImage decoded;
  decoded.width = static_cast<int>(image.width);
  decoded.height = static_cast<int>(image.height);
  decoded.rgb.resize(PNG_IMAGE_SIZE(image));
  png_color white{255, 255, 255};  // background for images with transparency
  if (!png_image_finish_read(&image, &white, decoded.rgb.data(), 0, nullptr)) {
    png_image_free(&image);
    return std::nullopt;
  }
  return decoded;
}

PixelStatistics pixel_statistics(const DecodedImage& image) {
  const std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  double sum = 0.0, sum_of_squares = 0.0;
  std::size_t non_white = 0;
  for (std::size_t pixel = 0; pixel < pixels; ++pixel) {
    const std::uint8_t* rgb = &image.rgb[3 * pixel];
    const double luminance = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
    sum += luminance;
    sum_of_squares += luminance * luminance;
    non_white += (rgb[0] < 245 || rgb[1] < 245 || rgb[2] < 245) ? 1 : 0;
  }
  PixelStatistics statistics;
  if (pixels == 0) return statistics;
  const double mean = sum / static_cast<double>(pixels);
  statistics.luminance_standard_deviation = std::sqrt(std::max(0.0, sum_of_squares / static_cast<double>(pixels) - mean * mean));
  statistics.non_white_fraction = static_cast<double>(non_white) / static_cast<double>(pixels);
  return statistics;
}

namespace {

int base64_value(char character) {
  if (character >= 'A' && character <= 'Z') return character - 'A';
  if (character >= 'a' && character <= 'z') return character - 'a' + 26;
  if (character >= '0' && character <= '9') return character - '0' + 52;
  if (character == '+') return 62;
  if (character == '/') return 63;
  return -1;
}

std::string base64_decode(std::string_view text) {
  std::string bytes;
  unsigned buffer = 0;
  int bits = 0;
  for (const char character : text) {
    const int value = base64_value(character);
    if (value < 0) continue;  // padding
    buffer = (buffer << 6) | static_cast<unsigned>(value);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes += static_cast<char>((buffer >> bits) & 0xFF);
    }
  }
  return bytes;
}

}  // namespace

std::vector<std::string> embedded_pngs(const std::string& html) {
  static const std::string prefix = "src=\"data:image/png;base64,";
  std::vector<std::string> images;
  for (std::size_t at = html.find(prefix); at != std::string::npos; at = html.find(prefix, at + 1)) {
    const std::size_t start = at + prefix.size();
    const std::size_t end = html.find('"', start);
    images.push_back(base64_decode(std::string_view(html).substr(start, end - start)));
  }
  return images;
}

}  // namespace talus::pipeline::testing
