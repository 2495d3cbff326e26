# Universal Robots UR5e as the driving mechanism (issue 9), through the generic solver.
# DH: the published standard table (universal-robots.com, "Parameters for calculations of
# kinematics and dynamics"): d1 0.1625, a2 -0.425, a3 -0.3922, d4 0.1333, d5 0.0997, d6 0.0996 m,
# alpha 90 0 0 90 -90 0 deg. Limits +-360 deg, the elbow +-180 deg (as ur_description); 180 deg/s.
# Six axes hold the six DOF of the RCM task exactly; there is no self-motion.
# The whole simulated robot on it: config/sim-ur5e.yaml (scripts/run-sim --config config/sim-ur5e.yaml;
# scripts/experiments --daemon-config config/sim-ur5e.yaml). Simulated: kinematics, limits, speeds,
# a servo per joint; not modelled: its gravity and dynamics (zero torques), UR's own controller.
name: ur5e
kind: serial_dls
dh_convention: standard
joints:
  j1: {a_m: 0.0, alpha_deg: 90.0, d_m: 0.1625, min_deg: -360.0, max_deg: 360.0, max_speed_deg_s: 180.0}
  j2: {a_m: -0.425, alpha_deg: 0.0, d_m: 0.0, min_deg: -360.0, max_deg: 360.0, max_speed_deg_s: 180.0}
  j3: {a_m: -0.3922, alpha_deg: 0.0, d_m: 0.0, min_deg: -180.0, max_deg: 180.0, max_speed_deg_s: 180.0}
  j4: {a_m: 0.0, alpha_deg: 90.0, d_m: 0.1333, min_deg: -360.0, max_deg: 360.0, max_speed_deg_s: 180.0}
  j5: {a_m: 0.0, alpha_deg: -90.0, d_m: 0.0997, min_deg: -360.0, max_deg: 360.0, max_speed_deg_s: 180.0}
  j6: {a_m: 0.0, alpha_deg: 0.0, d_m: 0.0996, min_deg: -360.0, max_deg: 360.0, max_speed_deg_s: 180.0}
# Elbow up, wrist down: the flange's z axis at the floor, 0.49 m out along the base's -x.
home_deg: [0.0, -90.0, 90.0, -90.0, -90.0, 0.0]
