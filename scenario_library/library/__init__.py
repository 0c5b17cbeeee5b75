"""Built-in scenarios authored by the project as CommonRoad 2020a files."""
