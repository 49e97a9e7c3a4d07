#include "pipeline/image_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "pipeline/image_decode.h"
#include "pipeline/media.h"

namespace gestalt {
namespace {

constexpr std::array<const char*, 12> kImageExtensions = {".png", ".jpg",  ".jpeg", ".bmp",
                                                          ".tif", ".tiff", ".webp", ".pgm",
                                                          ".ppm", ".pnm",  ".pbm",  ".jpe"};

uint32_t BigEndian32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint32_t BigEndian16(const uint8_t* p) { return (uint32_t{p[0]} << 8) | p[1]; }

struct HeaderInfo {
  bool known = false;  // the header gave a size
  int64_t width = 0;
  int64_t height = 0;
};

Status CheckPng(const std::vector<uint8_t>& b, HeaderInfo& info) {
  // 8-byte signature, then the IHDR chunk: length(4) "IHDR"(4) width(4) height(4) ...
  if (b.size() < 33 || b[12] != 'I' || b[13] != 'H' || b[14] != 'D' || b[15] != 'R') {
    return DataLoss("truncated or corrupt PNG (no IHDR header)");
  }
  info = {true, BigEndian32(&b[16]), BigEndian32(&b[20])};
  return Status::Ok();
}

Status CheckJpeg(const std::vector<uint8_t>& b, HeaderInfo& info) {
  // Walk the marker segments up to the first start-of-scan, reading the frame size from the
  // SOFn segment. Entropy-coded data never contains FF D9 (FF is always stuffed), so the
  // image is complete only if an EOI marker follows the start of scan.
  std::size_t pos = 2;
  std::size_t scan = 0;
  while (pos + 4 <= b.size()) {
    if (b[pos] != 0xFF) return DataLoss("corrupt JPEG (bad marker)");
    const uint8_t marker = b[pos + 1];
    if (marker == 0xFF) {
      ++pos;
      continue;
    }
    const std::size_t len = BigEndian16(&b[pos + 2]);
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      if (pos + 9 > b.size()) break;
      info = {true, BigEndian16(&b[pos + 7]), BigEndian16(&b[pos + 5])};
    }
    if (marker == 0xDA) {
      scan = pos + 2 + len;
      break;
    }
    pos += 2 + len;
  }
  if (scan == 0 || scan > b.size()) return DataLoss("truncated JPEG (no image data)");
  if (!info.known) return DataLoss("corrupt JPEG (no frame header)");
  bool has_eoi = false;
  for (std::size_t i = b.size() - 1; i > scan; --i) {
    if (b[i - 1] == 0xFF && b[i] == 0xD9) {
      has_eoi = true;
      break;
    }
    // Trailing bytes after EOI are tolerated, but only a few kilobytes of them.
    if (b.size() - i > 4096) break;
  }
  if (!has_eoi) return DataLoss("truncated JPEG (no end-of-image marker)");
  return Status::Ok();
}

Status CheckBmp(const std::vector<uint8_t>& b, HeaderInfo& info) {
  if (b.size() < 26) return DataLoss("truncated BMP header");
  auto le32 = [&](std::size_t o) {
    return static_cast<int32_t>(uint32_t{b[o]} | (uint32_t{b[o + 1]} << 8) |
                                (uint32_t{b[o + 2]} << 16) | (uint32_t{b[o + 3]} << 24));
  };
  const int64_t w = le32(18);
  const int64_t h = le32(22);
  info = {true, w, h < 0 ? -h : h};
  return Status::Ok();
}

Status CheckSize(int64_t w, int64_t h, const ImageLimits& limits) {
  if (w <= 0 || h <= 0) {
    return InvalidArgument("image has zero size (" + std::to_string(w) + "x" + std::to_string(h) +
                           ")");
  }
  if (w > limits.max_side || h > limits.max_side || w * h > limits.max_pixels) {
    return Unsupported("image is " + std::to_string(w) + "x" + std::to_string(h) +
                       ", over the limit of " + std::to_string(limits.max_pixels) + " pixels / " +
                       std::to_string(limits.max_side) + " px per side");
  }
  return Status::Ok();
}

std::string LowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Extensions whose signature we check ourselves.
bool ClaimsSignedFormat(const std::filesystem::path& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".jpe" || ext == ".bmp";
}

// Every format but PNG and JPEG, through OpenCV's imgcodecs in the media module
// (pipeline/media.h), loaded on the first such image.
Status DecodeOther(const std::vector<uint8_t>& bytes, cv::Mat& image) {
  MediaApi* media = nullptr;
  if (Status s = LoadMedia(media); !s.ok()) return s;
  return media->Decode(bytes, image);
}

}  // namespace

bool HasImageExtension(const std::filesystem::path& path) {
  const std::string ext = LowerExtension(path);
  return std::find(kImageExtensions.begin(), kImageExtensions.end(), ext) != kImageExtensions.end();
}

