"""Layer 3, simulation: scenarios of section 6, the batch RK4 simulator, metrics, python-control interop."""
