# The paper's Section V grasp (Dong et al.; docs/contact_mechanics.md §4.1): three rubber
# fingertips (Table I rubber, sphere R1 = 10 mm) hold a 40 mm-radius aluminium sphere; the
# contacts lie on the x-z great circle at d (sin t, 0, -cos t), t = pi/2, 7 pi/6, 11 pi/6,
# d = 40 mm from the object centre (the grasp_frame origin).
#
# Run the node with it:
#   ros2 run grasp_stiffness_ros grasp_monitor \
#     --ros-args --params-file config/three_finger_paper.yaml
# or analyse a recorded bag offline with the same file:
#   grasp-stiffness analyze BAG --params config/three_finger_paper.yaml --out out/
#
# Sensor frames. Each sensor origin sits at its fingertip centre (fingertip_center [0, 0, 0]),
# d + R1 = 50 mm from the object centre along the contact direction u = (sin t, 0, -cos t).
# The orientation is R_y(-t), chosen so that:
#   sensor +z points from the fingertip centre towards the object centre (z_s = -u),
#   sensor +x is the in-plane tangent and sensor +y is the grasp y axis,
# i.e. the sensor frames are the paper's contact frames (eq. 61). The contact is therefore at
# the fingertip's +z pole, (0, 0, 0.01) m in the sensor frame, and fingertip_facing [0, 0, 0]
# (automatic: towards the grasp origin) resolves to +z.
#
# Every double below is written with a decimal point: ROS (rcl) rejects a list that mixes
# integers and doubles, and reads `1000` as an integer.
/**:
  ros__parameters:
    grasp_frame: object                # K is assembled about this frame's origin (sphere centre)
    fingers: [f1, f2, f3]              # one contacts.<finger> block each
    model: soft_finger                 # soft_finger | paper
    normal_stiffness: tangent          # tangent (2 a E*) | secant (paper eq. 39)
    partial_slip: true                 # Mindlin / Lubkin softening under tangential load
    geometric_stiffness: false         # preload/curvature term off (docs/contact_mechanics.md §5)
    friction_coefficient: 0.8          # rubber on aluminium
    index: scaled                      # lambda_min(S K S), S = diag(I, I/L), in N/m
    characteristic_length: 0.04        # m; L = d, the contact distance from the centre
    # grasp measures beyond the paper (off by default)
    alert_confidence: 0.0              # z: unstable when index + z index_std < threshold
    ferrari_canny: false               # Ferrari-Canny epsilon of the sensed contacts
    ferrari_canny_rate: 10.0           # Hz, epsilon rate in the node (latest sample)
    min_contact_force: 0.2             # N; below it a finger is not in contact
    # Threshold that fits this grasp: for the symmetric grasp at normal force P per finger the
    # scaled index is (3/2)(kt + k_tau / L^2) (docs/contact_mechanics.md §4.3, 4.6), and with
    # kt proportional to a ~ P^(1/3) it grows only slowly with P:
    #   P = 0.2 N: 4725 N/m,  1 N: 8085 N/m,  2 N: 10191 N/m,  5 N: 13849 N/m,  10 N: 17476 N/m.
    # 9000 N/m is crossed at about 1.4 N: a squeeze below ~1.4 N per finger raises `unstable`,
    # a healthy 5-10 N squeeze clears it with a 54-94 % margin (at 5 N roughly until the
    # tangential loads reach ~0.7 of the friction limit: partial slip lowers kt by
    # (1 - Q/(mu P))^(1/3)). With alert_hysteresis 0.1 the alert clears above 9900 N/m (about
    # 1.9 N). A threshold of a few thousand N/m would never fire here: even 0.2 N
    # (min_contact_force) gives 4725 N/m.
    stability_threshold: 9000.0        # N/m (index scaled)
    slip_warning_ratio: 0.8            # friction use above it: alert slip_risk
    sync_slop: 0.0005                  # s; half a 1 kHz sensor period
    stale_timeout: 0.1                 # s; a finger this far behind the others is stale
    pose_timeout: 0.1                  # s; a live pose this old (or none): alert pose_stale
    sync_wait_timeout: 0.5             # s; longest wait (arrival time) for a lagging finger
    max_stamp_lead: 1.0                # s; a stamp further ahead of the clock is stamp_ahead
    # a / R1 reaches 0.2 at about 4.5 N on this soft 10 mm tip (0.21 at 5 N, 0.26 at 10 N), so
    # the hertz_validity caveat shows in the upper half of the paper's 0-10 N range: Hertz is
    # only approximate there (docs/contact_mechanics.md §1.8).
    hertz_validity_ratio: 0.2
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
      material: aluminium              # Table I: E 7.1e10 Pa, G 2.67e10 Pa, nu 0.33
      youngs_modulus: 0.0              # Pa; used only with material: custom
      poisson_ratio: 0.0               # used only with material: custom
      shear_modulus: 0.0               # Pa; custom only, 0.0 = E / (2 (1 + nu))
      mass: 0.0                        # kg; 0.0 = not given (natural frequency)
      inertia: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # kg m^2 about the grasp_frame origin
    contacts:
      f1:                              # t = pi/2: contact at (0.04, 0, 0)
        wrench_topic: f1/wrench
        frame_id: ''                   # expected header.frame_id; '' = not checked
        pose_topic: ''                 # live sensor pose (PoseStamped); '' = the pose below
        wrench_sign: 1.0               # the driver reports the wrench on the fingertip
        sensor_position: [0.05, 0.0, 0.0]                  # m, fingertip centre in grasp_frame
        sensor_orientation: [0.0, -0.7071067811865476, 0.0, 0.7071067811865476]  # R_y(-pi/2)
        fingertip_center: [0.0, 0.0, 0.0]                  # m, sensor frame
        fingertip_radii: [0.01, 0.01, 0.01]                # m, sphere R1 = 10 mm
        fingertip_material: rubber                         # Table I rubber
        object_radius: 0.04                                # m, convex sphere R2 = 40 mm
        fingertip_youngs_modulus: 0.0                      # custom fingertip only
        fingertip_poisson_ratio: 0.0                       # custom fingertip only
        fingertip_shear_modulus: 0.0                       # custom fingertip only
        fingertip_facing: [0.0, 0.0, 0.0]                  # automatic: +z here
        fingertip_half_angle: 1.5707963267948966           # rad (pi/2)
        force_noise_std: 0.0                               # N per axis; 0.0 = unknown
        torque_noise_std: 0.0                              # N m per axis; 0.0 = unknown
      f2:                              # t = 7 pi/6: contact at (-0.02, 0, 0.034641)
        wrench_topic: f2/wrench
        frame_id: ''
        pose_topic: ''
        wrench_sign: 1.0
        sensor_position: [-0.025, 0.0, 0.04330127018922193]
        sensor_orientation: [0.0, 0.9659258262890683, 0.0, 0.2588190451025207]  # R_y(-7 pi/6)
        fingertip_center: [0.0, 0.0, 0.0]
        fingertip_radii: [0.01, 0.01, 0.01]
        fingertip_material: rubber
        object_radius: 0.04
        fingertip_youngs_modulus: 0.0
        fingertip_poisson_ratio: 0.0
        fingertip_shear_modulus: 0.0
        fingertip_facing: [0.0, 0.0, 0.0]
        fingertip_half_angle: 1.5707963267948966
        force_noise_std: 0.0
        torque_noise_std: 0.0
      f3:                              # t = 11 pi/6: contact at (-0.02, 0, -0.034641)
        wrench_topic: f3/wrench
        frame_id: ''
        pose_topic: ''
        wrench_sign: 1.0
        sensor_position: [-0.025, 0.0, -0.04330127018922193]
        sensor_orientation: [0.0, 0.2588190451025207, 0.0, 0.9659258262890683]  # R_y(-11 pi/6)
        fingertip_center: [0.0, 0.0, 0.0]
        fingertip_radii: [0.01, 0.01, 0.01]
        fingertip_material: rubber
        object_radius: 0.04
        fingertip_youngs_modulus: 0.0
        fingertip_poisson_ratio: 0.0
        fingertip_shear_modulus: 0.0
        fingertip_facing: [0.0, 0.0, 0.0]
        fingertip_half_angle: 1.5707963267948966
        force_noise_std: 0.0
        torque_noise_std: 0.0
