# Default robot configuration: a Pico/Jazz-like holonomic base (TU/e Embedded Motion Control).
# Copy this file and pass it with --robot to change limits, footprint, laser or gains.

limits:
  v_max: 0.5          # translational speed cap [m/s] (course limit, 2015)
  omega_max: 1.2      # rotation rate cap [rad/s] (course limit, 2015)
  a_max: 1.0          # translational acceleration limit [m/s^2]
  alpha_max: 4.0      # rotational acceleration limit [rad/s^2]

footprint:
  length: 0.2         # along x, the driving direction [m] (course visualiser)
  width: 0.4          # along y [m]

laser:
  beams: 1000
  angle_min: -2.0     # [rad]
  angle_max: 2.0      # [rad]
  range_min: 0.01     # [m]
  range_max: 10.0     # [m]

control_rate_hz: 10   # the supervisor's loop rate (the course examples' emc::Rate r(10))

# Gains that differ between the kinematic simulator and a real base with dynamics; the skills
# read the profile named by `profile`.
profile: sim
gains:
  sim:
    k_y: 1.2          # corridor centring: v_y = k_y * e_y [1/s]
    k_z: 2.0          # alignment: omega = k_z * e_z [1/s]
    k_turn: 2.0       # turn path-tracking feedback on x and y error [1/s]
  real:
    k_y: 0.8
    k_z: 1.2
    k_turn: 1.2
