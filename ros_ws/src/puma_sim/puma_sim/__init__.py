"""PUMA 560 plant (chapter 2 model) and interface-board emulation (chapter 8)."""
