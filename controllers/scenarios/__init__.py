"""The paper's simulation scenarios: Fig. 4 (joint space) and Fig. 5 (task space).

Each scenario module exposes ``run(out_dir, quick=False) -> dict`` (writes its JSON and
trajectories into ``out_dir``) and ``format_summary(summary) -> str``.
"""
