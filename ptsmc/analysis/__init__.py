"""Layer 4, analysis: the LMIs and their audit, certificate checks, Theorem 1, claims, Monte Carlo."""
