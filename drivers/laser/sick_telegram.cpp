#include "drivers/laser/sick_telegram.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "navigation/core/angle.hpp"

namespace bisnav::laser {
namespace {

class Fields {
 public:
  explicit Fields(std::string_view s) {
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && s[i] == ' ') ++i;
      const std::size_t j = s.find(' ', i);
      const std::size_t end = j == std::string_view::npos ? s.size() : j;
      if (end > i) tokens_.push_back(s.substr(i, end - i));
      i = end;
    }
  }
  bool done() const { return pos_ >= tokens_.size(); }
  std::size_t pos() const { return pos_; }

  Result<std::string_view> word(const char* what) {
    if (pos_ >= tokens_.size()) return fail(what, "missing (telegram truncated)");
    return tokens_[pos_++];
  }
  Result<std::uint32_t> hex(const char* what) {
    auto w = word(what);
    if (!w) return w.error();
    std::uint32_t v = 0;
    const auto* b = w->data();
    const auto r = std::from_chars(b, b + w->size(), v, 16);
    if (r.ec != std::errc() || r.ptr != b + w->size() || w->size() > 8) {
      pos_--;
      return fail(what, "'" + std::string(*w) + "' is not a hexadecimal number");
    }
    return v;
  }
  Error fail(const char* what, const std::string& msg) const {
    return makeError(ErrorCode::kParse, "SICK telegram field " + std::to_string(pos_ + 1) + " (" + what + "): " + msg);
  }

 private:
  std::vector<std::string_view> tokens_;
  std::size_t pos_ = 0;
};

float hexFloat(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

std::uint32_t floatBits(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof(b));
  return b;
}

}  // namespace

