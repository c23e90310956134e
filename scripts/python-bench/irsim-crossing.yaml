# An IR-SIM world like rover-sim's `crossing` (30 x 12 m): a differential-drive robot with a
# 90-beam lidar crossing an open field through four moving obstacles (RVO, wandering).
world:
  height: 12
  width: 30
  step_time: 0.1
  sample_time: 0.1
  collision_mode: 'stop'

robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.35}
    state: [2, 6, 0]
    goal: [28, 6, 0]
    vel_max: [1.0, 2.0]
    sensors:
      - name: 'lidar2d'
        range_min: 0
        range_max: 6
        angle_range: 6.2832
        number: 90
        noise: True

obstacle:
  - number: 4
    distribution: {name: 'manual'}
    kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.4}
    behavior: {name: 'rvo', wander: True, range: [0, 0, 30, 12], vxmax: 1, vymax: 1, factor: 1.0}
    vel_max: [1.0, 2.0]
    state: [[8, 2, 1.57], [13, 10, -1.57], [18, 2, 1.57], [23, 10, -1.57]]
    goal: [[8, 10, 0], [13, 2, 0], [18, 10, 0], [23, 2, 0]]
