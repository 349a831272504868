# Weaver configuration: every parameter of the stack, the simulator and
# the runner. Paper values (Appendix A, Tables 1-2) and documented choices
# where the paper is silent (docs/paper_to_code.md). Loading is strict:
# every key is required. Regenerate with `weaver config`.

robot:  # robot description (Table 1; link lengths chosen, docs/paper_to_code.md)
  body_mass: 4.68                         # [kg] body without legs and battery
  battery_mass: 1.0                       # [kg] 7-cell LiPo (Table 1)
  body_size: [0.36, 0.17, 0.04]           # [m] body box length, width, thickness
  leg:  # one leg, the same for all six (link lengths chosen, see docs)
    coxa_length: 0.045                    # [m] coxa axis to coxa_t axis (chosen)
    coxa_t_length: 0.0                    # [m] coxa_t axis to femur axis (chosen)
    femur_length: 0.14                    # [m] femur link (chosen)
    tibia_length: 0.14                    # [m] tibia link (chosen)
    tarsus_length: 0.17                   # [m] tarsus axis to foot tip (chosen)
    foot_radius: 0.012                    # [m] foot sphere radius
    link_masses: [0.2, 0.19, 0.16, 0.16, 0.06]  # [kg] coxa, coxa_t, femur, tibia, tarsus link incl. the servo it carries
    coxa_limits:  # coxa joint (about z_L)
      min: -1.0                           # [rad] lower limit
      max: 1.0                            # [rad] upper limit
    coxa_t_limits:  # coxa_t joint (about the coxa link, = beta)
      min: -0.8                           # [rad] lower limit
      max: 0.8                            # [rad] upper limit
    femur_limits:  # femur joint (positive pitches the link down)
      min: -1.57                          # [rad] lower limit
      max: 1.45                           # [rad] upper limit
    tibia_limits:  # tibia joint
      min: -0.2                           # [rad] lower limit
      max: 2.6                            # [rad] upper limit
    tarsus_limits:  # tarsus joint
      min: -2.3                           # [rad] lower limit
      max: 2.3                            # [rad] upper limit
  mounts:  # leg attachment on the body
    front_xy: [0.147, 0.075]              # [m] left-front coxa axis position in B
    front_yaw: 0.7854                     # [rad] left-front leg frame yaw in B
    middle_y: 0.085                       # [m] left-middle coxa axis y in B
    rear_xy: [-0.147, 0.075]              # [m] left-rear coxa axis position in B
    rear_yaw: 2.3562                      # [rad] left-rear leg frame yaw in B
  stance:  # nominal standing posture
    radial_distance: 0.23                 # [m] nominal foot distance from coxa axis along x_L
    height: 0.22                          # [m] nominal body origin height above the feet
  mx64:  # Dynamixel MX-64: coxa, tibia, tarsus (Table 1)
    mass: 0.135                           # [kg] servo mass
    stall_torque: 6.0                     # [N m] stall torque at supply_voltage (e-manual)
    stall_current: 4.1                    # [A] stall current at supply_voltage (e-manual)
    no_load_speed: 6.597                  # [rad/s] no-load speed at supply_voltage (e-manual)
    supply_voltage: 12.0                  # [V] rated voltage of these figures
    armature: 0.012                       # [kg m^2] reflected rotor inertia (sys-id)
    coulomb_friction: 0.09                # [N m] Coulomb friction (sys-id)
    viscous_friction: 0.0117              # [N m s/rad] viscous friction (sys-id)
    p_gain: 254                           # Position P Gain register (e-manual: 0-254, Kp = P/8, default 32)
    backlash: 0.00582                     # [rad] gear backlash (e-manual: 20 arcmin)
    standby_current: 0.1                  # [A] idle current of the servo electronics (e-manual: 100 mA)
    overload_time: 2.0                    # [s] time at full PWM before the Overload error (chosen)
  mx106:  # Dynamixel MX-106: coxa_t, femur (Table 1)
    mass: 0.165                           # [kg] servo mass
    stall_torque: 8.4                     # [N m] stall torque at supply_voltage (e-manual)
    stall_current: 5.2                    # [A] stall current at supply_voltage (e-manual)
    no_load_speed: 4.712                  # [rad/s] no-load speed at supply_voltage (e-manual)
    supply_voltage: 12.0                  # [V] rated voltage of these figures
    armature: 0.0266                      # [kg m^2] reflected rotor inertia (sys-id)
    coulomb_friction: 0.09                # [N m] Coulomb friction (sys-id)
    viscous_friction: 0.0117              # [N m s/rad] viscous friction (sys-id)
    p_gain: 254                           # Position P Gain register (e-manual: 0-254, Kp = P/8, default 32)
    backlash: 0.00582                     # [rad] gear backlash (e-manual: 20 arcmin)
    standby_current: 0.1                  # [A] idle current of the servo electronics (e-manual: 100 mA)
    overload_time: 2.0                    # [s] time at full PWM before the Overload error (chosen)

