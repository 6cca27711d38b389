"""Controllers using the core bounds: joint-space QP (31)-(32), task-space QP (33)-(34)."""
