"""Run analysis shared by ``puma run``, ``puma report`` and the evaluation campaigns."""
