"""Simulated sensors: cameras, RGB-D, stereo and a structured-light projector."""
