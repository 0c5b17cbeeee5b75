"""The world: CommonRoad scenarios, road network, routing and the kinematic simulator."""
