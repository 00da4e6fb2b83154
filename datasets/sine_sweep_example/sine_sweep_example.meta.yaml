robot: RPP cylindrical arm (joint 1 revolute, joints 2-3 prismatic)
generator: rplik.datasets.build.sine_sweep_log
dt_s: 0.001
joints:
  1:
    type: revolute
    counts_per_rev: 4096
    gear_ratio: 50.0
trajectory:
  q1_rad: 0.8 sin(2 pi 0.5 t) + 0.3 sin(2 pi 1.5 t)
  q2_m: 0.25 + 0.1 sin(2 pi 0.75 t)
  q3_m: 0.20 + 0.05 cos(2 pi 1.25 t)
