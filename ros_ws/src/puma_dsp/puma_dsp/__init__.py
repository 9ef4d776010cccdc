"""Per-joint DSP controllers: control laws (chapters 4-6), identification, DSP node."""
