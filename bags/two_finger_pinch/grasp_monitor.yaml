# grasp_monitor parameters of the simulated scenario 'two_finger_pinch':
# parallel gripper, two ellipsoidal rubber pads, 30 mm PLA sphere, lift.
# Written by `grasp-stiffness simulate two_finger_pinch` (docs/design.md §4 layout).
/**:
  ros__parameters:
    grasp_frame: object
    fingers: [left, right]
    model: soft_finger
    normal_stiffness: tangent
    partial_slip: true
    geometric_stiffness: false
    friction_coefficient: 0.8
    index: scaled
    characteristic_length: 0.03
    min_contact_force: 0.2
    stability_threshold: 25.0
    slip_warning_ratio: 0.8
    sync_slop: 0.0005
    stale_timeout: 0.1
    sync_wait_timeout: 0.5
    hertz_validity_ratio: 0.2
    hertz_validity_alert: false
    tare_samples: 100
    tare_at_start: true
    wrench_filter_cutoff: 0.0
    object: {material: pla}
    contacts:
      left:
        wrench_topic: left/wrench
        frame_id: left_ft_link
        wrench_sign: 1.0
        sensor_position: [0.0003496736831927009, 0.0538423839626003, 0.0018080888746014891]
        sensor_orientation: [0.754406506735489, -0.13302222155948903, 0.11161889704894966, 0.6330222215594892]
        fingertip_center: [0.0, 0.0, 0.014]
        fingertip_radii: [0.009, 0.012, 0.01]
        fingertip_material: rubber
        object_radius: 0.03
      right:
        wrench_topic: right/wrench
        frame_id: right_ft_link
        wrench_sign: -1.0
        sensor_position: [0.00031868720206432665, -0.05395854205257526, -0.0009220593837913367]
        sensor_orientation: [-0.087339070145916, 0.6634061012624319, 0.7367871184760998, 0.09699986433759905]
        fingertip_center: [0.0005, 0.0, 0.014]
        fingertip_radii: [0.009, 0.012, 0.01]
        fingertip_material: rubber
        object_radius: 0.03
