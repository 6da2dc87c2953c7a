"""The analyses: the LMIs, Theorem 1, sampled-data control, robustness studies."""
