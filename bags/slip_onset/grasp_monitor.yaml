# grasp_monitor parameters of the simulated scenario 'slip_onset':
# f1 is loaded tangentially past mu P (friction use 0.8, then 1.0).
# Written by `grasp-stiffness simulate slip_onset` (docs/design.md §4 layout).
/**:
  ros__parameters:
    grasp_frame: object
    fingers: [f1, f2, f3]
    model: soft_finger
    normal_stiffness: tangent
    partial_slip: true
    geometric_stiffness: false
    friction_coefficient: 0.8
    index: scaled
    characteristic_length: 0.04
    min_contact_force: 0.2
    stability_threshold: 9000.0
    slip_warning_ratio: 0.8
    sync_slop: 0.0005
    stale_timeout: 0.1
    sync_wait_timeout: 0.5
    hertz_validity_ratio: 0.2
    hertz_validity_alert: false
    tare_samples: 100
    tare_at_start: true
    wrench_filter_cutoff: 0.0
    object: {material: aluminium}
    contacts:
      f1:
        wrench_topic: f1/wrench
        frame_id: f1_ft_link
        wrench_sign: 1.0
        sensor_position: [0.06173777120880567, 0.0024949402898131116, -4.456038123852696e-19]
        sensor_orientation: [0.07391278520356671, -0.7032331762534042, 0.07391278520356671, 0.7032331762534042]
        fingertip_center: [0.0, 0.0, 0.012]
        fingertip_radii: [0.01, 0.01, 0.01]
        fingertip_material: rubber
        object_radius: 0.04
      f2:
        wrench_topic: f2/wrench
        frame_id: f2_ft_link
        wrench_sign: 1.0
        sensor_position: [-0.029970440646502, -0.0017364125938481934, 0.05414237673253781]
        sensor_orientation: [0.23195189412892472, 0.9354127275451096, 0.13190779645883993, 0.2319518941289246]
        fingertip_center: [0.001, -0.0005, 0.012]
        fingertip_radii: [0.01, 0.01, 0.01]
        fingertip_material: rubber
        object_radius: 0.04
      f3:
        wrench_topic: f3/wrench
        frame_id: f3_ft_link
        wrench_sign: 1.0
        sensor_position: [-0.03186116000543983, 0.0008839759811966193, -0.05431912251371877]
        sensor_orientation: [-0.09279802467043562, 0.24499707913739488, -0.4922802576727293, 0.8300753614805595]
        fingertip_center: [0.0, 0.0005, 0.013]
        fingertip_radii: [0.01, 0.01, 0.01]
        fingertip_material: rubber
        object_radius: 0.04
