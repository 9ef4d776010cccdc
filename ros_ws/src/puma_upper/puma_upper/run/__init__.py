"""One run of a scenario: its options and schedule, the offline loop, the node graph."""
