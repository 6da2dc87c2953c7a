"""Robustness studies: Monte Carlo over perturbed arms, gain sweeps, the (kp, h) map, Dask."""
