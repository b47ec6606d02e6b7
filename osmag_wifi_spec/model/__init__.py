"""The map model: local metric frame, levels, areas, passages and WiFi nodes."""
