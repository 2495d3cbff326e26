# laprob: the simulated robot of config/sim.yaml on a 6-axis arm (issue 9), by configuration only:
# the Universal Robots UR5e (config/arms/ur5e.yaml, its published DH) through the generic
# damped-least-squares solver (common/arms/dls_arm.hpp), the trocar registered where the UR5e
# reaches it tool-down. laprob_iiwa_sim takes the same arm from this file (--daemon-config: joint
# count, limits, speeds; the servo is sim.yaml's 20 Hz one on every joint; gravity is not modelled
# for this arm: the torque fields carry the external torque only). Everything but `rcm.trocar` and
# the `mechanism:` section is sim.yaml's; keep the two in step.
#   scripts/run-sim --config config/sim-ur5e.yaml
# Units are in the key names; every key is checked against its range and unknown keys are errors.

loop:
  period_s: 0.001            # the control cycle (1 kHz)
  realtime: true             # try SCHED_FIFO + mlockall; without the privilege: a warning, SCHED_OTHER
  priority: 80
  stats_window_s: 0.1        # lcmt_loop_stats window (10 Hz)

state_machine:
  auto_enable: true          # request "enable" at start
  connect_timeout_s: 10.0    # arm commanding + wrist heartbeats within this, else fault connect_timeout
  homing_timeout_s: 30.0     # wrist homed + enabled and arm at the instrument's home within this
  clear_timeout_s: 2.0       # a fault clear waits at most this for the arm to be at rest
  max_ik_failures: 200       # consecutive refused cycles while following -> fault ik_failures
  approach_speed_fraction: 0.15   # arm approach to the home pose: peak joint speed / qd_max
  approach_tolerance_rad: 0.002

arm:                         # FRI 1.x client (host/fri)
  bind_address: 127.0.0.1
  port: 30200
  robot_address: 127.0.0.1   # monitoring messages from any other address are refused
  send_period_ms: 2          # the robot's send period (run-sim starts laprob_iiwa_sim with it): 1 ms
                             # drops below GOOD on this shared VM's stalls (measured); the loop stays 1 kHz
  timeout_s: 0.1             # no monitoring message this long: fault arm_link_lost. Simulation only
                             # (real hardware: 0.02): the simulated arm shares this machine's cores and
                             # the VM stalls every process for 5-100 ms under load (measured)
  refuse_distance_rad: 0.1   # command guard: a target this far from the last command AND the last
                             # accepted target (a jump of the stream, not the guard's own lag) is refused
  max_guard_refusals: 10     # refused targets in a row (arm held) -> fault arm_command_refused with the reason
  max_acceleration_rad_s2: 10.0
  seal_commands: false

wrist:                       # the wrist node on CAN (host/wrist_link)
  can: local:bus0            # run-sim overrides it with --can local:<unique name>
  node_id: 1
  heartbeat_timeout_s: 0.1   # no node heartbeat (100 Hz) this long: fault wrist_node_lost. Simulation
                             # only, for the same stalls (real hardware: 0.035)
  thrust_m: 0.00645          # commanded thrust s (home)
  online_timeout_s: 1.0
  homing_timeout_s: 12.0
  max_bend_deg: 80.0
  watchdog_timeout_s: 0.2        # the node's setpoint watchdog. Simulation only: the processes share a
                             # VM that stalls them together for up to ~100 ms (measured 2026-12-12:
                             # 11, 16, 101 ms), beyond the firmware's 10 ms default. 0: keep the node's

instrument:                  # exact macro-micro instrument (common/exact_instrument.hpp)
  ik: exact                  # exact (closed-form seed + Newton) | vlri (paper's closed form, uncorrected)
  shaft_length_m: 0.40       # L: mount point to o4
  wrist_base_offset_m: 0.003225
  wrist_base_rotation_deg: 0.0
  gripper_length_m: 0.006    # L_t: platform centre to tip
  home_rho_m: 0.10           # the instrument's home insertion
  newton_max_iterations: 6
  newton_tolerance_m: 1.0e-10
  newton_tolerance_rad: 1.0e-10
  thrust_redundancy:         # the wrist's thrust as the redundant axis (exact IK only)
    enabled: false           # on: near the shallow end, retract the thrust to keep rho >= rho_comfort_m
    rho_comfort_m: 0.025     # (the VLRI's rho range starts at 0.02 m; rho = 0 is singular)
    min_thrust_m: 0.0057     # never retract below this (the wrist's all-bend range)

rcm:
  trocar:                    # T_base_trocar: 0.45 m out along the base's -x (where the UR's home posture
    position_m: [-0.45, -0.13, 0.05]   # points its tool down), 0.05 m above the base, z into the patient
    rpy_deg: [180.0, 0.0, 0.0]
  tool_mount:                # T_flange_ee: the shaft continues the flange's z axis, 30 mm past it
    position_m: [0.0, 0.0, 0.03]
    rpy_deg: [0.0, 0.0, 0.0]
  arm_limit_margin_deg: 5.0  # the iiwa closed form's only (unused here)

mechanism:                   # the driving mechanism (host/daemon/README.md "Driving mechanism")
  file: arms/ur5e.yaml       # relative to this file: 6 axes, kind serial_dls (no self-motion)
teleop:                      # host/teleop pipeline
  position_scale: 0.3
  alignment_tolerance_deg: 10.0
  link_timeout_s: 0.05       # no master sample this long: motion stops (hold)
  require_operator_present: true
  max_tip_speed_m_s: 0.10
  max_tip_angular_speed_rad_s: 3.0
  tremor_filter: true
  tremor_cutoff_hz: 6.0
  gripper_scale: 1.0
  gripper_max_rad: 1.2
  workspace:
    box_min_m: [-0.08, -0.08, 0.0]
    box_max_m: [0.08, 0.08, 0.27]
    cone_half_angle_deg: 60.0
    insertion_min_m: 0.03
    insertion_max_m: 0.25

master:
  bind: 127.0.0.1:47110      # master datagrams (laprob_scripted_operator --target here); this address only
  authentication: hmac-sha512-256  # every master / status datagram signed (libsodium); "none" only on loopback, warned
  # key_file: 32-byte pre-shared key, mode 0600 (laprob_keygen PATH); run-sim makes one per run and
  # passes it with --master-key-file. A relative path is relative to this file's directory.

force:
  damping: 1.0e-4            # damped least squares through the arm's tip Jacobian
  wrist_force_max_age_s: 0.02

response_compensation:       # arm/wrist synchronisation (host/daemon/response_compensation.hpp): each
  enabled: false             # subsystem's command through a model of the other's response. Off: the
                             # tip tracks the target with less lag; on: the wrist waits for the arm
                             # (experiment A's spread 0.16 -> 0.002 mm on this arm, scripts/experiments)
  arm:   {delay_s: 0.004, natural_frequency_hz: 20.0, damping_ratio: 1.0}   # laprob_iiwa_sim: next cycle
                             # + 2 ms transport + 1 ms interpolation, 20 Hz servo (19.8 ms identified)
  wrist: {delay_s: 0.001, natural_frequency_hz: 0.0, damping_ratio: 1.0}    # the wrist node: 1.0 ms

telemetry:
  url: file://laprobd.lcmlog?mode=w   # LCM log file (lcm-logger format); run-sim passes --lcm-url
  mode: background
  decimation: {robot_state: 1, wrench: 1, loop_stats: 1, link_stats: 100, master: 1, event: 1}  # loop_stats: one per loop.stats_window_s already
