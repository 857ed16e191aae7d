"""PyBullet battery-pack world: scenes, threads, tools, sensors, scenarios and faults."""
