"""CommonRoad 2020a/2018b XML, read and written with lxml only."""
