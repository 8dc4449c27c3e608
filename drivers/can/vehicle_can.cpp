#include "drivers/can/vehicle_can.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace bisnav::can {
namespace {

std::int16_t toWire(double value, double scale) {
  const double v = std::round(value * scale);
  return static_cast<std::int16_t>(std::clamp(v, -32767.0, 32767.0));
}
void put16(std::uint8_t* p, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  p[0] = static_cast<std::uint8_t>(u & 0xff);
  p[1] = static_cast<std::uint8_t>(u >> 8);
}
std::int16_t get16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | (p[1] << 8)));
}

Result<Ok> expect(const can_frame& f, canid_t id, std::uint8_t dlc, const char* name) {
  if ((f.can_id & CAN_SFF_MASK) != id || (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG))) {
    return makeError(ErrorCode::kInvalidArgument, std::string(name) + ": unexpected CAN id");
  }
  if (f.can_dlc != dlc) {
    return makeError(ErrorCode::kInvalidArgument, std::string(name) + " frame 0x" + [&] {
      char b[8];
      std::snprintf(b, sizeof(b), "%03X", id);
      return std::string(b);
    }() + " has DLC " + std::to_string(f.can_dlc) + ", expected " + std::to_string(dlc));
  }
  return Ok{};
}
}  // namespace

can_frame encodeCommand(const Command& cmd, std::uint8_t seq, bool enable) {
  can_frame f{};
  f.can_id = kCommandId;
  f.can_dlc = 8;
  put16(f.data, toWire(cmd.v, 1000.0));
  put16(f.data + 2, toWire(cmd.phi, 1e4));
  f.data[4] = seq;
  f.data[5] = enable ? 1 : 0;
  f.data[6] = 0;
  std::uint8_t x = 0;
  for (int i = 0; i < 7; ++i) x ^= f.data[i];
  f.data[7] = x;
  return f;
}

Result<Command> decodeCommand(const can_frame& f) {
  if (auto ok = expect(f, kCommandId, 8, "COMMAND"); !ok) return ok.error();
  std::uint8_t x = 0;
  for (int i = 0; i < 7; ++i) x ^= f.data[i];
  if (x != f.data[7]) return makeError(ErrorCode::kCorrupt, "COMMAND frame: checksum mismatch");
  Command c;
  c.v = (f.data[5] & 1) ? get16(f.data) / 1000.0 : 0.0;
  c.phi = get16(f.data + 2) / 1e4;
  return c;
}

can_frame encodeWheels(const Wheels& w) {
  can_frame f{};
  f.can_id = kWheelsId;
  f.can_dlc = 8;
  put16(f.data, toWire(w.v_rear_left, 1000.0));
  put16(f.data + 2, toWire(w.v_rear_right, 1000.0));
  put16(f.data + 4, toWire(w.phi, 1e4));
  put16(f.data + 6, toWire(w.phi_rear, 1e4));
  return f;
}

Result<Wheels> decodeWheels(const can_frame& f) {
  if (auto ok = expect(f, kWheelsId, 8, "WHEELS"); !ok) return ok.error();
  return Wheels{get16(f.data) / 1000.0, get16(f.data + 2) / 1000.0, get16(f.data + 4) / 1e4, get16(f.data + 6) / 1e4};
}

can_frame encodeStatus(const DriveStatus& s) {
  can_frame f{};
  f.can_id = kStatusId;
  f.can_dlc = 2;
  f.data[0] = static_cast<std::uint8_t>((s.estop ? 1 : 0) | (s.fault ? 2 : 0));
  f.data[1] = s.seq;
  return f;
}

Result<DriveStatus> decodeStatus(const can_frame& f) {
  if (auto ok = expect(f, kStatusId, 2, "STATUS"); !ok) return ok.error();
  return DriveStatus{(f.data[0] & 1) != 0, (f.data[0] & 2) != 0, f.data[1]};
}

CanVehicle::CanVehicle(CanBus bus, const Clock& clock, CanVehicleOptions options)
    : bus_(std::move(bus)), clock_(clock), options_(options) {}

bool CanVehicle::send(const Command& cmd, double stamp) {
  (void)stamp;
  Command c = cmd;
  const bool valid = std::isfinite(c.v) && std::isfinite(c.phi);
  if (!valid) c = Command::stop();  // a broken invariant means the stop command
  c.v = std::clamp(c.v, -options_.v_abs_max, options_.v_abs_max);
  c.phi = std::clamp(c.phi, -options_.phi_abs_max, options_.phi_abs_max);
  const SendResult r = bus_.trySend(encodeCommand(c, seq_++, valid));
  if (r == SendResult::kQueueFull) ++queue_full_;
  return r == SendResult::kSent;
}

int CanVehicle::poll() {
  int accepted = 0;
  while (auto f = bus_.tryReceive()) {
    const canid_t id = f->can_id & CAN_SFF_MASK;
    const double now = clock_.now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (id == kWheelsId) {
      auto w = decodeWheels(*f);
      if (!w) {
        ++rejected_;
        last_rejection_ = w.error().message;
        continue;
      }
      feedback_.odometry.v_rear_left = w->v_rear_left;
      feedback_.odometry.v_rear_right = w->v_rear_right;
      feedback_.odometry.phi = w->phi;
      feedback_.odometry.stamp = now;
      feedback_.phi_rear = w->phi_rear;
      feedback_.stamp = now;
      wheels_stamp_ = now;
      ++accepted;
    } else if (id == kStatusId) {
      auto s = decodeStatus(*f);
      if (!s) {
        ++rejected_;
        last_rejection_ = s.error().message;
        continue;
      }
      feedback_.estop = s->estop;
      feedback_.fault = s->fault;
      status_stamp_ = now;
      ++accepted;
    }  // other ids on the bus are not ours: ignored
  }
  return accepted;
}

std::optional<VehicleFeedback> CanVehicle::latestFeedback() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (wheels_stamp_ < -1e299) return std::nullopt;
  return feedback_;
}

bool CanVehicle::fresh(double now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return now - wheels_stamp_ <= options_.wheels_timeout_s && now - status_stamp_ <= options_.status_timeout_s;
}

std::string CanVehicle::lastRejection() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_rejection_;
}

}  // namespace bisnav::can
