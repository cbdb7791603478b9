# Nadine rig joint map: animation channels → joints on serial controllers (specs/expression.md §6.2).
# Channel names follow configs/robots/nadine.yaml (animation engine). Values on the wire are
# normalised (−1…+1, 0 = neutral; one-sided channels 0…1 with normalised_min: 0); each joint maps
# them to device units with neutral/min/max, clamps them `margin` away from the ends and limits
# velocity (normalised/s) and acceleration (normalised/s²). `safe` is the safe-pose value
# (eyes centred, jaw closed, head level, arms down). Read by actuator-bridge and actuator-sim.
robot: nadine

controllers:
  # Face: a Mini Maestro 18 (pulse servos, µs). The simulator serves this port by default.
  - {name: face, protocol: maestro, port: /tmp/nadine-sim/face, baud: 115200, error_poll_hz: 1, feedback_hz: 10}
  # Neck: DYNAMIXEL X-series on Protocol 2.0 (ticks, 4096 per turn).
  - {name: neck, protocol: dynamixel, port: /tmp/nadine-sim/neck, baud: 1000000, bus_watchdog_ms: 100, feedback_hz: 10}
  # Body: the custom body board speaking the Nadine framed protocol (centidegrees).
  - {name: body, protocol: framed, port: /tmp/nadine-sim/body, baud: 115200, feedback_hz: 10}

joints:
  # --- neck (Dynamixel ids 1-3): slow bandwidth, the eyes lead ---
  - {name: head_yaw,   bus: neck, address: 1, neutral: 2048, min: 1536, max: 2560, max_velocity: 1.5, max_acceleration: 8, safe: 0}
  - {name: head_pitch, bus: neck, address: 2, neutral: 2048, min: 1707, max: 2389, max_velocity: 1.5, max_acceleration: 8, safe: 0}
  - {name: head_roll,  bus: neck, address: 3, neutral: 2048, min: 1820, max: 2276, max_velocity: 1.5, max_acceleration: 8, safe: 0}
  # --- face (Maestro channels 0-13) ---
  - {name: eye_yaw,          bus: face, address: 0,  neutral: 1500, min: 1100, max: 1900, max_velocity: 14, max_acceleration: 300, safe: 0}
  - {name: eye_pitch,        bus: face, address: 1,  neutral: 1500, min: 1200, max: 1800, max_velocity: 14, max_acceleration: 300, safe: 0}
  - {name: lid_left,         bus: face, address: 2,  neutral: 1100, min: 1100, max: 1900, normalised_min: 0, max_velocity: 15, max_acceleration: 600, safe: 0.75}
  - {name: lid_right,        bus: face, address: 3,  neutral: 1900, min: 1100, max: 1900, normalised_min: 0, inverted: true, max_velocity: 15, max_acceleration: 600, safe: 0.75}
  - {name: brow_left,        bus: face, address: 4,  neutral: 1500, min: 1250, max: 1750, max_velocity: 3,  max_acceleration: 40,  safe: 0}
  - {name: brow_right,       bus: face, address: 5,  neutral: 1500, min: 1250, max: 1750, inverted: true, max_velocity: 3, max_acceleration: 40, safe: 0}
  - {name: brow_inner,       bus: face, address: 6,  neutral: 1500, min: 1300, max: 1700, max_velocity: 3,  max_acceleration: 40,  safe: 0}
  - {name: jaw_open,         bus: face, address: 7,  neutral: 1100, min: 1100, max: 1750, normalised_min: 0, max_velocity: 6, max_acceleration: 150, safe: 0}
  - {name: lip_corner_left,  bus: face, address: 8,  neutral: 1500, min: 1300, max: 1700, max_velocity: 5,  max_acceleration: 120, safe: 0}
  - {name: lip_corner_right, bus: face, address: 9,  neutral: 1500, min: 1300, max: 1700, inverted: true, max_velocity: 5, max_acceleration: 120, safe: 0}
  - {name: lip_pucker,       bus: face, address: 10, neutral: 1500, min: 1300, max: 1700, max_velocity: 5,  max_acceleration: 120, safe: 0}
  - {name: lip_stretch,      bus: face, address: 11, neutral: 1500, min: 1300, max: 1700, max_velocity: 5,  max_acceleration: 120, safe: 0}
  - {name: cheek_raise,      bus: face, address: 12, neutral: 1350, min: 1350, max: 1650, normalised_min: 0, max_velocity: 2, max_acceleration: 20, safe: 0}
  - {name: nose_wrinkle,     bus: face, address: 13, neutral: 1400, min: 1400, max: 1600, normalised_min: 0, max_velocity: 2, max_acceleration: 20, safe: 0}
  # --- body (framed protocol ids 0-3, centidegrees) ---
  - {name: torso_lean,      bus: body, address: 0, units: cdeg, neutral: 0, min: -1500, max: 1500, max_velocity: 1.0, max_acceleration: 5, safe: 0}
  - {name: arm_left_raise,  bus: body, address: 1, units: cdeg, neutral: 0, min: 0, max: 9000, normalised_min: 0, max_velocity: 1.8, max_acceleration: 10, safe: 0}
  - {name: arm_right_raise, bus: body, address: 2, units: cdeg, neutral: 0, min: -9000, max: 0, normalised_min: 0, inverted: true, max_velocity: 1.8, max_acceleration: 10, safe: 0}
  - {name: hand_wave,       bus: body, address: 3, units: cdeg, neutral: 0, min: -3000, max: 3000, max_velocity: 4.5, max_acceleration: 40, safe: 0}
