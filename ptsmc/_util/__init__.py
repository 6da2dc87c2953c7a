"""Below every layer: validators, atomic file writes and output checks, the one CSV writer."""
