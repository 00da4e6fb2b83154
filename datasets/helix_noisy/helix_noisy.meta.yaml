robot: RPP cylindrical arm of the RLSPSO paper, geometry 'paper', Table 1 masses
generator: rplik.datasets.helix_logs.measured_helix_log
trajectory: rplik.trajectory.helix() with its defaults (see rplik.trajectory.HelixSpec)
noise: white Gaussian noise, σ = 0.05
noise_on: both
seed: 0
case: noisy
