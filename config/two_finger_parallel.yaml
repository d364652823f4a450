# A parallel-jaw gripper: two opposed fingers, `left` and `right`, each with a 6-axis F/T sensor
# under a silicone dome (Shore A ~35, ellipsoid semi-axes 12 x 12 x 10 mm), pinch a 30 mm-radius
# PLA sphere along the grasp y axis (the pinch axis). grasp_frame is the sphere centre.
#
# Run the node with it:
#   ros2 run grasp_stiffness_ros grasp_monitor \
#     --ros-args --params-file config/two_finger_parallel.yaml
# or analyse a recorded bag offline with the same file:
#   grasp-stiffness analyze BAG --params config/two_finger_parallel.yaml --out out/
#
# Sensor frames. Each sensor's +z axis points along its finger towards the object (left:
# z_s = -y, right: z_s = +y; left = R_x(+90 deg), right = R_x(-90 deg), sensor x = grasp x).
# The dome centre is 20 mm in front of the sensor origin (fingertip_center [0, 0, 0.02]), so
# the contact at the dome's +z pole is 30 mm from the sensor origin, and the sensor origins sit
# at y = +-(30 + 10 + 20) mm. fingertip_facing [0, 0, 0] (automatic) resolves to +z.
#
# Every double below is written with a decimal point: ROS (rcl) rejects a list that mixes
# integers and doubles, and reads `1000` as an integer.
/**:
  ros__parameters:
    grasp_frame: object                # K is assembled about this frame's origin (sphere centre)
    fingers: [left, right]             # one contacts.<finger> block each
    model: soft_finger                 # soft_finger | paper
    normal_stiffness: tangent          # tangent (2 a E*) | secant (paper eq. 39)
    partial_slip: true                 # Mindlin / Lubkin softening under tangential load
    geometric_stiffness: false         # preload/curvature term off (docs/contact_mechanics.md §5)
    friction_coefficient: 0.8          # silicone on PLA (conservative)
    index: scaled                      # lambda_min(S K S), S = diag(I, I/L), in N/m
    characteristic_length: 0.03        # m; L = the sphere radius = contact distance d
    # grasp measures beyond the paper (off by default)
    alert_confidence: 0.0              # z: unstable when index + z index_std < threshold
    ferrari_canny: false               # Ferrari-Canny epsilon of the sensed contacts
    ferrari_canny_rate: 10.0           # Hz, epsilon rate in the node (latest sample)
    min_contact_force: 0.2             # N; below it a finger is not in contact
    # Threshold that fits this pinch. Two antipodal contacts at +-d on the y axis give
    # translations 2 kn (y) and 2 kt (x, z), rotations about x and z 2 kt d^2, but rotation about
    # the pinch axis y is resisted by the two torsional stiffnesses only: 2 k_tau. Scaled by L
    # that is 2 k_tau / L^2, by far the smallest eigenvalue. With k_tau0 = 4 (G*/E*) P Rc
    # (docs/contact_mechanics.md §1.5): at the dome pole both principal radii are
    # 12^2/10 = 14.4 mm, Rc = 1/(1/14.4 + 1/30) mm = 9.73 mm, silicone on PLA G*/E* = 0.255, so
    # k_tau0 = 0.0099 P N m/rad and the index = 2 k_tau / L^2 = 22 N/m per newton of grip:
    #   P = 1 N: 22 N/m,  2 N: 44 N/m,  5 N: 110 N/m,  10 N: 221 N/m
    # (the translations are thousands of N/m). 50 N/m is crossed at about 2.3 N: a 1 N pinch
    # raises `unstable`, a 5-10 N pinch clears it with a 2-4x margin; with alert_hysteresis 0.1
    # the alert clears above 55 N/m (2.5 N). The three-finger grasp of the paper is ~100x stiffer
    # in its weakest direction (13849 N/m at 5 N), so its threshold does not fit here.
    stability_threshold: 50.0          # N/m (index scaled)
    slip_warning_ratio: 0.8            # friction use above it: alert slip_risk
    sync_slop: 0.0005                  # s; half a 1 kHz sensor period
    stale_timeout: 0.1                 # s; a finger this far behind the other is stale
    pose_timeout: 0.1                  # s; a live pose this old (or none): alert pose_stale
    sync_wait_timeout: 0.5             # s; longest wait (arrival time) for a lagging finger
    max_stamp_lead: 1.0                # s; a stamp further ahead of the clock is stamp_ahead
    hertz_validity_ratio: 0.2          # a / min(R1, |R2|): 0.19 at 5 N, 0.24 at 10 N here
    hertz_validity_alert: false        # true: the hertz_validity caveat is also an alert (WARN)
    tare_samples: 100                  # samples averaged per finger by ~/tare
    tare_at_start: false               # true: tare on the first tare_samples messages (fingers open at start)
    wrench_filter_cutoff: 0.0          # Hz; 0.0 = no low-pass
    alert_clear_samples: 20            # samples a condition must stay false before it clears
    alert_hysteresis: 0.1              # unstable clears above threshold * 1.1
    max_force: 2000.0                  # N; larger |f| is bad_input
    max_torque: 200.0                  # N m; larger |m| is bad_input
    marker_rate: 30.0                  # Hz; ~/markers throttle
    diagnostic_period: 1.0             # s; /diagnostics period
    executor: events                   # or single_threaded (rclpy's default)
    object:
      material: pla                    # library: E 3.5e9 Pa, nu 0.36
      youngs_modulus: 0.0              # Pa; used only with material: custom
      poisson_ratio: 0.0               # used only with material: custom
      shear_modulus: 0.0               # Pa; custom only, 0.0 = E / (2 (1 + nu))
      mass: 0.0                        # kg; 0.0 = not given (natural frequency)
      inertia: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # kg m^2 about the grasp_frame origin
    contacts:
      left:                            # contact at (0, 0.03, 0)
        wrench_topic: left/wrench
        frame_id: ''                   # expected header.frame_id; '' = not checked
        pose_topic: ''                 # live sensor pose (PoseStamped); '' = the pose below
        wrench_sign: 1.0               # the driver reports the wrench on the fingertip
        sensor_position: [0.0, 0.06, 0.0]                  # m, sensor origin in grasp_frame
        sensor_orientation: [0.7071067811865476, 0.0, 0.0, 0.7071067811865476]  # R_x(+90 deg)
        fingertip_center: [0.0, 0.0, 0.02]                 # m, dome centre in the sensor frame
        fingertip_radii: [0.012, 0.012, 0.01]              # m, semi-axes along sensor x y z
        fingertip_material: silicone                       # library: Shore A ~35, E 1.39e6 Pa
        object_radius: 0.03                                # m, convex sphere
        fingertip_youngs_modulus: 0.0                      # custom fingertip only
        fingertip_poisson_ratio: 0.0                       # custom fingertip only
        fingertip_shear_modulus: 0.0                       # custom fingertip only
        fingertip_facing: [0.0, 0.0, 0.0]                  # automatic: +z here
        fingertip_half_angle: 1.5707963267948966           # rad (pi/2)
        force_noise_std: 0.0                               # N per axis; 0.0 = unknown
        torque_noise_std: 0.0                              # N m per axis; 0.0 = unknown
      right:                           # contact at (0, -0.03, 0)
        wrench_topic: right/wrench
        frame_id: ''
        pose_topic: ''
        wrench_sign: 1.0
        sensor_position: [0.0, -0.06, 0.0]
        sensor_orientation: [-0.7071067811865476, 0.0, 0.0, 0.7071067811865476]  # R_x(-90 deg)
        fingertip_center: [0.0, 0.0, 0.02]
        fingertip_radii: [0.012, 0.012, 0.01]
        fingertip_material: silicone
        object_radius: 0.03
        fingertip_youngs_modulus: 0.0
        fingertip_poisson_ratio: 0.0
        fingertip_shear_modulus: 0.0
        fingertip_facing: [0.0, 0.0, 0.0]
        fingertip_half_angle: 1.5707963267948966
        force_noise_std: 0.0
        torque_noise_std: 0.0
