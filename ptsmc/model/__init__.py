"""Layer 1, the model: the Table 2 arm (eq. 1-4, 66) and the reference (eq. 67)."""
