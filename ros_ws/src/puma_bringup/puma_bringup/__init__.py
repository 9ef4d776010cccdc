"""Brings the graph up: its description, the launcher and monitor of ``puma run``, fault
injection, the offline loop, the recorder and player nodes."""
