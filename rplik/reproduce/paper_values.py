"""The numbers the paper publishes for its experiment (Tables 3-5, the P matrices, PSO settings)."""

from __future__ import annotations

__all__ = ["PSO_SETTINGS", "P_MATRICES", "TABLE3", "TABLE4", "TABLE5_FORMULAS"]

#: Table 3 (noise-free): method -> (R² joint 1, joint 2, joint 3, cost in s).
TABLE3: dict[str, tuple[float, float, float, float]] = {
    "LS": (0.8873, 0.7858, 0.6829, 2.565149),
    "RLS": (0.7946, 0.7652, 0.8408, 65.039719),
    "RLSPSO": (0.8016, 0.8017, 0.8510, 37.585912),
}

#: Table 4 (with noise): method -> (R² joint 1, joint 2, joint 3, cost in s).
TABLE4: dict[str, tuple[float, float, float, float]] = {
    "LS": (0.8129, 0.7275, 0.6129, 2.851231),
    "RLS": (0.7321, 0.7118, 0.8012, 73.989122),
    "RLSPSO": (0.7971, 0.7912, 0.8221, 69.969319),
}

#: Diagonals of the paper's 4x4 P matrices (the same for the three joints).
P_MATRICES: dict[tuple[str, str], tuple[float, float, float, float]] = {
    ("RLS", "noise-free"): (4.999, 4.999, 4.999, 4.999),
    ("RLSPSO", "noise-free"): (10.7521, 39.3081, 26.7325, 36.9065),
    ("RLS", "noisy"): (8.999, 8.999, 8.999, 8.999),
    ("RLSPSO", "noisy"): (21.7933, 36.4084, 36.3718, 36.1714),
}

#: Section 4.3: the paper's PSO settings.
PSO_SETTINGS = {
    "particles": 60,
    "c1": 3.1,
    "c2": 3.9,
    "w": 1.0,
    "iterations": 10,
    "runs": 10,
    "bounds": (0.01, 50.0),
}

#: Table 5: per-sample operation counts as printed (evaluated by rplik.metrics.paper_operation_counts).
TABLE5_FORMULAS: dict[str, dict[str, str]] = {
    "LS": {"additions": "2M² + 2M", "multiplications": "4M² + 6M + 1", "divisions": "1"},
    "RLS": {"additions": "3M² + 4M − 1", "multiplications": "6M² + 11M + 1", "divisions": "1"},
    "RLSPSO": {"additions": "2M² + 3M − 1", "multiplications": "4M² + 8M + 1", "divisions": "1"},
}
