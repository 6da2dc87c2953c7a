"""The LMIs of section 5: the paper's problem as stated, the boundary-layer design, their checks."""
