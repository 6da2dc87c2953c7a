"""Layer 2, control: the proposed law (eq. 5-8) and the comparison controllers."""
