"""Hypothesis strategies and safety properties checked against the simulator."""
