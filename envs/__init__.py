"""Physics, roads, comfort metrics, simulation, Gymnasium environments and sim-to-real diagnosis."""
