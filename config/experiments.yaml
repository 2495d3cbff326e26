# laprob: the paper's two experiments (Alassi et al., sect. IV) on the simulated robot, in lockstep
# (hil/experiments, laprob_experiments; scripts/experiments runs it and writes the report). Units
# are in the key names; ranges are checked; unknown keys are errors naming file:line:key.

daemon_config: config/sim.yaml   # the daemon as shipped; its response_compensation section is
                                 # replaced by the one below, and enabled per variant
                                 # (scripts/experiments --daemon-config config/sim-ur5e.yaml: on the UR5e)
seed: 1                          # everything random (operator waypoints, aim, tremor, ADC noise)

# --- The machines' responses ---------------------------------------------------------------------
# The paper drives the iiwa in impedance mode (sect. II-B) through two PCs: H-2 computes the IK and
# controls the wrist, H-1 runs the FRI client, linked by UDP and shared memory (sect. II-C). Its
# spread (Table II) it puts down to the two robots' different dynamic responses. The arm here is
# that kind of machine: a soft joint impedance (~160 N m/rad on ~1 kg m^2 of link inertia: 2 Hz,
# KUKA's default damping ratio 0.7) and 25 ms from the IK to the robot's interpolator (FRI plus the
# H-2 -> H-1 hop and its shared memory); a ramp lags by 1 + 25 + 1 + 2 zeta / omega_n = 138 ms
# (identified: 139 ms). The sweep below runs stiffer arms down to the position-controlled one of
# scripts/run-sim (20 Hz, 2 ms: 19.8 ms).
arm:                             # laprob_iiwa_sim's joint servo (hil/iiwa_sim/servo.hpp)
  send_period_ms: 1              # FRI send period = the interpolation period
  transport_delay_s: 0.025       # command arrival -> the robot's reference
  natural_frequency_hz: 2.0      # joint servo f_n
  damping_ratio: 0.7             # joint servo zeta
wrist:                           # the wrist node: the firmware's motor loop on the simulated plant
  kp_N_per_m: 20000.0            # the firmware's defaults (100 Hz position loop, velocity
  ki_N_per_m_s: 1.0e6            # feed-forward): a ramp lags by 1.0 ms (identified) from the
  kd_N_s_per_m: 60.0             # daemon's setpoint to the measured bend
  max_bend_rate_rad_s: 6.0       # setpoint shaping
  moving_mass_kg: 0.05           # slider + rod + reflected mechanism, per motor

# The daemon's compensation (host/daemon/response_compensation.hpp; the same YAML section as in the
# daemon's file) for the "compensated" runs: models of the two responses above. arm.delay_s is the
# command path (1 ms to the next robot cycle + 25 ms + 1 ms interpolation), wrist.delay_s the
# identified 1.0 ms; experiment A prints the lags it identifies from the runs beside these.
response_compensation:
  arm:   {delay_s: 0.027, natural_frequency_hz: 2.0, damping_ratio: 0.7}
  wrist: {delay_s: 0.001, natural_frequency_hz: 0.0, damping_ratio: 1.0}

# --- The operator ----------------------------------------------------------------------------------
hand:                            # a trained hand on the master (experiments/teleop_hand.hpp)
  approach_s: 2.0                # held pose -> the experiment's start (minimum jerk)
  settle_s: 1.0                  # still before recording
  rest_s: 0.3
  align_error_deg: 3.0           # takes the handle this far off the tool (engages within 10 deg)
  tremor_min_hz: 8.0             # physiological tremor band
  tremor_max_hz: 12.0
  tremor_components: 4

# --- Experiment A: rotation about a fixed tip (Table II) --------------------------------------------
experiment_a:
  duration_s: 71.9               # recorded at 1 kHz (the paper's 71.9 s)
  tip_mm: [0.0, 0.0, 135.0]      # the commanded tip in the trocar frame, held fixed
  max_bend_deg: 70.0             # waypoints: bend in [0.3, 1] x this at any azimuth (wrist: 80 deg;
                                 # at 75 the teleop bend guard, 77.1 deg on the virtual instrument's
                                 # bend, stopped the tool in 1,042 cycles: the virtual shaft tilts as
                                 # the tip turns about a fixed point; at 70 no guard acts on the exact IK)
  min_bend_fraction: 0.3
  min_roll_deg: -60.0            # waypoints: roll in [min, max] (A7 sits at -90 deg at zero roll in
  max_roll_deg: 90.0             # sim.yaml's installation; its limit is 170 deg after the margin)
  peak_bend_rate_deg_s: 150.0    # submovement peaks; overlapping ones stay under the teleop
  peak_roll_rate_deg_s: 80.0     # pipeline's 172 deg/s (3 rad/s) rate limit
  peak_bend_accel_deg_s2: 573.0  # 10 rad/s^2
  peak_roll_accel_deg_s2: 229.0  # 4 rad/s^2: A7 under the arm guard's 10 rad/s^2 with overlaps
  min_move_s: 0.5
  max_move_s: 3.0
  overlap_min: 0.5               # the next movement starts after 50-90 % of the last one ...
  overlap_max: 0.9
  pause_probability: 0.15        # ... or after a pause of 0.1-0.6 s
  tremor_orientation_rms_deg: 0.1

# --- Experiment B: zigzag through pins (Fig. 10) ----------------------------------------------------
experiment_b:
  depth_mm: 135.0                # pin heads, trocar z
  pins_per_row: 5                # row A: 5 pins, row B: 4 between them (A0 B0 A1 ... A4)
  pitch_mm: 10.0
  row_gap_mm: 12.0
  pin_radius_mm: 1.5             # the circles of Fig. 10
  lift_mm: 3.0                   # the tip's arc between pins (a stitch)
  move_s: 0.9                    # pin to pin, +-20 % (seeded)
  dwell_s: 0.3                   # on each pin
  aim_sigma_mm: 0.3              # the operator's aim error per axis
  passes: 2                      # there and back
  tremor_position_rms_mm: 0.15   # at the handle (x 0.3 at the tool)
  tremor_orientation_rms_deg: 0.1

# --- Sweep: experiment A (shorter) on other arm responses, the compensation's arm model matched to
# each (arm_model_for: 1 ms + transport + interpolation, f_n, zeta); then the configured arm above
# with its model deliberately wrong (f_n x0.8, x1.25; delay -5 ms, +5 ms).
sweep:
  duration_s: 30.0
  machines: 4                    # the first: laprob_iiwa_sim's default servo (scripts/run-sim)
  transport_delay_s:    [0.002, 0.005, 0.010, 0.015]
  natural_frequency_hz: [20.0,  10.0,  5.0,   3.0]
  damping_ratio:        [1.0,   1.0,   0.7,   0.7]
  model_errors: 4
  model_frequency_factor: [0.8,    1.25,  1.0,    1.0]
  model_delay_offset_s:   [0.0,    0.0,   -0.005, 0.005]
