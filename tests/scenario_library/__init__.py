"""Tests of the world: CommonRoad, road network, simulator."""