controller:  # composition of the hybrid controller (Figure 4)
  startup_time: 1.0                       # [s] stand still before walking
  stale_timeout: 0.1                      # [s] sensor data older than this is stale
  inclination_enabled: true               # enable the inclination controller (sec 4.2.3)
  odometry: vio                           # pose source of the path follower (ground-truth|leg-inertial|vio)
  vio_beside_truth: false                 # with odometry ground-truth: also run and evaluate the VIO, unused (ablation)
  stance_load_min: 8.0                    # [N] odometry: a stance foot is on the ground above this load of (1) (0: gait only; chosen)
  nesm_slow_below: 0.008                  # [m] walk slower when the last step's NESM fell below this (0: off; chosen)
  nesm_min_speed_scale: 0.5               # lowest speed factor of the NESM rule (chosen)
  camera_timeout: 1.0                     # [s] no valid stereo frame this long: proprioceptive fallback
  gyro_bias_limit: 0.05                   # [rad/s] gyro vs attitude rate residual that distrusts the gyro
  gyro_bias_window: 0.5                   # [s] low-pass time constant of the gyro residual
  power_timeout: 0.5                      # [s] battery data older than this: power sensor lost
  out_of_range_margin: 0.2                # [rad] joint reading this far outside its limits: sensor fault
  stop_on_servo_error: true               # servo errors and dead legs stop the robot safely
  sit_height: 0.02                        # [m] body origin above the foot tips after a safe stop
  sit_time: 3.0                           # [s] ramp of the safe stop to sitting

path_follower:  # lookahead path follower, sec 4.1.2, Appendix A
  v_x_max: 0.35                           # [m/s] V_x,max of (5); paper gives only the ratio, 0.35 = its flat-ground maximum speed
  v_y_max_ratio: 10.0                     # V_x,max / V_y,max (Appendix A)
  acceptance_radius: 1.0                  # [m] R, circle of acceptance of (5), (8)
  next_radius: 0.5                        # [m] R_next, waypoint switching radius
  k_rot: 1.0                              # [1/s] K_rot, heading P-gain of (8)
  alpha_e0: 0.6                           # [rad] heading error range with sideways motion, (6)
  yaw_rate_max: 0.5                       # [rad/s] yaw-rate command saturation (not in the paper)
  goal_tolerance: 0.05                    # [m] last waypoint reached when along-track distance <= this (not in the paper)
  off_path_speed_ratio: 0.5               # V_x / V_x,max while |e| >= R, steering straight back (not in the paper)
  gate_vx_by_heading: true                # scale V_x by max(0, cos(course - yaw)) (not in the paper)

gait:  # stride trajectory generator, sec 4.2.1
  type: tripod                            # gait pattern: tripod (beta 1/2), ripple, wave (tripod|ripple|wave)
  efficiency: 1.0                         # locomotion efficiency zeta of (9); 1 = no slip
  max_stride_length: 0.16                 # [m] workspace bound on the stride length of every foot
  touchdown_lead: 0.5                     # touchdown target ahead of nominal, fraction of stance stroke
  swing_spread: 0.5                       # swing Bezier horizontal shape: 0 vertical lift, 1 even
  twist_filter_time: 0.15                 # [s] time constant of the 2nd-order command filter
  frequency_filter_time: 0.3              # [s] time constant of the 2nd-order stride frequency filter

