"""Tests of the built-in scenario library."""
