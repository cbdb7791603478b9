#pragma once
// The actuator bridge: lifecycle (after ros2_control), one MotionSupervisor for the limits and the
// watchdogs, one ControllerBus + SerialLink per controller. tick() runs on the bridge's own timer:
// service the links (reconnect with back-off, read replies), limit, encode, write. Frames and
// e-stops may arrive from other threads; every public call is serialised by one mutex.
#include <functional>
#include <memory>
#include <mutex>

#include "nadine/realtime/pi_mutex.h"
#include <string>
#include <vector>

#include "nadine/actuator/controller_bus.h"
#include "nadine/actuator/motion_supervisor.h"
#include "nadine/actuator/bridge_config.h"
#include "nadine/actuator/serial_port.h"
#include "nadine/common/clock.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/result.h"

namespace nadine::actuator {

// control/actuator_state
struct JointState {
  std::string name;
  double target = 0.0;     // normalised target after clamping
  double commanded = 0.0;  // normalised limited command sent
  double measured = 0.0;   // normalised read-back, NaN when the controller reports none
  bool limited = false;
};

struct ActuatorState {
  Nanos stamp = 0;
  std::vector<JointState> joints;
  std::vector<std::string> faults;
  LifecycleState lifecycle = LifecycleState::kUnconfigured;
  MotionMode mode = MotionMode::kOff;
};

struct BusStats {
  std::string controller;
  bool connected = false;
  std::uint64_t bytes_written = 0;
  std::uint64_t writes = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t reconnects = 0;
  std::uint64_t bytes_read = 0;
  std::uint64_t requests_answered = 0;  // requests whose answers all arrived
  std::uint64_t timeouts = 0;           // requests that got no complete answer after every attempt
  std::uint64_t resends = 0;            // attempts after the first
  Nanos waiting_ns = 0;                 // time spent waiting for answers (the clock's time)
  Nanos longest_tick_wait_ns = 0;       // the longest wait of one tick
};

using LinkFactory = std::function<std::unique_ptr<SerialLink>(const ControllerConfig&)>;
// Termios ports on each controller's `port` path.
LinkFactory termios_link_factory();

class ActuatorBridge {
 public:
  ActuatorBridge(RigConfig rig, BridgeConfig config, const Clock& clock, LinkFactory links = termios_link_factory());
  ~ActuatorBridge();

  // UNCONFIGURED → INACTIVE: opens the ports and programs the device limits. A port that is not
  // there yet is not an error: it is retried with back-off and reported as a fault.
  Status configure();
  // INACTIVE → ACTIVE: power on, ramp to neutral.
  Status activate();
  // ACTIVE → INACTIVE once the joints reach the safe pose (tick() finishes it).
  Status deactivate();
  // Any state → FINALIZED: power off, close the ports.
  void shutdown();

  void on_frame(const AnimationFrame& frame);
  void on_estop(const EmergencyStop& estop);
  bool enable_motion();

  // One control tick; returns the state to publish. It waits for every answer it asked for (the
  // buses are half-duplex), each at most the request's reply timeout.
  ActuatorState tick();

  LifecycleState state() const;
  std::vector<BusStats> bus_stats() const;
  SupervisorStats supervisor_stats() const;
  const RigConfig& rig() const { return rig_; }
  const BridgeConfig& config() const { return config_; }

 private:
  struct Bus {
    std::unique_ptr<ControllerBus> codec;
    std::unique_ptr<SerialLink> link;
    bool set_up = false;     // device layer programmed since the last (re)connect
    int powered = -1;        // last power state sent: -1 unknown, 0 off, 1 on
    Nanos next_retry = 0;
    Nanos backoff = 0;
    Nanos next_feedback = 0;
    Nanos next_error_poll = 0;
    Nanos line_free = 0;
    int feedback_slice = 0;  // which part of a per-joint feedback round is next     // when the bytes written so far have left the UART (at the baud rate)
    std::string last_error;
    BusStats stats;
  };

  void service_link(Bus& bus, Nanos now);
  void write_bus(Bus& bus, const std::vector<JointCommand>& commands, Nanos now);
  // Probe and set-up after a (re)connect; false if the link failed on the way.
  bool set_up(Bus& bus, Nanos now);
  // Sends each transaction and waits for its answers before the next; false if the link failed.
  bool run(Bus& bus, const Transactions& transactions);
  bool await_answers(Bus& bus, const Transaction& t);
  // Reads what has arrived, waiting up to `timeout` for the first byte; returns the bytes read.
  std::size_t read_into_codec(Bus& bus, Nanos timeout);
  bool send(Bus& bus, const Bytes& bytes, Nanos now);
  ActuatorState snapshot(const std::vector<JointCommand>& commands, Nanos now) const;

  RigConfig rig_;
  BridgeConfig config_;
  const Clock& clock_;
  LinkFactory link_factory_;
  // Priority inheritance: the servo loop may run under SCHED_FIFO while DDS listener threads
  // (frames, e-stops) hold this lock; a plain mutex would let ordinary threads stall the loop.
  mutable realtime::PiMutex mutex_;
  MotionSupervisor supervisor_;
  std::vector<Bus> buses_;
  LifecycleState state_ = LifecycleState::kUnconfigured;
  Transactions scratch_;
  Nanos tick_wait_ = 0;  // waited for answers in the current tick, on the current bus
};

}  // namespace nadine::actuator
