robot: RPP cylindrical arm of the RLSPSO paper, geometry 'paper', Table 1 masses
generator: rplik.datasets.helix_logs.helix_log
trajectory: rplik.trajectory.helix() with its defaults (see rplik.trajectory.HelixSpec)
