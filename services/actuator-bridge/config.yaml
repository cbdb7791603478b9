# actuator-bridge (services/actuator-bridge/README.md). The joints themselves are in rig_file.
actuators:
  rig_file: configs/robots/nadine_joints.yaml  # channels → joints; relative to the repository root
  tick_hz: 50                  # control loop rate (its own timer, not frame arrival)
  state_hz: 25                 # control/actuator_state publish rate
  hold_after_ms: 60            # no valid frame this long: hold the last limited position
  safe_after_ms: 200           # no valid frame this long: ease to the safe pose, fault "frames_lost"
  safe_velocity: 0.5           # normalised units/s cap while easing to the safe pose or to neutral
  estop_mode: hold             # hold (stop, stay powered) | relax (no pulses / torque off)
  estop_resume: fresh_frame    # after release: fresh_frame (first new frame) | explicit (enable call)
  reconnect_min_ms: 100        # first retry after a controller disappears
  reconnect_max_ms: 2000       # back-off ceiling
  write_timeout_ms: 5          # a write that cannot finish in this time is a bus fault
  deactivate_timeout_ms: 2000  # longest ramp to the safe pose at shutdown before the power goes off
  realtime_priority: 0         # > 0: servo loop under SCHED_FIFO at this priority (needs CAP_SYS_NICE)
