"""Contract of the PUMA 560 node graph: topics, QoS profiles, hardware-word codecs."""
