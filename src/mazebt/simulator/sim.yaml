# Default simulator settings. Override with --sim FILE, or per run in a suite.

physics_rate_hz: 30        # integration and collision rate (the course simulator runs at 30 Hz)

laser:
  noise_sigma: 0.01        # Gaussian range noise [m]
  dropout_rate: 0.0        # fraction of beams that read 0 or beyond range_max [0..1]
  wall_thickness_m: 0.02   # walls in a world file have none; the laser sees their ends as caps
                           # this wide, so a wall end seen head-on is not invisible [m]

odometry:
  distance_scale_error: 0.0     # odometry distance = (1 + this) * true distance
  heading_scale_error: 0.0      # odometry rotation = (1 + this) * true rotation
  heading_drift_rad_per_m: 0.0  # extra heading error per metre driven [rad/m]
  noise_sigma: 0.0              # random-walk noise on distance per sqrt(metre) [m/sqrt(m)]

rules:                     # as the course judges an attempt
  time_limit_s: 420.0      # 7 minutes
  idle_limit_s: 30.0       # standing still this long ends the attempt
  idle_speed: 0.01         # below this speed [m/s] (and 0.01 rad/s) the robot stands still
  door_request_range_m: 1.3  # the whole robot must be this close to the door to ask
  door_speed_mps: 0.3      # doors slide along their own length at this speed
