"""Experiments: sweeps of missions over strategies, team sizes and seeds, and their statistics."""
