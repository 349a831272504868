robot: {}
sim: {physics: {}}
camera: []
runner: {log_rate: 20, min_speed_for_timeout: 0.04, timeout_margin: 30, perception_in_all_modes: true}