impedance:  # impedance controller (10)-(11), Appendix A
  omega0: 5.592                           # [rad/s] natural frequency sqrt(c_virt/m_virt) of (10): Appendix A's 0.89 read as Hz (criterion in docs/paper_to_code.md)
  damping_ratio: 0.7                      # damping ratio D = b_virt/(2 sqrt(m_virt c_virt)) of (10)
  c_virt: 1060.0                          # [N/m] initial virtual stiffness (Table 2 non-adaptive value)
  max_deflection: 0.06                    # [m] bound on |delta z_r| of (10)-(11)

inclination:  # inclination controller, sec 4.2.3, Appendix A
  k_p1: 0.35                              # desired body pitch per terrain pitch
  k_r1: 0.35                              # desired body roll per terrain roll
  k_p2: 0.75                              # CoM shift along x_G per h tan(slope along x_G)
  k_r2: 0.75                              # CoM shift along y_G per h tan(slope along y_G)
  max_terrain_angle: 0.6                  # [rad] terrain roll/pitch inputs are clamped to this
  max_body_tilt: 0.26                     # [rad] bound on the desired body roll and pitch
  max_com_shift: 0.06                     # [m] bound on each horizontal CoM shift component
  align_table_step: 0.03                  # [rad] node spacing of the foot alignment tables over body attitude
  align_reach_x: 0.08                     # [m] aligned orientation reachable this far along x_B from stance
  align_reach_z: 0.03                     # [m] aligned orientation reachable this far along z_B from stance
  foot_orientation: aligned               # aligned (force ellipsoid along gravity, the paper) or vertical (tarsus vertical) (aligned|vertical)

exteroceptive:  # stereo terrain perception (12)-(13), Appendix A
  a_e1: 0.75                              # [1/m] weight of f_e1 (vertical travel) in (12)
  a_e2: 0.05                              # [1/rad] weight of f_e2 (plane inclination) in (12)
  a_e3: 0.05                              # [1/rad] weight of f_e3 (steepest slope) in (12)
  a_e4: 0.05                              # [1/m^2] weight of f_e4 (bordered planar area) in (12)
  a_e5: 0.1                               # weight of f_e5 (rugosity) in (12)
  a_e6: 0.8                               # [1/m] weight of f_e6 (height range) in (13)
  a_e7: 0.2                               # [1/m^2] weight of f_e4 f_e7 in (13)
  feature_scale: [40.0, 1.0, 1.0, 1.0, 10.0, 3.0, 5.0]  # scales k_e1..k_e7 of the features (terrain_features.h)
  r_e_max: 1.0                            # normaliser of (12)
  h_e_max: 1.0                            # normaliser of (13)
  min_valid_fraction: 0.2                 # usable DEM cells for a valid frame (grass views measure ~25 %)
  stereo:  # stereo matcher (cv::StereoSGBM)
    num_disparities: 96                   # [px] SGBM disparity range
    block_size: 5                         # [px] SGBM block size (odd)
    uniqueness_ratio: 10                  # [%] margin of the best over the second-best match
    speckle_window: 100                   # [px] speckle filter region size
    speckle_range: 2                      # [px] speckle filter disparity range
    disp12_max_diff: 1                    # [px] left-right check (-1 off)
    pre_filter_cap: 31                    # prefilter clip
    min_depth: 0.1                        # [m] nearest accepted depth
    max_depth: 3.0                        # [m] farthest accepted depth
    cloud_stride: 1                       # [px] pixel subsampling of the cloud
  dem:  # digital elevation model of the patch ahead
    cell_size: 0.02                       # [m] DEM cell side
    x_min: 0.35                           # [m] near edge of the patch ahead of the body
    length: 0.5                           # [m] patch extent along the heading
    y_centre: 0.0                         # [m] lateral centre of the patch
    width: 0.4                            # [m] patch extent across the heading
    min_points: 3                         # points for a valid cell
    fill_min_neighbours: 5                # valid neighbours to fill a hole (9 disables filling)
    z_min: -1.0                           # [m] lowest accepted point height in G
    z_max: 0.5                            # [m] highest accepted point height in G
  features:  # thresholds of the features f_e1..f_e7
    planar_tolerance: 0.01                # [m] max second difference of a planar cell (f_e4)
    step_angle: 1.0                       # [rad] slope of a step edge (f_e4, f_e7)
    slope_quantile: 0.95                  # quantile of slopes (f_e3)
    height_quantile: 0.01                 # tail dropped from the height range (f_e6)
    min_usable_fraction: 0.05             # usable cells below which all features are zero
  map:  # world-frame terrain map
    cell_size: 0.05                       # [m] map cell side
    x_min: -2.0                           # [m] first column edge in W
    y_min: -3.0                           # [m] first row edge in W
    length: 16.0                          # [m] map extent along x_W
    width: 6.0                            # [m] map extent along y_W
    query_radius: 0.4                     # [m] circle searched around the body
    blend: 0.5                            # weight of a new observation of a known cell

