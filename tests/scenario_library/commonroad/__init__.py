"""Tests of the CommonRoad model, reader and writer."""
