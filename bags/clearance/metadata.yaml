rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 4800000000
  starting_time:
    nanoseconds_since_epoch: 1767225600000000000
  message_count: 75
  topics_with_message_count:
    - topic_metadata:
        name: /vibration/displacement
        type: rotorcm_msgs/msg/VibrationChunk
        serialization_format: cdr
        offered_qos_profiles:
          - history: unknown
            depth: 0
            reliability: best_effort
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_5d08ebfa176360a099efdf860d04123087de0d43277713a867b5e27c48ba730e
      message_count: 25
    - topic_metadata:
        name: /vibration/velocity
        type: rotorcm_msgs/msg/VibrationChunk
        serialization_format: cdr
        offered_qos_profiles:
          - history: unknown
            depth: 0
            reliability: best_effort
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_5d08ebfa176360a099efdf860d04123087de0d43277713a867b5e27c48ba730e
      message_count: 25
    - topic_metadata:
        name: /shaft/reference
        type: rotorcm_msgs/msg/ShaftReference
        serialization_format: cdr
        offered_qos_profiles:
          - history: unknown
            depth: 0
            reliability: best_effort
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_d580bc97979a50aa82f1715646e7d783f508967700bb426de38e6f6bc5de82ba
      message_count: 25
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - clearance_0.mcap
  files:
    - path: clearance_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1767225600000000000
      duration:
        nanoseconds: 4800000000
      message_count: 75
  custom_data:
    rotorcm.model: ball_bearing
    rotorcm.preset: jis6306
    rotorcm.sim_params: "{\"atol_m\": 1e-12, \"atol_m_per_s\": 1e-09, \"ball_spall_angle_rad\": 0.0, \"ball_spall_depth_m\": 0.0, \"ball_spall_width_rad\": 0.2, \"ball_waviness_all_balls\": false, \"ball_waviness_order\": 2, \"ball_waviness_p0_m\": 0.0, \"ball_waviness_phase_rad\": 0.0, \"ball_waviness_pmax_m\": 0.0, \"ball_waviness_seed\": 0, \"ball_waviness_two_point\": true, \"bearing_model\": \"hertz\", \"bearing_name\": \"jis6306\", \"cage_initial_angle_rad\": 0.0, \"contact_angle_rad\": 0.0, \"cubic_stiffness_n_per_m3\": 1e+16, \"disc_damping_n_s_per_m\": 2100.0, \"disc_mass_kg\": 32.1, \"eccentricity_m\": 5e-05, \"faulty_bearing\": \"both\", \"gravity_m_per_s2\": 9.81, \"hertz_constant_n_per_m1_5\": 13340000000.0, \"inner_race_contact_diameter_m\": 0.0401, \"inner_spall_angle_rad\": 0.0, \"inner_spall_depth_m\": 0.0, \"inner_spall_width_rad\": 0.03, \"inner_waviness_order\": 9, \"inner_waviness_p0_m\": 0.0, \"inner_waviness_phase_rad\": 0.0, \"inner_waviness_pmax_m\": 0.0, \"inner_waviness_rotates\": true, \"journal_damping_n_s_per_m\": 1050.0, \"journal_mass_kg\": 4.0, \"linear_bearing_stiffness_n_per_m\": 100000000.0, \"max_step_s\": 0.0, \"n_balls\": 8, \"noise_acceleration_m_per_s2\": 0.0, \"noise_displacement_m\": 0.0, \"noise_seed\": 0, \"noise_velocity_m_per_s\": 0.0, \"outer_race_contact_diameter_m\": 0.0639, \"outer_spall_angle_rad\": -1.5707963267948966, \"outer_spall_depth_m\": 0.0, \"outer_spall_width_rad\": 0.03, \"outer_waviness_order\": 7, \"outer_waviness_p0_m\": 0.0, \"outer_waviness_phase_rad\": 0.0, \"outer_waviness_pmax_m\": 0.0, \"preset\": \"jis6306\", \"radial_gap_m\": 4e-05, \"rtol\": 1e-08, \"shaft_law\": \"isotropic\", \"shaft_speed_hz\": 25.0, \"shaft_stiffness_n_per_m\": 25000000.0, \"symmetric\": false, \"unbalance_phase_rad\": 0.0}"
    rotorcm.version: 0.1.0
    rotorcm.run: "{\"duration_s\": 5.0, \"discard_s\": 1.0, \"sample_rate_hz\": 2500.0, \"chunk_samples\": 500}"
  ros_distro: jazzy