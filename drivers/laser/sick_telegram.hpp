#pragma once
// SICK LMS1xx / TiM "CoLa A" scan telegrams (sRA/sSN LMDscandata), framed by STX (0x02) and ETX (0x03),
// fields separated by spaces, numbers in hexadecimal (the format of SICK's telegram listing, as read by
// the common ROS drivers). Pure functions: no I/O.
//
// parseScanTelegram accepts one telegram body (without STX/ETX) and returns a LaserScan with ranges in
// metres (DIST1 x scale factor / 1000) and, when an RSSI1 channel is present, intensities scaled to [0, 1]
// by the channel's 8- or 16-bit range. Angles: SICK's start angle counts from the scanner's -90 deg
// direction in 1/10000 deg; the LaserScan angle is (start - 90 deg), x forward, counter-clockwise.
// Errors name the field that is wrong (index and name), never crash on truncated or garbage input.
#include <string>
#include <string_view>
#include <vector>

#include "navigation/core/laser_scan.hpp"
#include "navigation/core/result.hpp"

namespace bisnav::laser {

inline constexpr char kStx = 0x02, kEtx = 0x03;

Result<LaserScan> parseScanTelegram(std::string_view body);
// The inverse, for the emulator and tests: DIST1 in mm (scale 1), RSSI1 8-bit when intensities exist.
std::string formatScanTelegram(const LaserScan& scan, unsigned scan_counter);

// Splits a byte stream into telegram bodies. Bytes outside STX..ETX are discarded; a body longer than
// max_body (no ETX in sight) is dropped and counted, so garbage can never grow the buffer without bound.
class TelegramFramer {
 public:
  explicit TelegramFramer(std::size_t max_body = 64 * 1024) : max_body_(max_body) {}
  void feed(std::string_view bytes, std::vector<std::string>& out);
  std::size_t dropped() const { return dropped_; }

 private:
  std::string buf_;
  bool inside_ = false;
  std::size_t max_body_;
  std::size_t dropped_ = 0;
};

}  // namespace bisnav::laser
