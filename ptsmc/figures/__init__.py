"""The figures: the paper's Figs. 1-8 and those of the analyses, in one style."""
