"""The simulation: rows, the batch RK4 front end, results, metrics, step limits (engine private)."""
