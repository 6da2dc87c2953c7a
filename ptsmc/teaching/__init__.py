"""Layer 5, teaching: figures, exercises and their checkers, the student edition, the gain explorer."""
