// PNG through libpng's simplified API (png_image), which reports errors in the struct rather
// than by longjmp, so no C++ frame is ever jumped over.

#include <png.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "funnelras/render.h"

namespace funnelras::render {

std::vector<std::uint8_t> EncodePng(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != static_cast<std::size_t>(image.width) *
                               static_cast<std::size_t>(image.height) * 4) {
    throw RenderError("PNG: the image has no pixels or the wrong number of them");
  }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGBA;
  // Speed over size: a snapshot is written once and read once.
  png.flags = PNG_IMAGE_FLAG_FAST;
  png_alloc_size_t size = 0;
  const png_int_32 stride = image.width * 4;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.rgba.data(), stride, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw RenderError("PNG: " + message);
  }
  std::vector<std::uint8_t> bytes(size);
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.rgba.data(), stride,
                                 nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw RenderError("PNG: " + message);
  }
  bytes.resize(size);
  return bytes;
}

void WritePng(const Image& image, const std::string& path) {
  const auto bytes = EncodePng(image);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw RenderError("cannot write " + path);
}

Image DecodePng(const std::vector<std::uint8_t>& bytes) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    const std::string message = png.message;
    png_image_free(&png);
    throw RenderError("PNG: " + message);
  }
  png.format = PNG_FORMAT_RGBA;
  Image image;
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  image.rgba.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, image.rgba.data(), 0, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw RenderError("PNG: " + message);
  }
  return image;
}

}  // namespace funnelras::render