Status ReadImageFile(const std::filesystem::path& path, const ImageLimits& limits,
                     std::vector<uint8_t>& bytes, cv::Mat& image) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) return NotFound("no such file");
  if (std::filesystem::is_directory(st)) return InvalidArgument("is a directory");
  // POSIX reads, not an ifstream: no heap allocation per file (a stream's steady state
  // allocates nothing; `bytes` is the caller's reused buffer).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return NotFound("cannot open file for reading");
  struct stat file_stat {};
  if (::fstat(fd, &file_stat) != 0 || file_stat.st_size <= 0) {
    ::close(fd);
    return DataLoss("file is empty");
  }
  bytes.resize(static_cast<std::size_t>(file_stat.st_size));
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (got != bytes.size()) return DataLoss("read error");

  HeaderInfo info;
  Status header;
  Status (*decode)(const std::vector<uint8_t>&, cv::Mat&) = DecodeOther;
  static constexpr uint8_t kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (bytes.size() >= 8 && std::equal(kPng, kPng + 8, bytes.begin())) {
    header = CheckPng(bytes, info);
    decode = DecodePng;
  } else if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
    header = CheckJpeg(bytes, info);
    decode = DecodeJpeg;
  } else if (bytes.size() >= 2 && bytes[0] == 'B' && bytes[1] == 'M') {
    header = CheckBmp(bytes, info);
  } else if (ClaimsSignedFormat(path)) {
    // A .png / .jpg / .bmp whose bytes are not that format (a text file, say) is rejected
    // without handing it to a decoder.
    return Unsupported("not an image: contents do not match the " + path.extension().string() +
                       " file signature");
  }
  if (!header.ok()) return header;
  if (info.known) {
    if (Status s = CheckSize(info.width, info.height, limits); !s.ok()) return s;
  }
  if (Status s = decode(bytes, image); !s.ok()) return s;
  return CheckSize(image.cols, image.rows, limits);
}

Status ToGray8(const cv::Mat& image, cv::Mat& gray) {
  cv::Mat eight;
  const cv::Mat* src = &image;
  switch (image.depth()) {
    case CV_8U:
      break;
    case CV_16U:
      image.convertTo(eight, CV_8U, 1.0 / 257.0);
      src = &eight;
      break;
    default:
      return Unsupported("unsupported pixel depth (only 8- and 16-bit integer images)");
  }
  switch (src->channels()) {
    case 1:
      if (src == &image) {
        src->copyTo(gray);
      } else {
        gray = eight;
      }
      return Status::Ok();
    case 2:
      cv::extractChannel(*src, gray, 0);  // grey + alpha
      return Status::Ok();
    case 3:
      cv::cvtColor(*src, gray, cv::COLOR_BGR2GRAY);
      return Status::Ok();
    case 4:
      cv::cvtColor(*src, gray, cv::COLOR_BGRA2GRAY);
      return Status::Ok();
    default:
      return Unsupported("unsupported channel count " + std::to_string(src->channels()));
  }
}

bool ChromaPlanes(const cv::Mat& image, std::array<cv::Mat, 2>& planes) {
  const int channels = image.channels();
  if (image.depth() != CV_8U || (channels != 3 && channels != 4)) return false;
  for (cv::Mat& p : planes) p.create(image.rows, image.cols, CV_8UC1);
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* src = image.ptr<uint8_t>(y);
    uint8_t* __restrict p0 = planes[0].ptr<uint8_t>(y);
    uint8_t* __restrict p1 = planes[1].ptr<uint8_t>(y);
    for (int x = 0; x < image.cols; ++x, src += channels) {
      const float b = src[0], g = src[1], r = src[2];
      const float scale = kChromaScale / (b + g + r + kChromaDarkOffset);
      const float c1 = 128.0f + (r - g) * scale;
      const float c2 = 128.0f + 0.5f * (r + g - 2 * b) * scale;
      p0[x] = static_cast<uint8_t>(std::clamp(c1 + 0.5f, 0.0f, 255.0f));
      p1[x] = static_cast<uint8_t>(std::clamp(c2 + 0.5f, 0.0f, 255.0f));
    }
  }
  return true;
}

void AreaScaler::Build(int in, int out, Axis& axis) {
  if (axis.in == in && axis.out == out) return;
  axis.in = in;
  axis.out = out;
  const double step = static_cast<double>(in) / out;  // input pixels per output pixel
  // Output k covers [k step, (k + 1) step): at most ceil(step) + 1 inputs.
  axis.taps = std::min(in, static_cast<int>(std::ceil(step)) + 1);
  const std::size_t taps = static_cast<std::size_t>(axis.taps);
  axis.first.assign(static_cast<std::size_t>(out), 0);
  axis.weight.assign(static_cast<std::size_t>(out) * taps, 0.0f);
  for (int k = 0; k < out; ++k) {
    const double a = k * step, b = std::min<double>(in, (k + 1) * step);
    // Kept inside the image: a window at the far end starts earlier, zeros in front.
    const int first = std::min(static_cast<int>(std::floor(a)), in - axis.taps);
    axis.first[static_cast<std::size_t>(k)] = first;
    float* w = axis.weight.data() + static_cast<std::size_t>(k) * taps;
    for (int i = 0; i < axis.taps; ++i) {
      const double covered = std::min<double>(first + i + 1, b) - std::max<double>(first + i, a);
      if (covered > 0) w[i] = static_cast<float>(covered / step);
    }
  }
}