Result<LaserScan> parseScanTelegram(std::string_view body) {
  Fields in(body);
#define TRY(var, expr)            \
  auto var##_r = (expr);          \
  if (!var##_r) return var##_r.error(); \
  const auto var = *var##_r
  TRY(type, in.word("command type"));
  if (type != "sRA" && type != "sSN") return in.fail("command type", "'" + std::string(type) + "' is not sRA/sSN");
  TRY(name, in.word("command"));
  if (name != "LMDscandata") return in.fail("command", "'" + std::string(name) + "' is not LMDscandata");
  // version, device number, serial, status x2, telegram counter, scan counter, time since start-up,
  // time of transmission, inputs x2, outputs x2, reserved, scan frequency, measurement frequency.
  static const char* kHeader[] = {"version", "device number", "serial number", "device status 1", "device status 2",
                                  "telegram counter", "scan counter", "time since start-up", "time of transmission",
                                  "input status 1", "input status 2", "output status 1", "output status 2",
                                  "reserved", "scan frequency", "measurement frequency"};
  std::uint32_t header[16] = {};
  for (int i = 0; i < 16; ++i) {
    TRY(v, in.hex(kHeader[i]));
    header[i] = v;
  }
  TRY(encoders, in.hex("number of encoders"));
  if (encoders > 4) return in.fail("number of encoders", "more than 4");
  for (std::uint32_t e = 0; e < encoders; ++e) {
    TRY(pos, in.hex("encoder position"));
    TRY(speed, in.hex("encoder speed"));
    (void)pos;
    (void)speed;
  }
  TRY(channels, in.hex("number of 16-bit channels"));
  if (channels == 0 || channels > 5) return in.fail("number of 16-bit channels", "expected 1..5");
  LaserScan scan;
  bool have_dist = false;
  auto readChannel = [&](bool sixteen) -> Status {
    TRY(content, in.word("channel content"));
    TRY(scale_bits, in.hex("scale factor"));
    TRY(offset_bits, in.hex("scale offset"));
    TRY(start, in.hex("start angle"));
    TRY(step, in.hex("angular step"));
    TRY(count, in.hex("number of data"));
    if (count == 0 || count > 10000) return in.fail("number of data", std::to_string(count) + " is out of range [1, 10000]");
    const float scale = hexFloat(scale_bits), offset = hexFloat(offset_bits);
    if (!std::isfinite(scale) || scale <= 0.0f) return in.fail("scale factor", "must be a positive finite float");
    std::vector<float> values(count);
    for (std::uint32_t i = 0; i < count; ++i) {
      TRY(v, in.hex("data value"));
      values[i] = static_cast<float>(v);
    }
    const bool dist = content.substr(0, 4) == "DIST";
    const bool rssi = content.substr(0, 4) == "RSSI";
    if (dist && !have_dist) {
      have_dist = true;
      const double start_deg = static_cast<std::int32_t>(start) / 10000.0;
      scan.angle_min = rad(start_deg - 90.0);
      scan.angle_increment = rad(step / 10000.0);
      scan.ranges.resize(count);
      for (std::uint32_t i = 0; i < count; ++i) {
        const float mm = values[i] * scale + offset;
        scan.ranges[i] = values[i] == 0.0f ? std::numeric_limits<float>::quiet_NaN() : mm / 1000.0f;
      }
    } else if (rssi && have_dist) {
      if (count != scan.ranges.size()) return in.fail("number of data", "RSSI count differs from DIST count");
      const float full = sixteen ? 65535.0f : 255.0f;
      scan.intensities.resize(count);
      for (std::uint32_t i = 0; i < count; ++i) scan.intensities[i] = std::min(1.0f, values[i] * scale / full);
    }
    return okStatus();
  };
  for (std::uint32_t c = 0; c < channels; ++c) {
    if (auto s = readChannel(true); !s) return s.error();
  }
  if (!in.done()) {
    TRY(channels8, in.hex("number of 8-bit channels"));
    if (channels8 > 5) return in.fail("number of 8-bit channels", "expected 0..5");
    for (std::uint32_t c = 0; c < channels8; ++c) {
      if (auto s = readChannel(false); !s) return s.error();
    }
  }
  if (!have_dist) return makeError(ErrorCode::kParse, "SICK telegram: no DIST channel");
  scan.range_max = 50.0f;
  scan.scan_time = header[14] > 0 ? 1.0 / (header[14] / 100.0) : 0.0;  // scan frequency in 1/100 Hz
#undef TRY
  return scan;
}

std::string formatScanTelegram(const LaserScan& scan, unsigned scan_counter) {
  std::string s = "sSN LMDscandata 1 1 0 0 0 ";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%X %X 0 0 0 0 0 0 0 ", scan_counter & 0xffff, scan_counter & 0xffff);
  s += buf;
  const unsigned freq = scan.scan_time > 0 ? static_cast<unsigned>(std::lround(100.0 / scan.scan_time)) : 0;
  std::snprintf(buf, sizeof(buf), "%X 0 0 1 DIST1 %X 0 ", freq, floatBits(1.0f));
  s += buf;
  const auto start = static_cast<std::int32_t>(std::lround((deg(scan.angle_min) + 90.0) * 10000.0));
  const auto step = static_cast<unsigned>(std::lround(deg(scan.angle_increment) * 10000.0));
  std::snprintf(buf, sizeof(buf), "%X %X %zX", static_cast<std::uint32_t>(start), step, scan.ranges.size());
  s += buf;
  for (float r : scan.ranges) {
    const unsigned mm = std::isfinite(r) ? static_cast<unsigned>(std::lround(std::max(0.0f, r) * 1000.0f)) : 0u;
    std::snprintf(buf, sizeof(buf), " %X", std::min(mm, 0xffffu));
    s += buf;
  }
  if (!scan.intensities.empty()) {
    std::snprintf(buf, sizeof(buf), " 1 RSSI1 %X 0 %X %X %zX", floatBits(1.0f), static_cast<std::uint32_t>(start), step,
                  scan.intensities.size());
    s += buf;
    for (float v : scan.intensities) {
      std::snprintf(buf, sizeof(buf), " %X", static_cast<unsigned>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)));
      s += buf;
    }
  } else {
    s += " 0";
  }
  s += " 0 0 0 0 0";
  return s;
}

void TelegramFramer::feed(std::string_view bytes, std::vector<std::string>& out) {
  for (char c : bytes) {
    if (c == kStx) {
      if (inside_ && !buf_.empty()) ++dropped_;  // a new start before the end: the old one was cut
      buf_.clear();
      inside_ = true;
    } else if (c == kEtx) {
      if (inside_) out.push_back(buf_);
      buf_.clear();
      inside_ = false;
    } else if (inside_) {
      if (buf_.size() >= max_body_) {
        ++dropped_;
        buf_.clear();
        inside_ = false;
      } else {
        buf_.push_back(c);
      }
    }
  }
}

}  // namespace bisnav::laser