terrain_map:  # world-frame map of r_e, h_e (sec 4.3.1)
  cell_size: 0.05                         # [m] map cell side
  x_min: -2.0                             # [m] first column edge in W
  y_min: -3.0                             # [m] first row edge in W
  length: 16.0                            # [m] map extent along x_W
  width: 6.0                              # [m] map extent along y_W
  query_radius: 0.4                       # [m] circle searched around the body
  blend: 0.5                              # weight of a new observation of a known cell

proprioceptive:  # proprioceptive terrain perception (14)-(18), Algorithm 1
  a_p1: 91.0                              # [1/m] weight of f_p1 (centre line average) in (16)
  a_p2: 0.0625                            # [1/rad] weight of |f_p2| (pitch incline) in (16)
  a_p3: 0.0625                            # [1/rad] weight of |f_p3| (roll incline) in (16)
  a_p4: 6.25                              # [s^2/rad^2] weight of f_p4 (roll rate var.) in (17)
  a_p5: 6.25                              # [s^2/rad^2] weight of f_p5 (pitch rate var.) in (17)
  r_p_max: 1.25                           # normalising maximum of (16), (17)
  min_foot_spread: 0.02                   # [m] plane fit rejected as collinear when the feet's rms spread across their best line is below this (chosen)
  imu_window: 2.0                         # [s] time range of the roll/pitch rate variances (chosen: longer than one stride at 0.6 Hz)
  b_p_switch: 0.13                        # b_p(c_virt) = 0.5 at this fraction of c_max (Figure 9)
  b_p_width: 0.05                         # b_p falls from 0.9 to 0.1 between (switch - width) and (switch + width) c_max (chosen; the paper gives no steepness)
  max_update_rate: 1000.0                 # [Hz] highest Update() rate; sizes the time windows (chosen)
  sigma_f: 100.0                          # [N] force threshold on f_p6 (Algorithm 1)
  delta_t: 2.0                            # [s] time between step height changes (Alg. 1)
  h_add: 0.0165                           # [m] step height increment (Algorithm 1)
  h_max: 0.1318                           # [m] maximum step height (Algorithm 1)
  force_window: 1.7                       # [s] span of F_t kept for f_p6 = max - min (chosen: one stride at the slowest stride frequency 0.6 Hz of Table 2, rounded up, and below delta_t so that one contact raises h_p at most once)

adaptation:  # adaptation (19)-(22), Table 2, sec 4.3.4 modes
  mode: combined                          # adaptation approach (sec 4.3.4) (non-adaptive|exteroceptive|proprioceptive|combined)
  sigma_r: 0.5                            # roughness error threshold |r_e - r_p| of (19)
  b: [11321.9317167, -96328.7335457, 276640.828106, -251486.674427]  # [N/m] (20) c_virt = b0 + b1 r + b2 r^2 + b3 r^3 (fitted: scripts/calibrate-adaptation)
  c: [1.19890426205, -3.71205917742, 6.91595545188]  # [Hz] (21) f_stride = c0 + c1 r + c2 r^2 (fitted: scripts/calibrate-adaptation)
  d: [0.0664152568782, -0.0972107015596, 0.194395379231]  # [m] (22) h_stride = d0 + d1 h_e + d2 r + h_p (fitted: scripts/calibrate-adaptation)
  c_virt_min: 750.0                       # [N/m] virtual stiffness lower bound (Table 2)
  c_virt_max: 70340.0                     # [N/m] virtual stiffness upper bound (Table 2)
  c_virt_const: 1060.0                    # [N/m] non-adaptive virtual stiffness (Table 2)
  f_stride_min: 0.6                       # [Hz] stride frequency lower bound (Table 2)
  f_stride_max: 1.1                       # [Hz] stride frequency upper bound (Table 2)
  f_stride_const: 0.6                     # [Hz] non-adaptive stride frequency (Table 2)
  h_stride_min: 0.0231                    # [m] stride height lower bound (Table 2)
  h_stride_max: 0.1318                    # [m] stride height upper bound (Table 2)
  h_stride_const: 0.0989                  # [m] non-adaptive stride height (Table 2)

