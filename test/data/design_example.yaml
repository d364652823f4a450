/**:
  ros__parameters:
    grasp_frame: object
    fingers: [f1, f2, f3]
    model: soft_finger            # soft_finger | paper
    normal_stiffness: tangent     # tangent | secant
    partial_slip: true
    geometric_stiffness: false
    friction_coefficient: 0.8
    index: scaled                 # scaled | raw
    characteristic_length: 0.04   # m; 0.0 = RMS distance of the contacts from the grasp origin
    min_contact_force: 0.2        # N; below it a finger is not in contact
    stability_threshold: 1000.0   # index units; below it: alert `unstable`
    slip_warning_ratio: 0.8       # |f_t| / (mu f_n) above it: alert `slip_risk`
    sync_slop: 0.0005             # s; one sample = one wrench per finger within this window (half a 1 kHz period)
    stale_timeout: 0.1            # s; no wrench from a finger for this long: alert `stale`
    hertz_validity_ratio: 0.2
    tare_samples: 100             # samples averaged by ~/tare
    wrench_filter_cutoff: 0.0     # Hz, first-order low-pass per finger on stamps; 0.0 = off
    object:
      material: aluminium         # a library name, or custom
      youngs_modulus: 0.0         # Pa (custom only)
      poisson_ratio: 0.0
      shear_modulus: 0.0          # 0.0 = E / (2 (1 + nu))
    contacts:
      f1:
        wrench_topic: /f1/wrench
        frame_id: ''                               # expected header.frame_id; '' = not checked
        wrench_sign: 1.0
        sensor_position: [0.0, 0.05, 0.0]          # m, sensor origin in grasp_frame
        sensor_orientation: [0.0, 0.0, 0.0, 1.0]   # x y z w, sensor frame in grasp_frame
        fingertip_center: [0.0, 0.0, 0.0]          # m, ellipsoid centre in the sensor frame
        fingertip_radii: [0.01, 0.01, 0.01]        # m, semi-axes along the sensor axes
        fingertip_material: rubber
        object_radius: 0.04                        # m, signed local radius; .inf flat; < 0 concave
