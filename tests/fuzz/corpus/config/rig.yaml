robot: nadine

controllers:
  - {name: face, protocol: maestro, port: /tmp/nadine-sim/face, baud: 115200, error_poll_hz: 1, feedback_hz: 10}
  - {name: neck, protocol: dynamixel, port: /tmp/nadine-sim/neck, baud: 1000000, bus_watchdog_ms: 100, feedback_hz: 10}
  - {name: body, protocol: framed, port: /tmp/nadine-sim/body, baud: 115200, feedback_hz: 10}

joints:
  - {name: head_yaw,   bus: neck, address: 1, neutral: 2048, min: 1536, max: 2560, max_velocity: 1.5, max_acceleration: 8, safe: 0}
  - {name: lid_right,        bus: face, address: 3,  neutral: 1900, min: 1100, max: 1900, normalised_min: 0, inverted: true, max_velocity: 15, max_acceleration: 600, safe: 0.75}
  - {name: arm_right_raise, bus: body, address: 2, units: cdeg, neutral: 0, min: -9000, max: 0, normalised_min: 0, inverted: true, max_velocity: 1.8, max_acceleration: 10, safe: 0}