vio:  # stereo-visual-inertial-leg odometry (controller.odometry: vio)
  tracker:  # feature front end: KLT tracks, stereo matches, outliers
    max_features: 150                     # features per frame
    grid_cols: 8                          # bucketing grid columns
    grid_rows: 6                          # bucketing grid rows
    min_distance_px: 10.0                 # [px] least distance between two features
    quality_level: 0.01                   # corner response over the frame's strongest, to detect
    min_corner_response: 1e-05            # absolute corner response floor (uniform images stay empty)
    border_px: 8                          # [px] distance of features from the border
    klt_window_px: 15                     # [px] KLT window side, frame to frame
    klt_levels: 3                         # KLT pyramid levels above the full image
    klt_iterations: 10                    # KLT iterations per level
    klt_epsilon: 0.03                     # [px] KLT step size that stops it
    fb_check_px: 1.5                      # [px] forward-backward round trip tolerance
    refine_window_px: 11                  # [px] patch side of the affine refinement (odd)
    refine_iterations: 10                 # Gauss-Newton iterations of the affine refinement
    min_zncc: 0.85                        # normalised cross-correlation of a refined match
    stereo_patch_px: 7                    # [px] SAD patch side of the disparity scan (odd)
    stereo_search_px: 7.0                 # [px] scan half-width around a track's predicted disparity
    stereo_uniqueness: 0.1                # margin of the best SAD over non-neighbouring disparities
    max_row_error_px: 1.0                 # [px] row difference of a stereo match
    min_disparity_px: 1.0                 # [px] smallest accepted disparity
    max_disparity_px: 96.0                # [px] largest accepted disparity
    ransac_threshold_px: 1.0              # [px] reprojection / epipolar distance of a RANSAC inlier
    ransac_confidence: 0.99               # RANSAC success probability
    ransac_iterations: 100                # RANSAC iteration cap
    ransac_min_points: 8                  # fewer stereo tracks: F fallback; fewer tracks: no RANSAC
  estimator:  # sliding-window estimator (Ceres), IMU and leg factors
    window: 7                             # keyframes per solve (older ones marginalised)
    max_iterations: 5                     # solver iterations per frame
    max_solve_time: 10.0                  # [s] solver wall-time limit per frame
    pixel_sigma: 0.7                      # [px] feature position std
    huber_px: 1.5                         # [px] Huber threshold on reprojection error
    outlier_px: 6.0                       # [px] error that drops an observation
    min_tracked: 12                       # fewer usable features: vision lost
    min_disparity: 1.0                    # [px] disparity to triangulate
    leg_max_gap: 0.07                     # [s] leg measurement to keyframe gap: leg_velocity_period / 2 + one bus period (sensors.joints.rate 50 Hz)
    leg_huber: 1.345                      # Huber threshold on the leg factor in stds (0: squared; Huber 1964)
    leg_bias_walk: 0.0                    # [m/s/sqrt(s)] random walk of the legs' velocity bias while seeing (0: none, chosen: the legs' calibration bias is within what the state can learn; docs/vio.md)
    init_leg_bias_sigma: 0.005            # [m/s] initial leg bias std (the calibration courses' largest mean bias)
    accel_range: 49.050000000000004       # [m/s^2] accelerometer full scale (3DM-GX3-25: 5 g)
    gyro_range: 5.235987755982989         # [rad/s] gyro full scale (3DM-GX3-25: 300 deg/s)
    clip_sigma: 1.0                       # std of a saturated sample's unknown excess, in full scales (0: none; chosen)
    init_position_sigma: 0.001            # [m] initial position std
    init_rotation_sigma: 0.001            # [rad] initial attitude std
    init_velocity_sigma: 0.05             # [m/s] initial velocity std
    init_gyro_bias_sigma: 0.01            # [rad/s] initial gyro bias std
    init_accel_bias_sigma: 0.1            # [m/s^2] initial accel bias std
    leg_disagreement: 0.16                # [m/s] window vs legs velocity difference that counts as disagreement (0: no check; chi-square 99.9 % at the calibration courses' worst leg RMS)
    leg_disagreement_time: 2.0            # [s] disagreeing this long: diverged (one stride at 0.6 Hz)
    max_speed: 5.0                        # [m/s] speed that declares divergence
    max_gyro_bias: 0.2                    # [rad/s] gyro bias divergence bound
    max_accel_bias: 2.0                   # [m/s^2] accel bias divergence bound
    imu:  # IMU noise densities (3DM-GX3-25 data sheet)
      gyro_noise_density: 0.0005235987755982988  # [rad/s/sqrt(Hz)] gyro white noise (3DM-GX3-25: 0.03 deg/s/rtHz)
      accel_noise_density: 0.0007848000000000001  # [m/s^2/sqrt(Hz)] accel white noise (3DM-GX3-25: 80 ug/rtHz)
      gyro_random_walk: 1.5114994701951815e-05  # [rad/s^2/sqrt(Hz)] gyro bias random walk (18 deg/h at 100 s)
      accel_random_walk: 6.796567368900275e-05  # [m/s^3/sqrt(Hz)] accel bias random walk (0.04 mg at 100 s)
  leg_velocity_sigma: 0.018               # [m/s] std of the stance legs' body velocity per axis (measured: scripts/measure-leg-sigma, RMS over the calibration courses)
  leg_velocity_period: 0.1                # [s] stance velocity averaged over this long (chosen)
  leg_min_support: 0.5                    # least share of the weight on the loaded stance feet over a period for the legs' velocity to count (0: no check; chosen: a majority)
  max_blind_time: 60.0                    # [s] blind or without frames this long: odometry lost (chosen)
  blind_after: 1.0                        # [s] no tracking frame this long: blind (chosen)
  correction_time: 0.5                    # [s] time constant of a fix gliding into the pose (chosen)
  correct_when_blind: true                # frames with too few features correct the pose (chosen)
  stand_time: 8.0                         # [s] stand at least this long at the start, for the window to learn the gyro's bias at rest (chosen: measured on a calibration course)
  between_frames: imu                     # what moves the navigation pose between fixes: imu (the window's velocity carried on by the IMU, chosen) or legs (the leg-inertial displacement) (imu|legs)
  restart_interval: 10.0                  # [s] a divergence restarts the window unless within this long of its last start (0: never; chosen)