Status AreaScaler::Scale(const cv::Mat& gray, cv::Size size, cv::Mat& out) {
  if (gray.type() != CV_8UC1 || gray.empty()) {
    return InvalidArgument("area scaling needs a non-empty 8-bit grey image");
  }
  if (size.width < 1 || size.height < 1 || size.width > gray.cols || size.height > gray.rows) {
    return InvalidArgument("area scaling only scales down: " + std::to_string(gray.cols) + "x" +
                           std::to_string(gray.rows) + " to " + std::to_string(size.width) + "x" +
                           std::to_string(size.height));
  }
  out.create(size, CV_8UC1);
  // Whole blocks (1920 x 1080 to 960 x 540): integer sums, rounded to nearest.
  if (gray.cols % size.width == 0 && gray.rows % size.height == 0) {
    const int bx = gray.cols / size.width, by = gray.rows / size.height;
    const uint32_t n = static_cast<uint32_t>(bx * by);
    if (bx == 2 && by == 2) {  // the common case, in a loop the compiler vectorises
      for (int k = 0; k < size.height; ++k) {
        const uint8_t* a = gray.ptr<uint8_t>(2 * k);
        const uint8_t* b = gray.ptr<uint8_t>(2 * k + 1);
        uint8_t* dst = out.ptr<uint8_t>(k);
        for (int x = 0; x < size.width; ++x) {
          const unsigned sum =
              static_cast<unsigned>(a[2 * x]) + a[2 * x + 1] + b[2 * x] + b[2 * x + 1];
          dst[x] = static_cast<uint8_t>((sum + 2) >> 2);
        }
      }
      return Status::Ok();
    }
    for (int k = 0; k < size.height; ++k) {
      uint8_t* dst = out.ptr<uint8_t>(k);
      for (int x = 0; x < size.width; ++x) {
        uint32_t sum = 0;
        for (int j = 0; j < by; ++j) {
          const uint8_t* p = gray.ptr<uint8_t>(k * by + j) + x * bx;
          for (int i = 0; i < bx; ++i) sum += p[i];
        }
        dst[x] = static_cast<uint8_t>((sum + n / 2) / n);
      }
    }
    return Status::Ok();
  }
  Build(gray.cols, size.width, x_);
  Build(gray.rows, size.height, y_);
  row_.resize(static_cast<std::size_t>(size.width));
  acc_.resize(static_cast<std::size_t>(size.width));
  const std::size_t taps = static_cast<std::size_t>(x_.taps);
  const auto along_x = [&](const uint8_t* src) {
    const float* w = x_.weight.data();
    for (std::size_t k = 0; k < row_.size(); ++k, w += taps) {
      const uint8_t* p = src + x_.first[k];
      float sum = 0;
      for (std::size_t i = 0; i < taps; ++i) sum += w[i] * static_cast<float>(p[i]);
      row_[k] = sum;
    }
  };
  // Consecutive output rows share at most their boundary input row: keep its pass along x.
  int row_of = -1;
  for (int k = 0; k < size.height; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    std::fill(acc_.begin(), acc_.end(), 0.0f);
    for (int i = 0; i < y_.taps; ++i) {
      const float w =
          y_.weight[kk * static_cast<std::size_t>(y_.taps) + static_cast<std::size_t>(i)];
      if (w == 0) continue;
      const int r = y_.first[kk] + i;
      if (r != row_of) {
        along_x(gray.ptr<uint8_t>(r));
        row_of = r;
      }
      for (std::size_t x = 0; x < acc_.size(); ++x) acc_[x] += w * row_[x];
    }
    uint8_t* dst = out.ptr<uint8_t>(k);
    for (std::size_t x = 0; x < acc_.size(); ++x) {
      dst[x] = static_cast<uint8_t>(std::clamp(std::lround(acc_[x]), 0L, 255L));
    }
  }
  return Status::Ok();
}

ImageView<const uint8_t> ViewOf(const cv::Mat& gray) {
  GESTALT_CHECK(gray.type() == CV_8UC1);
  return ImageView<const uint8_t>(gray.ptr<uint8_t>(), gray.cols, gray.rows,
                                  static_cast<std::ptrdiff_t>(gray.step1()));
}

}  // namespace gestalt
