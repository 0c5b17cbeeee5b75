"""Lightweight kinematic traffic simulator."""