sim:  # MuJoCo simulation of the robot, sensors and power
  physics:  # MuJoCo settings
    timestep: 0.002                       # [s] physics step (Euler integrator)
    control_rate: 100.0                   # [Hz] controller tick; a multiple of the physics step
    solver_iterations: 50                 # Newton solver iterations
    solver_tolerance: 1e-08               # Newton solver tolerance
    noslip_iterations: 0                  # MuJoCo no-slip post-solver iterations (removes contact creep)
    friction_cone: elliptic               # elliptic (Coulomb's cone) or pyramidal (mu / sqrt 2 on its diagonals, faster) (elliptic|pyramidal)
    foot_friction: 1.0                    # foot friction where no terrain segment sets one
    max_contacts: 600                     # contact list size (nconmax)
    max_constraint_rows: 2400             # constraint rows (njmax)
    start_xy: [0.5, 0.0]                  # [m] start position of the body in W
    start_yaw: 0.0                        # [rad] start heading in W
    start_clearance: 0.003                # [m] initial gap between feet and ground
    stone_sleep:  # loose stones at rest sleep (sim/stone_sleep.h)
      enabled: true                       # stones at rest with nothing near them sleep
      speed: 0.01                         # [m/s] linear speed below which a stone is at rest (chosen)
      angular_speed: 0.2                  # [rad/s] angular speed below which a stone is at rest (chosen)
      time: 0.5                           # [s] time at rest before a stone may sleep (chosen)
      wake_margin: 0.05                   # [m] added to the bounding radii when deciding what is near a stone (chosen)
  sensors:  # sensor rates and noise
    imu:  # inertial measurement unit
      rate: 100.0                         # [Hz] IMU output rate (Table 1: 100 Hz)
      gyro_noise_density: 0.0005235987755982988  # [rad/s/sqrt(Hz)] gyro white noise density (3DM-GX3-25: 0.03 deg/s/rtHz)
      gyro_bias_initial: 0.004363323129985824  # [rad/s] gyro turn-on bias std per axis (3DM-GX3-25: 0.25 deg/s)
      gyro_bias_stability: 8.726646259971647e-05  # [rad/s] gyro in-run bias stability (3DM-GX3-25: 18 deg/h)
      gyro_range: 5.235987755982989       # [rad/s] gyro saturation (3DM-GX3-25: 300 deg/s)
      accel_noise_density: 0.000784532    # [m/s^2/sqrt(Hz)] accelerometer white noise density (3DM-GX3-25: 80 ug/rtHz)
      accel_bias_initial: 0.0196133       # [m/s^2] accelerometer turn-on bias std per axis (3DM-GX3-25: 2 mg)
      accel_bias_stability: 0.000392266   # [m/s^2] accelerometer in-run bias stability (3DM-GX3-25: 0.04 mg)
      accel_range: 49.033249999999995     # [m/s^2] accelerometer saturation (3DM-GX3-25: 5 g)
      bias_correlation_time: 100.0        # [s] correlation time of the in-run bias wander (chosen)
      tilt_time_constant: 1.0             # [s] attitude filter: roll/pitch pull towards gravity (chosen)
      accel_filter_time_constant: 0.2     # [s] attitude filter: low-pass of the specific force (chosen)
    joints:  # servo bus: encoders and currents
      rate: 50.0                          # [Hz] joint read and goal write rate per bus (sec 3.1: 50 Hz)
      goal_latency: 0.001                 # [s] goal write to servo action delay (sync write at 1 Mbps)
      counts_per_rev: 4096                # [counts] encoder resolution
      current_noise: 0.02                 # [A] joint current noise std
    power:  # supply voltage and current sensor
      rate: 20.0                          # [Hz] supply voltage/current rate (Table 1: 20 Hz)
      voltage_noise: 0.02                 # [V] voltage reading noise std
      current_noise: 0.02                 # [A] current reading noise std
    ground_truth_rate: 4.0                # [Hz] ground-truth pose rate (sec 5.1: 4 Hz)
  power:  # electrical power model
    battery_voltage: 25.9                 # [V] battery voltage (Table 1: 25.9 V)
    computers: 2                          # number of on-board PCs
    computer_power: 50.0                  # [W] power of one PC (sec 5.4: ~50 W)
    servo_bus_voltage: 12.0               # [V] servo supply; scales stall torque, current and no-load speed
    regulator_efficiency: 0.9             # battery to servo bus efficiency (chosen)
    peripherals:  # cameras, IMU, bus adapters, network switch
      cameras: 2                          # stereo cameras (Table 1: 2 Grasshopper3)
      camera_power: 4.5                   # [W] per camera (Grasshopper3 U3 reference: < 4.5 W)
      imu_power: 0.4                      # [W] IMU (3DM-GX3-25 data sheet: 80 mA at 5 V)
      bus_adapters: 2                     # USB to servo bus adapters (two buses)
      bus_adapter_power: 0.5              # [W] per bus adapter (estimate, no published figure)
      network_switch_power: 2.0           # [W] Gigabit switch between the PCs (estimate)
  fall:  # fall detection
    max_tilt: 1.0                         # [rad] tilt of z_B from vertical that counts as a fall
    min_body_height: 0.05                 # [m] body origin height above ground that counts as a fall

camera:  # stereo camera pair (sec 3.1)
  rate: 5.0                               # [Hz] stereo frame rate
  width: 320                              # [px] image width
  height: 240                             # [px] image height
  fovy: 1.0472                            # [rad] vertical field of view
  baseline: 0.1                           # [m] stereo baseline
  mount_pitch: 0.7                        # [rad] downward pitch of the camera mount
  mount_position: [0.19, 0.0, 0.06]       # [m] camera mount centre in B
  near: 0.05                              # [m] near clip plane
  far: 5.0                                # [m] far clip plane

runner:  # experiment runner
  log_rate: 20.0                          # [Hz] timeseries.csv rows per second
  min_speed_for_timeout: 0.04             # [m/s] time limit = course length / this + margin
  timeout_margin: 30.0                    # [s] added to the time limit
  perception_in_all_modes: true           # run stereo perception also where adaptation ignores it
  vio_log: false                          # record the odometry's inputs in vio_log/ for weaver vio-replay
